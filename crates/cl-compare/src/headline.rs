//! The sentences of the headline that set CL rows against fixed controllers ([`super::Headline`]).

use eval_stats::Estimate;

use super::method::PlantSteps;
use super::outcome::AgainstPid;

/// An estimate with its interval, `0.123 [0.100, 0.150]`.
fn with_interval(e: &Estimate) -> String {
    format!(
        "{:.3} [{:.3}, {:.3}]",
        e.point, e.interval.lower, e.interval.upper
    )
}

/// Where the mean ratio's interval puts a row against the controller: below, above or not distinguishable.
fn verdict(a: &AgainstPid) -> &'static str {
    if a.mean.interval.upper < 1.0 {
        "below"
    } else if a.mean.interval.lower > 1.0 {
        "above"
    } else {
        "not distinguishable from"
    }
}

/// The sentence of a corrector against the controller it corrects.
pub(super) fn corrected_text(a: &AgainstPid) -> String {
    let e = with_interval;
    format!(
        "The learned part of `{}` against `{}`, the controller it corrects: {} it on the test set, MSE ratio IQM {}, mean {}, {:.0} % of run–reference pairs below it.",
        a.method,
        a.pid,
        verdict(a),
        e(&a.iqm),
        e(&a.mean),
        100.0 * a.below.point,
    )
}

/// Whether any corrector's learning improves on the controller it corrects (the mean ratio's interval below 1).
pub(super) fn corrected_verdict(corrected: &[AgainstPid]) -> String {
    let better: Vec<String> = corrected
        .iter()
        .filter(|a| verdict(a) == "below")
        .map(|a| format!("`{}`", a.method))
        .collect();
    if better.is_empty() {
        "No CL corrector's learning improves on the controller it corrects: a corrector's lead over another controller is the lead of the controller it corrects.".into()
    } else {
        format!(
            "The learning of {} improves on the controller it corrects.",
            better.join(", ")
        )
    }
}

/// The sentence of [`AgainstPid`].
pub(super) fn against_text(a: &AgainstPid) -> String {
    let e = with_interval;
    let choosing = |s: &PlantSteps| s.choosing.map_or("uncounted".into(), |c| c.to_string());
    let verdict = verdict(a);
    format!(
        "Against `{}`, the best CL row chosen on the tuning set (`{}`) is {verdict} it on the test set: MSE ratio IQM {}, mean {}, {:.0} % of run–reference pairs below it; CL used {} plant steps per run ({} choosing its parameters), `{}` {} choosing its parameters.",
        a.pid,
        a.method,
        e(&a.iqm),
        e(&a.mean),
        100.0 * a.below.point,
        a.cl_steps.per_run,
        choosing(&a.cl_steps),
        a.pid,
        choosing(&a.pid_steps),
    )
}
