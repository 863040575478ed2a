//! The Pareto data collected from sweeps: a learner's rules and held-out figures, a later sweep replacing an earlier
//! point of the same name, the file's round trip and its refusal of another format; the figure is drawn.

use std::path::PathBuf;

use cl_experiment::protocol::Silent;
use cl_sweep::pareto::{self, PAPER_RATIO, PAPER_RULES};
use cl_sweep::sweep::{Shard, SweepSpec};
use cl_sweep::sweep_run::run_shard;

fn spec(first: u64, capacity: usize) -> String {
    format!(
        r#"
protocol = "quick"
runs = 2
iterations = 600
seeds = {{ first = {first}, count = 2 }}

[[learners]]
name = "cl"
preset = "recommended"

[[learners]]
name = "capped"
preset = "recommended"
overrides = {{ capacity = {{ max_rules = {capacity}, victim = "least_samples" }} }}
"#
    )
}

/// A sweep run into a scratch directory removed with the guard returned with it.
fn sweep(name: &str, first: u64, capacity: usize) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("cl-bench-pareto-{name}-"))
        .tempdir()
        .unwrap();
    let dir = guard.path().join(name);
    let spec = SweepSpec::from_toml(&spec(first, capacity)).unwrap();
    run_shard(&spec, Shard::ALL, &dir, false, &Silent).unwrap();
    (guard, dir)
}

#[test]
fn sweeps_collect_into_points_that_round_trip_and_draw() {
    // The order-1 rules of the paper's task are 1 496: a capacity of 1 520 binds within 600 iterations.
    let (_a_guard, a) = sweep("a", 3, 1_520);
    let (_b_guard, b) = sweep("b", 7, 1_510);
    let data = pareto::collect(&[a.clone(), b.clone()]).unwrap();
    assert_eq!(data.paper, (PAPER_RULES, PAPER_RATIO));
    let names: Vec<&str> = data.points.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        ["cl", "capped"],
        "a name met again replaces its point"
    );
    let capped = &data.points[1];
    assert_eq!(capped.master_seeds, vec![7, 8], "the later sweep's point");
    assert_eq!(capped.runs, 4);
    assert_eq!((capped.rules_min, capped.rules_max), (1_510, 1_510));
    assert_eq!(capped.rules_mean, 1_510.0);
    assert!(data.points[0].rules_mean > 1_510.0);
    for p in &data.points {
        for f in [&p.test, &p.tuning] {
            assert!(f.iqm.point > 0.0 && f.mean.point > 0.0);
            assert!(f.mean.interval.lower <= f.mean.interval.upper);
        }
    }

    let file = a.join("pareto.json");
    pareto::write_data(&file, &data).unwrap();
    assert_eq!(pareto::read_data(&file).unwrap(), data);
    let written = cl_report::draw_pareto(&a.join("pareto"), &data).unwrap();
    assert_eq!(written.len(), 2);
    assert!(written.iter().all(|p| p.metadata().unwrap().len() > 1000));

    let other = a.join("other.json");
    std::fs::write(
        &other,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("cl-bench/pareto", "cl-bench/other"),
    )
    .unwrap();
    let err = pareto::read_data(&other).unwrap_err().to_string();
    assert!(
        err.contains("cl-bench/other") && err.contains("other.json"),
        "{err}"
    );
}
