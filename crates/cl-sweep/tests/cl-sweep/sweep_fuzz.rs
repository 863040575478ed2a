//! Fuzz targets over a sweep's arguments: generated specifications (learners with adversarial names, presets and
//! overrides of their learner fields, the task's fields, seeds, runs and iterations) and shard arguments (`--shard
//! I/N` and the Slurm variables).
//!
//! A specification must be refused with an error naming its field, or give cells that start a run (the first cell's
//! learner trains one iteration on the specification's task); a shard argument must be refused naming the flag or
//! the variable, or give a shard that holds its cell. Never a panic. The normal test run tries 64 specifications
//! and 512 shard arguments; `PROPTEST_CASES=N` is the long run (`docs/reliability.md`).

use arm_task::task::Task;
use bench_base::error::BenchError;
use cl_experiment::protocol::{RunOptions, Silent, run_protocol};
use cl_sweep::sweep::{Preset, Shard, SweepSpec};
use proptest::prelude::*;
use toml::Value;

use test_support::json_fuzz::cases;

/// Every leaf path of `v` (dotted keys; arrays are leaves).
fn leaves(v: &Value, prefix: &str, out: &mut Vec<String>) {
    if let Value::Table(t) = v {
        for (k, child) in t {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            leaves(child, &path, out);
        }
    } else {
        out.push(prefix.to_string());
    }
}

/// The leaf paths of the learner configuration and of the task, where overrides are laid.
fn fields() -> &'static (Vec<String>, Vec<String>) {
    static F: std::sync::OnceLock<(Vec<String>, Vec<String>)> = std::sync::OnceLock::new();
    F.get_or_init(|| {
        let mut learner = Vec::new();
        leaves(
            &Value::try_from(cl_core::LearnerConfig::recommended()).unwrap(),
            "",
            &mut learner,
        );
        let mut task = Vec::new();
        leaves(
            &Value::try_from(arm_task::config::TaskConfig::paper()).unwrap(),
            "",
            &mut task,
        );
        (learner, task)
    })
}

fn toml_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        3 => prop_oneof![
            Just(0.0),
            Just(-1.0),
            Just(1e308),
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(5e-324),
            Just(0.5),
            any::<f64>(),
        ]
        .prop_map(Value::Float),
        3 => prop_oneof![Just(0i64), Just(-1), Just(i64::MAX), Just(1 << 40), 0..10_000i64, any::<i64>()]
            .prop_map(Value::Integer),
        1 => any::<bool>().prop_map(Value::Boolean),
        1 => "[a-z_ ]{0,10}".prop_map(Value::String),
        1 => Just(Value::Array(vec![])),
        1 => Just(Value::Table(toml::Table::new())),
    ]
}

/// `path` (dotted) set to `v` in `t`, making the tables on the way.
fn set(t: &mut toml::Table, path: &str, v: Value) {
    let mut keys: Vec<&str> = path.split('.').collect();
    let last = keys.pop().unwrap_or_default();
    let mut at = t;
    for k in keys {
        let next = at
            .entry(k)
            .or_insert_with(|| Value::Table(toml::Table::new()));
        if !next.is_table() {
            *next = Value::Table(toml::Table::new());
        }
        let Value::Table(inner) = next else {
            unreachable!()
        };
        at = inner;
    }
    at.insert(last.to_string(), v);
}

/// Overrides: up to three of the known fields (or, in one case of eight, an unknown one) set to adversarial values.
fn overrides(task: bool) -> impl Strategy<Value = toml::Table> {
    proptest::collection::vec((any::<usize>(), any::<bool>(), toml_value()), 0..3).prop_map(
        move |edits| {
            let (learner, tasks) = fields();
            let known = if task { tasks } else { learner };
            let mut t = toml::Table::new();
            for (i, unknown, v) in edits {
                let path = if unknown && i % 4 == 0 {
                    "no_such.field".to_string()
                } else {
                    known[i % known.len()].clone()
                };
                set(&mut t, &path, v);
            }
            t
        },
    )
}

fn name() -> impl Strategy<Value = String> {
    prop_oneof![
        30 => "[a-z][a-z0-9_-]{0,8}",
        1 => Just(String::new()),
        1 => "[a-z./ |é]{1,6}",
        1 => "[a-z]{65,70}",
    ]
}

fn preset() -> impl Strategy<Value = Value> {
    let names: Vec<Value> = Preset::ALL
        .iter()
        .map(|p| {
            Value::String(
                serde_json::to_value(p)
                    .unwrap()
                    .as_str()
                    .unwrap()
                    .to_string(),
            )
        })
        .collect();
    prop_oneof![
        30 => proptest::sample::select(names),
        1 => Just(Value::String("no-such-preset".into())),
        1 => Just(Value::Integer(3)),
    ]
}

