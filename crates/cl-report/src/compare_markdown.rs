//! `COMPARISON.md`: the headline, the table of methods and how to read it.

use std::fmt::Write as _;

use eval_stats::Estimate;

use cl_compare::MemoryKind;
use cl_compare::{Comparison, MethodResult, Origin};

/// `point [lower, upper]` with three decimals; `–` without an estimate.
fn estimate(e: Option<&Estimate>) -> String {
    e.filter(|e| e.point.is_finite()).map_or("–".into(), |e| {
        format!(
            "{:.3} [{:.3}, {:.3}]",
            e.point, e.interval.lower, e.interval.upper
        )
    })
}

/// Bytes in kB or MB.
fn bytes(b: u64) -> String {
    let b = b as f64;
    if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else if b >= 1e3 {
        format!("{:.1} kB", b / 1e3)
    } else {
        format!("{b:.0} B")
    }
}

/// The memory cell: count, unit and bytes; the model-based controllers learn nothing.
fn memory(m: &MethodResult) -> String {
    match m.memory.kind {
        MemoryKind::Model => "none (simulates the exact model)".into(),
        kind => format!(
            "{} {} ({})",
            m.memory.count,
            kind.noun(),
            bytes(m.memory.bytes)
        ),
    }
}

/// A count of plant steps: `12 345` in full below a million, `1.2 M` above; `–` where it is not counted.
fn steps(n: Option<u64>) -> String {
    match n {
        None => "–".into(),
        Some(n) if n >= 1_000_000 => format!("{:.1} M", n as f64 / 1e6),
        Some(n) => n.to_string(),
    }
}

/// One row of the table.
fn row(s: &mut String, m: &MethodResult) {
    let summary = m.test.summary.as_ref();
    let runs = m.test.rows.len();
    let failed = if m.test.failed > 0 {
        format!(" ({} failed)", m.test.failed)
    } else {
        String::new()
    };
    let origin = match &m.origin {
        Origin::Harness => "",
        Origin::External(_) => " †",
    };
    let _ = writeln!(
        s,
        "| {}{origin} | {}{failed} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} |",
        m.label,
        runs,
        estimate(summary.map(|s| &s.iqm)),
        summary.map_or("–".into(), |s| format!("{:.3}", s.mean.point)),
        summary.map_or("–".into(), |s| format!("{:.3}", s.worst.value)),
        estimate(summary.map(|s| &s.probability_of_improvement)),
        memory(m),
        m.iterations
            .map_or("–".into(), |i| match m.acceptable_iteration {
                Some(a) => format!("{a} of {i}"),
                None => format!("not within {i}"),
            }),
        steps(Some(m.plant_steps.per_run)),
        steps(m.plant_steps.choosing),
        m.cpu_seconds,
    );
}

/// The comparison's Markdown page.
pub(super) fn comparison_markdown(c: &Comparison) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Comparison of methods on the test references\n");
    let _ = writeln!(s, "{}\n", c.headline.text);
    let _ = writeln!(
        s,
        "{} runs per learner, {} iterations per run at 1× budget, master seed {}{}; {} test references (seeds {:?}).",
        c.runs,
        c.iterations,
        c.seed,
        if c.quick {
            " (the reduced comparison of `--quick`)"
        } else {
            ""
        },
        c.test_reference_seeds.len(),
        c.test_reference_seeds
    );
    let _ = writeln!(
        s,
        "Every ratio is a method's MSE on one test reference divided by the ZN PID's on the same reference (lower is better); \
         intervals are 95 % stratified bootstrap intervals ({} resamples, seed {}).\n",
        c.bootstrap.resamples, c.bootstrap.seed
    );
    let _ = writeln!(
        s,
        "| method | runs | ratio to ZN PID: IQM [95 %] | mean | worst run | P(beats ZN PID) [95 %] | memory | iterations to acceptable | plant steps per run | plant steps choosing parameters | CPU s |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for m in &c.methods {
        row(&mut s, m);
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "- *Acceptable*: the first checkpoint at which the mean of the test-set ratios is at most {} (the protocol's acceptable factor); {} checkpoints per run, evenly spaced.",
        c.acceptable_factor, c.checkpoints
    );
    let _ = writeln!(
        s,
        "- *Memory*: what the method keeps to act (CL: rules, the mean over runs; Q-learning: table cells; SARSA(λ): weights), with the bytes its learner reports."
    );
    let _ = writeln!(
        s,
        "- *Plant steps* (control periods of the arm): *per run*, a learner's training iterations (0 for a fixed controller); *choosing parameters*, the steps spent choosing them: a baseline's grid of training runs with their tuning-set evaluations, a PID's ultimate-gain or relay experiment and the gain search's objective (a tuned PID counts the ZN PID's experiment it starts from). – : not counted (CL's configurations and the receding horizons were chosen by the sweeps of docs/experiments.md). Evaluations that only score a method are not counted."
    );
    let _ = writeln!(
        s,
        "- *CPU s*: a learner's runs together, each run's CPU time on its own thread (training and every evaluation); a fixed controller's tuning on the tuning references and its evaluation (the process's CPU time). The ZN PID's ultimate-gain experiment is not counted."
    );
    if c.methods
        .iter()
        .any(|m| matches!(m.origin, Origin::External(_)))
    {
        let _ = writeln!(
            s,
            "- †: trained outside the harness; its per-run MSEs are read from its file and summarised with the same statistics."
        );
    }
    let _ = writeln!(
        s,
        "- Parameters were chosen on the tuning references only; mean tuning-set ratio of each learner: {}.",
        c.methods
            .iter()
            .filter_map(|m| m.tuning_mean_ratio.map(|r| format!("{} {r:.3}", m.name)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for m in c.methods.iter().filter(|m| !m.failures.is_empty()) {
        let failures: Vec<String> = m
            .failures
            .iter()
            .map(|f| format!("run {} (seed {}): {}", f.run, f.seed, f.error))
            .collect();
        let _ = writeln!(s, "- Failed runs of {}: {}.", m.name, failures.join("; "));
    }
    let _ = writeln!(
        s,
        "\n![test-set curves](curves.svg)\n\n![errors on the first test reference](reference.svg)"
    );
    s
}
