//! The comparison end to end on a tiny protocol: every method has its row, the statistics are those of the runs,
//! the results do not depend on the thread count, and the files are written.

use cl_compare::{
    CL, CompareSpec, ExternalMethod, FixedMethod, MemoryKind, ZN_PID, compare,
    comparison_without_timing,
};
use cl_report::write_comparison;

fn tiny() -> CompareSpec {
    let mut spec = CompareSpec::new(true);
    spec.runs = 2;
    spec.iterations = 1_000;
    spec.checkpoints = 2;
    spec.fixed
        .retain(|f| ["relay_pid", "tuned_pid_feedforward", "rhc_held"].contains(&f.name.as_str()));
    spec.bound = Some("rhc_held".into());
    spec
}

fn run(spec: &CompareSpec, threads: usize) -> cl_compare::CompareOutcome {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let fixed: Vec<&dyn FixedMethod> = Vec::new();
    pool.install(|| compare(spec, &fixed, &[])).unwrap()
}

#[test]
fn every_method_has_a_row_and_the_result_does_not_depend_on_the_thread_count() {
    let spec = tiny();
    let one = run(&spec, 1);
    let c = &one.comparison;
    let names: Vec<&str> = c.methods.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            ZN_PID,
            "relay_pid",
            "tuned_pid_feedforward",
            "rhc_held",
            CL,
            "cl_compact",
            "cl_paper",
            "cl_sample_efficient",
            "cl_pid_corrector",
            "cl_pid_ff_corrector",
            "cl_5x",
            "q_1x",
            "q_5x",
            "q_20x",
            "sarsa"
        ]
    );
    let pid = c.method(ZN_PID).unwrap();
    assert_eq!(
        pid.test.summary.unwrap().iqm.point,
        1.0,
        "the PID's ratio to itself"
    );
    let q20 = c.method("q_20x").unwrap();
    assert_eq!(q20.iterations, Some(20_000));
    assert_eq!(q20.plant_steps.per_run, 20_000);
    let q_grid = 30 * 10 * (50_000 + 5_238);
    assert_eq!(q20.plant_steps.choosing, Some(q_grid));
    assert_eq!(
        c.method("relay_pid").unwrap().plant_steps.choosing,
        Some(400)
    );
    assert_eq!(pid.plant_steps.choosing, Some(6_400));
    assert_eq!(c.method(CL).unwrap().plant_steps.choosing, None);
    // Without `tuned_pid`, the best CL row is set against the PID with feedforward only.
    let against = &c.headline.against_pids;
    assert_eq!(against.len(), 1, "{against:?}");
    assert_eq!(against[0].pid, "tuned_pid_feedforward");
    let best = c
        .methods
        .iter()
        .filter(|m| m.name.starts_with("cl"))
        .min_by(|a, b| {
            a.tuning_mean_ratio
                .unwrap()
                .total_cmp(&b.tuning_mean_ratio.unwrap())
        })
        .unwrap();
    assert_eq!(against[0].method, best.name);
    assert!(c.headline.text.contains("Against `tuned_pid_feedforward`"));
    // Each corrector whose controller has a row is set against it: here only the corrector of the PID with
    // feedforward, its ratio the runs' MSE over that controller's, reference by reference.
    let corrected = &c.headline.corrected;
    assert_eq!(corrected.len(), 1, "{corrected:?}");
    assert_eq!(
        (corrected[0].method.as_str(), corrected[0].pid.as_str()),
        ("cl_pid_ff_corrector", "tuned_pid_feedforward")
    );
    let base = &c.method("tuned_pid_feedforward").unwrap().test.rows[0].mse;
    let rows = &c.method("cl_pid_ff_corrector").unwrap().test.rows;
    let ratios: Vec<f64> = rows
        .iter()
        .flat_map(|r| r.mse.iter().zip(base).map(|(m, b)| m / b))
        .collect();
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!((corrected[0].mean.point - mean).abs() < 1e-12);
    assert!(
        c.headline
            .text
            .contains("The learned part of `cl_pid_ff_corrector` against `tuned_pid_feedforward`"),
        "{}",
        c.headline.text
    );
    assert_eq!(q20.memory.kind, MemoryKind::Cells);
    assert_eq!(q20.memory.count, 362_032);
    let curve = q20.curve.as_ref().unwrap();
    let at: Vec<u64> = curve.iter().map(|p| p.iteration).collect();
    assert_eq!(at, [10_000, 20_000]);
    assert_eq!(q20.test.rows.len(), 2);
    let cl = c.method(CL).unwrap();
    assert_eq!(cl.memory.kind, MemoryKind::Rules);
    assert!(cl.memory.count > 0 && cl.cpu_seconds > 0.0);
    // The last checkpoint is the final policy: the curve's mean is the table's mean.
    let last_mean = cl.curve.as_ref().unwrap().last().unwrap().mean;
    assert!((last_mean - cl.test.summary.unwrap().mean.point).abs() < 1e-12);
    assert!(
        c.headline.text.contains("362032 cells"),
        "{}",
        c.headline.text
    );

    let two = run(&spec, 2);
    let a = comparison_without_timing(serde_json::to_value(&one.comparison).unwrap());
    let b = comparison_without_timing(serde_json::to_value(&two.comparison).unwrap());
    assert_eq!(a, b, "1 and 2 threads give the same comparison");

    let dir_guard = tempfile::Builder::new()
        .prefix("cl-bench-compare-")
        .tempdir()
        .unwrap();
    let dir = dir_guard.path().join("scratch");
    write_comparison(&dir, &one).unwrap();
    for f in [
        "comparison.json",
        "COMPARISON.md",
        "curves.svg",
        "curves.png",
        "reference.svg",
        "reference.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} is written");
    }
    let md = std::fs::read_to_string(dir.join("COMPARISON.md")).unwrap();
    assert!(
        md.contains("| tabular Q-learning, 20× budget | 2 |"),
        "{md}"
    );
}

