//! The opening of `REPORT.md`: which two configurations it sets side by side, each named in words, and one computed
//! sentence on the held-out test set that a newcomer can read without the rest of the page.

use std::fmt::Write as _;

use arm_task::preset::Preset;
use arm_task::reference::SetName;
use bench_base::error::BenchError;
use cl_experiment::report::{LearnerReport, Report};
use eval_stats::Estimate;

/// A configuration of the report with its name in words.
#[derive(Clone, Copy)]
pub(crate) struct Named<'a> {
    /// Its figures.
    pub report: &'a LearnerReport,
    /// What it is, in words (`the recommended configuration`).
    pub words: &'static str,
    /// The preset its learner configuration is, if any.
    pub preset: Option<Preset>,
}

impl Named<'_> {
    /// The short name as the tables write it (`` `cl` ``).
    pub fn short(&self) -> String {
        format!("`{}`", self.report.name)
    }

    /// The words without their article, then the short name: `recommended configuration (`cl`)`.
    pub fn column(&self) -> String {
        let words = self.words.strip_prefix("the ").unwrap_or(self.words);
        format!("{words} ({})", self.short())
    }

    /// Its legend in the figures: `CL (recommended)` for a preset, `CL (name)` for a configuration of its own.
    pub fn legend(&self) -> String {
        match self.preset {
            Some(Preset::Recommended) => "CL (recommended)".into(),
            Some(Preset::Paper) => "CL (paper, literal)".into(),
            Some(Preset::Compact) => "CL (compact)".into(),
            Some(Preset::SampleEfficient) => "CL (sample-efficient)".into(),
            None => format!("CL ({})", self.report.name),
        }
    }

    /// The words with a capital letter, then the short name: `Recommended configuration (`cl`)`.
    pub fn label(&self) -> String {
        let mut chars = self
            .words
            .strip_prefix("the ")
            .unwrap_or(self.words)
            .chars();
        let first = chars.next().map(|c| c.to_uppercase().to_string());
        format!(
            "{}{} ({})",
            first.unwrap_or_default(),
            chars.as_str(),
            self.short()
        )
    }
}

/// The preset a learner configuration is, if any.
fn preset_of(lr: &LearnerReport) -> Option<Preset> {
    Preset::ALL.into_iter().find(|p| p.learner() == lr.learner)
}

/// A learner configuration in words: the preset it is, or `a configuration of its own`.
fn in_words(preset: Option<Preset>) -> &'static str {
    match preset {
        Some(Preset::Recommended) => "the recommended configuration",
        Some(Preset::Paper) => "the paper's literal reading",
        Some(Preset::Compact) => "the compact configuration",
        Some(Preset::SampleEfficient) => "the sample-efficient configuration",
        None => "a configuration of its own",
    }
}

/// The report's two headline configurations: its first learner, the one the report is about, and its second, the one
/// it is set against (a reproduction writes the recommended configuration, then the paper's literal reading).
///
/// # Errors
/// [`BenchError::MissingLearner`] if the report holds fewer than two learners.
pub(crate) fn headline(r: &Report) -> Result<[Named<'_>; 2], BenchError> {
    let named = |i: usize, missing: &str| {
        r.learners
            .get(i)
            .map(|report| {
                let preset = preset_of(report);
                Named {
                    report,
                    words: in_words(preset),
                    preset,
                }
            })
            .ok_or_else(|| BenchError::MissingLearner(missing.into()))
    };
    Ok([
        named(0, "every configuration")?,
        named(1, "a second configuration")?,
    ])
}

/// Better than, worse than, or not told apart from the PID, by where the interval of the ratio lies.
fn against_pid(e: &Estimate) -> &'static str {
    if e.interval.upper < 1.0 {
        "better than the PID"
    } else if e.interval.lower > 1.0 {
        "worse than the PID"
    } else {
        "not told apart from the PID"
    }
}

/// One configuration's test-set clause: `CL in the recommended configuration (`cl`) has 0.44 [0.42, 0.46] times …`.
fn clause(n: &Named<'_>, first: bool) -> Option<String> {
    let set = n.report.sets.iter().find(|x| x.set == SetName::Test)?;
    let iqm = set.summary.as_ref()?.iqm;
    let subject = match n.words {
        "a configuration of its own" => format!("CL in configuration {}", n.short()),
        words => format!("CL in {words} ({})", n.short()),
    };
    let times = format!(
        "{:.2} [{:.2}, {:.2}]",
        iqm.point, iqm.interval.lower, iqm.interval.upper
    );
    Some(if first {
        format!(
            "{subject} tracks the reference with {times} times the mean squared error of the Ziegler–Nichols PID ({})",
            against_pid(&iqm)
        )
    } else {
        format!("{subject} with {times} times ({})", against_pid(&iqm))
    })
}

/// The opening paragraph: the computed sentence on the test set and what an IQM is.
pub(crate) fn opening(s: &mut String, [main, other]: [Named<'_>; 2]) {
    let test = main.report.sets.iter().find(|x| x.set == SetName::Test);
    match (test, clause(&main, true), clause(&other, false)) {
        (Some(set), Some(a), Some(b)) => {
            let _ = writeln!(
                s,
                "On {} held-out test references, never looked at by any choice of parameters, {a}, and {b}: the IQM over {} runs × {} references of each run's MSE divided by the PID's on the same reference, with its 95 % bootstrap interval; below 1 is better than the PID.\n",
                set.reference_seeds.len(),
                set.rows.len(),
                set.reference_seeds.len()
            );
        }
        _ => {
            let _ = writeln!(
                s,
                "This report holds no test-set figures for {} and {}; the sections below give their figures on the Figure 2 reference.\n",
                main.label(),
                other.words
            );
        }
    }
    let _ = writeln!(
        s,
        "IQM (interquartile mean): the mean of the middle half of the ratios, the lowest and the highest quarter left out, so that a few outlying runs neither make nor break it.\n"
    );
    let _ = writeln!(
        s,
        "The configurations: {} (`{}`) and {} (`{}`); their settings are in `report.json` and `docs/algorithm.md`. The paper's own figures come from its one reference, the Figure 2 reference of the sections after the held-out ones, and are set beside ours only there.\n",
        main.words, main.report.name, other.words, other.report.name
    );
}
