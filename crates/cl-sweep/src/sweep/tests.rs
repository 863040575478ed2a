//! The sweep's specification, cells, shards and merge.

use super::*;

const SPEC: &str = r#"
protocol = "quick"
runs = 2
iterations = 400
seeds = { first = 7, count = 3 }

[[learners]]
name = "cl"
preset = "recommended"

[[learners]]
name = "cl_paper"
preset = "paper"
"#;

#[test]
fn cells_are_learner_major_and_shards_partition_them() {
    let spec = SweepSpec::from_toml(SPEC).unwrap();
    let cells = spec.cells().unwrap();
    let seeds: Vec<_> = cells
        .iter()
        .map(|c| (c.name.as_str(), c.master_seed))
        .collect();
    assert_eq!(
        seeds,
        [
            ("cl", 7),
            ("cl", 8),
            ("cl", 9),
            ("cl_paper", 7),
            ("cl_paper", 8),
            ("cl_paper", 9)
        ]
    );
    for n in 1..=8 {
        for c in &cells {
            let owners = (0..n).filter(|&i| Shard::new(i, n).unwrap().runs(c.index));
            assert_eq!(owners.count(), 1);
        }
    }
}

#[test]
fn a_task_table_is_laid_over_the_paper_task_and_checked() {
    let spec = SweepSpec::from_toml(SPEC).unwrap();
    assert_eq!(spec.task().unwrap(), TaskConfig::paper());
    assert!(!serde_json::to_string(&spec).unwrap().contains("\"task\""));
    let offset = format!(
        "{SPEC}\n[task]\nexclusive = [[\"e_theta0\", \"e_theta\"], [\"e_theta0\", \"off\"], [\"e_theta\", \"off\"]]\n{}",
        r#"
[[task.detectors]]
name = "e_theta0"
signal = "position_error"
features = 22
min = -0.39
max = 0.39

[[task.detectors]]
name = "e_theta"
signal = "position_error"
features = 22
min = -1.57
max = 1.57

[[task.detectors]]
name = "off"
signal = "position_error"
features = 22
min = -0.37
max = 0.41
"#
    );
    let task = SweepSpec::from_toml(&offset).unwrap().task().unwrap();
    assert_eq!(task.detectors.len(), 3);
    assert_eq!(task.exclusive.len(), 3);
    assert_eq!(task.control_period, TaskConfig::paper().control_period);
    let bad = offset.replace("features = 22\nmin = -0.37", "features = 0\nmin = -0.37");
    match SweepSpec::from_toml(&bad) {
        Err(BenchError::Config { field, .. }) => {
            assert!(field.starts_with("task.detectors[2]"), "{field}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_committed_sample_efficient_sweep_runs_the_named_task() {
    let text = include_str!("../../../../docs/results/sample-efficient/sweep.toml");
    let spec = SweepSpec::from_toml(text).unwrap();
    assert_eq!(spec.task().unwrap(), TaskConfig::sample_efficient());
    assert_eq!(
        spec.cells().unwrap()[0].learner,
        LearnerConfig::sample_efficient()
    );
}

#[test]
fn shards_parse_and_come_from_slurm() {
    assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
    for bad in ["4/4", "1", "a/2", "0/0", "-1/3"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    let env = |pairs: &'static [(&'static str, &'static str)]| {
        move |k: &str| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    };
    assert_eq!(Shard::from_slurm(env(&[])).unwrap(), None);
    let s = Shard::from_slurm(env(&[
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]));
    assert_eq!(s.unwrap(), Some(Shard { index: 3, count: 4 }));
    let s = Shard::from_slurm(env(&[
        ("SLURM_ARRAY_TASK_ID", "4"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
    ]));
    assert_eq!(s.unwrap(), Some(Shard { index: 3, count: 4 }));
    let e = Shard::from_slurm(env(&[
        ("SLURM_ARRAY_TASK_ID", "4"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]));
    assert!(
        matches!(e, Err(BenchError::Config { ref field, .. }) if field == "SLURM_ARRAY_TASK_ID")
    );
}

#[test]
fn bad_specifications_name_the_field() {
    let cases = [
        (SPEC.replace("count = 3", "count = 0"), "seeds.count"),
        (
            SPEC.replace("name = \"cl_paper\"", "name = \"cl\""),
            "learners[1].name",
        ),
        (
            SPEC.replace("name = \"cl_paper\"", "name = \"a b\""),
            "learners[1].name",
        ),
        (SPEC.replace("runs = 2", "runs = 0"), "runs"),
        (
            SPEC.replace("iterations = 400", "iterations = 0"),
            "iterations",
        ),
    ];
    for (text, field) in cases {
        match SweepSpec::from_toml(&text) {
            Err(BenchError::Config { field: f, .. }) => assert_eq!(f, field, "{text}"),
            other => panic!("{field}: {other:?}"),
        }
    }
    let unknown = SPEC.replace("protocol = \"quick\"", "protocol = \"quick\"\nshards = 3");
    assert!(matches!(
        SweepSpec::from_toml(&unknown),
        Err(BenchError::ConfigParse(_))
    ));
}

#[test]
fn overrides_are_laid_over_the_preset_and_validated() {
    let spec = SweepSpec::from_toml(SPEC).unwrap();
    let base = toml::Table::try_from(LearnerConfig::recommended()).unwrap();
    // Any top-level field of the preset, replaced by itself, leaves the configuration as it is.
    let (key, value) = base.iter().next().unwrap();
    let mut l = spec.learners[0].clone();
    l.overrides.insert(key.clone(), value.clone());
    assert_eq!(with_overrides(0, &l).unwrap(), LearnerConfig::recommended());
    l.overrides
        .insert("no_such_field".into(), toml::Value::Integer(1));
    assert!(
        matches!(with_overrides(0, &l), Err(BenchError::Config { ref field, .. }) if field == "learners[0].overrides")
    );
}
