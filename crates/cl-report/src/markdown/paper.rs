//! The sections that set the paper's figures beside ours: the paper's table with ours, the ratios, the PID and
//! the rule counts of Table 2.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use super::{Sections, e, opt, x};
use cl_experiment::report::{LearnerReport, PaperFigures};

/// The table of the paper's figures beside ours.
pub(super) fn paper_and_ours(s: &mut String, c: &Sections<'_>) {
    let Sections {
        r,
        p,
        main,
        other,
        names,
    } = *c;
    let _ = writeln!(s, "## Paper and ours (the Figure 2 reference)\n");
    let _ = writeln!(
        s,
        "| quantity | paper | ours, {} | ours, {} |",
        names[0].column(),
        names[1].column()
    );
    let _ = writeln!(s, "|---|---|---|---|");
    let _ = writeln!(
        s,
        "| PID MSE (rad²) | {} | {} | same PID |",
        e(p.pid_mse),
        e(r.pid.mse)
    );
    let _ = writeln!(
        s,
        "| CL mean MSE (rad²) | {} | {} | {} |",
        e(p.cl_mse_mean),
        e(main.mse_mean),
        e(other.mse_mean)
    );
    let _ = writeln!(
        s,
        "| CL best MSE (rad²) | {} | {} | {} |",
        e(p.cl_mse_best),
        e(main.mse_best),
        e(other.mse_best)
    );
    let _ = writeln!(
        s,
        "| CL median MSE (rad²) | – | {} | {} |",
        e(main.mse_median),
        e(other.mse_median)
    );
    let _ = writeln!(
        s,
        "| CL worst MSE (rad²) | – | {} | {} |",
        e(main.mse_worst),
        e(other.mse_worst)
    );
    paper_and_ours_ratios(s, c);
}

/// The rest of the table of the paper's figures beside ours: ratios, rules, situations, the first acceptable iteration.
fn paper_and_ours_ratios(s: &mut String, c: &Sections<'_>) {
    let Sections {
        r, p, main, other, ..
    } = *c;
    let _ = writeln!(
        s,
        "| mean CL / PID | {} | {} | {} |",
        x(p.cl_mse_mean / p.pid_mse),
        x(main.ratio_mean),
        x(other.ratio_mean)
    );
    let _ = writeln!(
        s,
        "| best CL / PID | {} | {} | {} |",
        x(p.cl_mse_best / p.pid_mse),
        x(main.ratio_best),
        x(other.ratio_best)
    );
    let _ = writeln!(
        s,
        "| mean of the last 3 checkpoints / PID | – | {} | {} |",
        x(main.ratio_last3),
        x(other.ratio_last3)
    );
    let _ = writeln!(
        s,
        "| mean number of rules | {:.0} | {:.0} | {:.0} |",
        p.rules_total, main.rules_mean, other.rules_mean
    );
    let _ = writeln!(
        s,
        "| possible situations × actions | about {:.0}E3 | {} (computed) | same |",
        p.situations_total / 1e3,
        r.situations_total
    );
    let _ = writeln!(
        s,
        "| first acceptable iteration | about {} (Figure 3) | {} | {} |",
        p.acceptable_iteration,
        opt(main.acceptable_iteration),
        opt(other.acceptable_iteration)
    );
    let _ = writeln!(
        s,
        "\n\"First acceptable iteration\": the first checkpoint from which on the mean evaluation MSE over the runs stays at or below {} × the PID's.\n",
        r.protocol.acceptable_factor
    );
}

/// The PID's tuning and MSE.
pub(super) fn pid_baseline(s: &mut String, c: &Sections<'_>) {
    let Sections { r, .. } = *c;
    let _ = writeln!(
        s,
        "## PID baseline (Ziegler–Nichols, second method, on the arm)\n"
    );
    let _ = writeln!(
        s,
        "| K_u (V/rad) | T_u (s) | K_p (V/rad) | T_i (s) | T_d (s) | MSE (rad²) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    let _ = writeln!(
        s,
        "| {:.2} | {:.4} | {:.2} | {:.4} | {:.4} | {} |\n",
        r.pid.ku,
        r.pid.tu,
        r.pid.kp,
        r.pid.ti,
        r.pid.td,
        e(r.pid.mse)
    );
}

/// Table 2: the mean number of rules by detector combination.
pub(super) fn table2(s: &mut String, c: &Sections<'_>) {
    let Sections { p, main, other, .. } = *c;
    let _ = writeln!(
        s,
        "## Table 2: mean number of rules by detector combination\n"
    );
    let _ = writeln!(
        s,
        "| detectors | paper | ours, `{}` | ours, `{}` |",
        main.name, other.name
    );
    let _ = writeln!(s, "|---|---|---|---|");
    let paper_keys: Vec<String> = PaperFigures::TABLE_2
        .iter()
        .map(|(k, _)| (*k).to_string())
        .collect();
    let _ = writeln!(
        s,
        "| order 1 | {:.0} | {:.0} | {:.0} |",
        p.rules_by_detectors.get("order 1").copied().unwrap_or(0.0),
        order1(main),
        order1(other)
    );
    for key in table2_rows(&[main, other], &paper_keys) {
        let pv = p
            .rules_by_detectors
            .get(&key)
            .map_or("–".into(), |v| format!("{v:.0}"));
        let a = main.rules_by_detectors.get(&key).copied().unwrap_or(0.0);
        let b = other.rules_by_detectors.get(&key).copied().unwrap_or(0.0);
        let _ = writeln!(
            s,
            "| {{{}}} | {pv} | {a:.0} | {b:.0} |",
            key.replace('+', ", ")
        );
    }
    let _ = writeln!(
        s,
        "| total | {:.0} | {:.0} | {:.0} |\n",
        p.rules_total, main.rules_mean, other.rules_mean
    );
}

/// Table 2's rows: order 1 summed, then every combination of order ≥ 2 found in either report, in the paper's order first.
fn table2_rows(reports: &[&LearnerReport], paper_keys: &[String]) -> Vec<String> {
    let mut keys: Vec<String> = paper_keys
        .iter()
        .filter(|k| k.as_str() != "order 1")
        .cloned()
        .collect();
    let mut extra = BTreeSet::new();
    for r in reports {
        for k in r.rules_by_detectors.keys() {
            if k.contains('+') && !keys.contains(k) {
                extra.insert(k.clone());
            }
        }
    }
    keys.extend(extra);
    keys
}

fn order1(r: &LearnerReport) -> f64 {
    r.rules_by_detectors
        .iter()
        .filter(|(k, _)| !k.contains('+'))
        .map(|(_, v)| v)
        .sum()
}