fn learner() -> impl Strategy<Value = Value> {
    let overrides = prop_oneof![1 => Just(toml::Table::new()), 1 => overrides(false)];
    (name(), preset(), overrides).prop_map(|(name, preset, overrides)| {
        let mut t = toml::Table::new();
        t.insert("name".into(), Value::String(name));
        t.insert("preset".into(), preset);
        if !overrides.is_empty() {
            t.insert("overrides".into(), Value::Table(overrides));
        }
        Value::Table(t)
    })
}

fn count() -> impl Strategy<Value = Value> {
    prop_oneof![
        20 => (1i64..4).prop_map(Value::Integer),
        1 => Just(Value::Integer(0)),
        1 => Just(Value::Integer(-1)),
        1 => Just(Value::Integer(10_001)),
        1 => Just(Value::Integer(i64::MAX)),
        1 => Just(Value::Float(2.5)),
    ]
}

/// A generated specification as TOML text.
fn spec() -> impl Strategy<Value = String> {
    (
        prop_oneof![16 => Just("quick"), 2 => Just("paper"), 1 => Just("other")],
        proptest::option::of(count()),
        proptest::option::of(prop_oneof![
            2 => Just(Value::Integer(2)),
            1 => Just(Value::Integer(0)),
            1 => Just(Value::Integer(i64::MAX)),
            12 => (1i64..2_000).prop_map(Value::Integer)
        ]),
        prop_oneof![
            1 => Just(Value::Integer(0)),
            1 => Just(Value::Integer(i64::MAX)),
            1 => Just(Value::Integer(-3)),
            12 => (0i64..100).prop_map(Value::Integer)
        ],
        count(),
        prop_oneof![1 => Just(Vec::new()), 8 => proptest::collection::vec(learner(), 1..4)],
        proptest::option::weighted(0.3, overrides(true)),
    )
        .prop_map(
            |(protocol, runs, iterations, first, seeds, learners, task)| {
                let mut t = toml::Table::new();
                t.insert("protocol".into(), Value::String(protocol.into()));
                if let Some(r) = runs {
                    t.insert("runs".into(), r);
                }
                if let Some(i) = iterations {
                    t.insert("iterations".into(), i);
                }
                let mut s = toml::Table::new();
                s.insert("first".into(), first);
                s.insert("count".into(), seeds);
                t.insert("seeds".into(), Value::Table(s));
                t.insert("learners".into(), Value::Array(learners));
                if let Some(task) = task {
                    t.insert("task".into(), Value::Table(task));
                }
                toml::to_string(&t).unwrap_or_default()
            },
        )
}

/// The fields of a specification an error may name (`learners × seeds.count` for the number of cells).
const SPEC_FIELDS: [&str; 5] = ["runs", "iterations", "seeds.", "learners", "task"];

/// Reads `text` as a specification and starts its first cell: `Err` for a refusal, with its message.
fn drive(text: &str) -> Result<(), String> {
    let spec = SweepSpec::from_toml(text).map_err(|e| match &e {
        BenchError::Config { field, .. } if !SPEC_FIELDS.iter().any(|f| field.starts_with(f)) => {
            format!("a field without a name in the specification: {e}")
        }
        _ => bench_base::error::chain(&e),
    })?;
    let cells = spec
        .cells()
        .map_err(|e| format!("cells() after from_toml: {e}"))?;
    let protocol = spec
        .protocol()
        .map_err(|e| format!("protocol() after from_toml: {e}"))?;
    let task = spec
        .task()
        .map_err(|e| format!("task() after from_toml: {e}"))?;
    let task = Task::new(task).map_err(|e| format!("a validated task that does not build: {e}"))?;
    let first = &cells[0];
    let protocol = bench_base::ProtocolConfig {
        runs: 1,
        seed: first.master_seed,
        ..protocol
    };
    if protocol.iterations < 2 {
        return Ok(());
    }
    let options = RunOptions {
        stop_after: Some(1),
        ..RunOptions::default()
    };
    let o = run_protocol(
        &task,
        &first.name,
        &first.learner,
        &protocol,
        options,
        &Silent,
    );
    if o.stopped == [0] {
        Ok(())
    } else {
        Err(format!(
            "a validated cell that does not start: {:?}",
            o.failed
        ))
    }
}

fn shard_text() -> impl Strategy<Value = String> {
    let number = prop_oneof![
        Just("0".to_string()),
        Just("1".to_string()),
        Just("-1".to_string()),
        Just(u64::MAX.to_string()),
        Just("18446744073709551616".to_string()),
        Just(" 2".to_string()),
        Just("+3".to_string()),
        Just(String::new()),
        (0u32..10).prop_map(|n| n.to_string()),
        "[0-9]{1,25}",
    ];
    prop_oneof![
        4 => (number.clone(), prop_oneof![Just("/"), Just("//"), Just(" / "), Just("\\")], number)
            .prop_map(|(i, s, n)| format!("{i}{s}{n}")),
        1 => any::<String>(),
    ]
}