#[test]
fn an_external_method_is_a_row_and_a_foreign_reference_set_is_refused() {
    // The external row and the refusal need the references and the ZN PID, not the learners' runs (the test above
    // runs those).
    let mut spec = tiny();
    spec.learners.clear();
    let base = run(&spec, 2).comparison;
    let seeds = &base.test_reference_seeds;
    let pid = &base.pid_test_mse;
    let runs: Vec<String> = (1..=3)
        .map(|k| {
            let mse: Vec<String> = pid
                .iter()
                .map(|p| format!("{}", p * (0.5 + 0.1 * k as f64)))
                .collect();
            format!(r#"{{"seed": {k}, "mse": [{}]}}"#, mse.join(", "))
        })
        .collect();
    let file = |seeds: &[u64]| {
        format!(
            r#"{{"format": "cl-control/external-method/1", "method": "dqn", "label": "DQN", "steps": 500,
               "memory": {{"kind": "weights", "count": 100, "bytes": 800}}, "cpu_seconds_per_run": 1.5,
               "test": {{"reference_seeds": {seeds:?}, "pid_mse": {pid:?}, "runs": [{}]}},
               "curve": [{{"steps": 500, "runs": [{}]}}]}}"#,
            runs.join(", "),
            runs.join(", ")
        )
    };
    let dir_guard = tempfile::Builder::new()
        .prefix("cl-bench-compare-ext-")
        .tempdir()
        .unwrap();
    let dir = dir_guard.path().join("scratch");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dqn.json");
    std::fs::write(&path, file(seeds)).unwrap();
    let dqn = ExternalMethod::read(&path).unwrap();
    let fixed: Vec<&dyn FixedMethod> = Vec::new();
    let c = compare(&spec, &fixed, std::slice::from_ref(&dqn))
        .unwrap()
        .comparison;
    let row = c.method("dqn").unwrap();
    assert!(row.label.contains("outside the harness"));
    let s = row.test.summary.unwrap();
    assert!(
        (s.mean.point - 0.7).abs() < 1e-9,
        "mean of 0.6, 0.7, 0.8: {}",
        s.mean.point
    );
    assert_eq!(s.probability_of_improvement.point, 1.0);
    assert_eq!(row.cpu_seconds, 4.5);

    let mut other = seeds.clone();
    other[0] += 1000;
    std::fs::write(&path, file(&other)).unwrap();
    let foreign = ExternalMethod::read(&path).unwrap();
    let err = compare(&spec, &fixed, &[foreign]).unwrap_err().to_string();
    assert!(err.contains("test.reference_seeds"), "{err}");
}

#[test]
fn a_learner_on_its_own_task_must_share_the_comparisons_references() {
    use cl_compare::Learning;
    let mut spec = tiny();
    spec.learners.retain(|l| l.name == "cl_sample_efficient");
    let Learning::ClOnTask(_, task) = &mut spec.learners[0].learning else {
        panic!("cl_sample_efficient learns on its own task");
    };
    task.reference_sets.test.first += 1;
    let fixed: Vec<&dyn FixedMethod> = Vec::new();
    let err = compare(&spec, &fixed, &[]).unwrap_err().to_string();
    assert!(
        err.contains("cl_sample_efficient.task.reference_sets"),
        "{err}"
    );
}