/// Checks one shard argument: refused naming the flag, or a shard that holds its cells.
fn check_shard(text: &str) -> Result<(), TestCaseError> {
    match Shard::parse(text) {
        Ok(s) => {
            prop_assert!(s.index < s.count, "{text:?} gave {s:?}");
            prop_assert!(s.runs(s.index) && (s.count == 1 || !s.runs(s.index + 1)));
        }
        Err(e) => {
            let message = e.to_string();
            prop_assert!(message.contains("--shard"), "{message}");
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(64), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn generated_specifications_start_their_cells_or_name_the_field(text in spec()) {
        if let Err(message) = drive(&text) {
            prop_assert!(
                !message.is_empty()
                    && message.len() < 4000
                    && !message.contains("after from_toml")
                    && !message.contains("a validated")
                    && !message.contains("without a name"),
                "{message}\n{text}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(512), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn shard_arguments_give_a_shard_or_name_the_flag(text in shard_text()) {
        check_shard(&text)?;
    }

    #[test]
    fn slurm_variables_give_a_shard_or_name_the_variable(
        id in proptest::option::of(shard_text()),
        count in proptest::option::of(shard_text()),
        min in proptest::option::of(shard_text()),
    ) {
        let var = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => id.clone(),
            "SLURM_ARRAY_TASK_COUNT" => count.clone(),
            "SLURM_ARRAY_TASK_MIN" => min.clone(),
            _ => None,
        };
        match Shard::from_slurm(var) {
            Ok(Some(s)) => prop_assert!(s.index < s.count, "{s:?}"),
            Ok(None) => prop_assert!(id.is_none() || count.is_none()),
            Err(e) => prop_assert!(e.to_string().contains("SLURM_ARRAY_TASK_"), "{e}"),
        }
    }
}

#[test]
fn the_documented_specification_starts_its_cells() {
    let text = "protocol = \"quick\"\nseeds = { first = 1, count = 2 }\n[[learners]]\nname = \"cl\"\npreset = \"paper\"\n";
    assert_eq!(drive(text), Ok(()));
}

/// The generator reaches valid specifications, not only refusals: the target would otherwise test the first check.
#[test]
fn the_generated_specifications_are_valid_often_enough() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let valid = (0..200)
        .filter(|_| {
            let t = spec().new_tree(&mut runner).unwrap().current();
            let d = drive(&t);
            if std::env::var("SHOW").is_ok() {
                eprintln!("{d:?}\n{t}");
            }
            d.is_ok()
        })
        .count();
    assert!(
        valid >= 20,
        "{valid} of 200 generated specifications are valid"
    );
}

/// Found by `generated_specifications_start_their_cells_or_name_the_field`: `iterations = 0` in a specification was
/// refused as `protocol.iterations`, a field the specification does not have; so was a count of iterations that the
/// preset's reward window or checkpoints do not divide into few enough parts.
#[test]
fn a_bad_iterations_is_refused_naming_the_specifications_field() {
    for (iterations, preset) in [
        (0u64, "quick"),
        (1_000_000_000, "paper"),
        (u64::MAX, "quick"),
    ] {
        let text = format!(
            "protocol = \"{preset}\"\niterations = {}\nseeds = {{ first = 1, count = 1 }}\n[[learners]]\nname = \"cl\"\npreset = \"paper\"\n",
            iterations.min(i64::MAX as u64)
        );
        let Err(BenchError::Config { field, .. }) = SweepSpec::from_toml(&text) else {
            panic!("{iterations}: accepted");
        };
        assert_eq!(field, "iterations", "{iterations} under {preset}");
    }
}

/// Found by `generated_specifications_start_their_cells_or_name_the_field`: a subnormal `task.voltage_limit` passed
/// the checks and failed when the task was built (the actions' voltages, and so their labels, were all one), after
/// the sweep had claimed its output directory; it is refused naming the field, as by `train --config`.
#[test]
fn a_voltage_limit_whose_actions_are_one_voltage_is_refused_naming_it() {
    for limit in ["5e-324", "1e-300", "0.0009"] {
        let text = format!(
            "protocol = \"quick\"\nseeds = {{ first = 1, count = 1 }}\n[[learners]]\nname = \"cl\"\npreset = \"paper\"\n[task]\nvoltage_limit = {limit}\n"
        );
        let Err(BenchError::Config { field, .. }) = SweepSpec::from_toml(&text) else {
            panic!("{limit}: accepted");
        };
        assert_eq!(field, "task.voltage_limit", "{limit}");
    }
}
