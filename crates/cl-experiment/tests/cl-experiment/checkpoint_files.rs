//! Corrupt, truncated, wrong-version and wrong-problem checkpoints give clear errors, and the loader never panics.
//!
//! A checkpoint is the protocol's record around the training run in `run_file`'s format (`training`): the edits
//! below reach both.

use arm_task::config::TaskConfig;
use arm_task::task::Task;
use bench_base::ProtocolConfig;
use bench_base::error::{BenchError, chain};
use cl_core::LearnerConfig;
use cl_experiment::checkpoint::{Expected, Restored, RunStateOf, checkpoint_path};
use cl_experiment::protocol::{RunOptions, run_protocol};
use cl_experiment::run_files::RunFiles;
use proptest::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

fn protocol() -> ProtocolConfig {
    ProtocolConfig {
        runs: 1,
        iterations: 300,
        checkpoint_every: 100,
        reward_window: 50,
        seed: 3,
        acceptable_factor: 2.0,
    }
}

fn task_config() -> TaskConfig {
    let mut t = TaskConfig::paper();
    t.reference.eval_segments = 2;
    t
}

struct Fixture {
    task: Task,
    learner: LearnerConfig,
    protocol: ProtocolConfig,
    text: String,
}

/// A valid checkpoint of run 0 of `cl` after 150 iterations.
fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let task = Task::new(task_config()).unwrap();
        let learner = LearnerConfig::recommended();
        let protocol = protocol();
        let dir_guard = tempfile::Builder::new()
            .prefix("cl-bench-ckfiles-")
            .tempdir()
            .unwrap();
        let dir = dir_guard.path().join("scratch");
        let progress = RunFiles::new(Some(dir.clone()));
        let options = RunOptions {
            stop_after: Some(150),
            ..RunOptions::default()
        };
        let o = run_protocol(&task, "cl", &learner, &protocol, options, &progress);
        assert_eq!(o.stopped, vec![0]);
        let text = std::fs::read_to_string(checkpoint_path(&dir, "cl", 0)).unwrap();
        Fixture {
            task,
            learner,
            protocol,
            text,
        }
    })
}

type Loaded<'t> = Restored<'t, Task, LearnerConfig>;

/// The fixture's run as a checkpoint must match it.
fn expected(task: &Task) -> Expected<'_, Task, LearnerConfig> {
    let f = fixture();
    Expected {
        task,
        config: "cl",
        agent: &f.learner,
        protocol: &f.protocol,
        run: 0,
    }
}

fn parse(text: &str) -> Result<Loaded<'static>, BenchError> {
    parse_with(text, &fixture().task, &fixture().protocol, 0)
}

/// The checkpoint `text` parsed, checked and restored as run `run` of `protocol` on `task`.
fn parse_with<'t>(
    text: &str,
    task: &'t Task,
    protocol: &'t ProtocolConfig,
    run: usize,
) -> Result<Loaded<'t>, BenchError> {
    let f = fixture();
    let expected = Expected {
        task,
        config: "cl",
        agent: &f.learner,
        protocol,
        run,
    };
    let path = Path::new("ck.json");
    RunStateOf::<Task, LearnerConfig>::parse(text, path, &expected)?.restore(path, &expected)
}

/// The fixture edited as JSON and sealed again, so the edit reaches the checks behind the checksum.
fn edit(f: impl FnOnce(&mut serde_json::Value)) -> String {
    let object = bench_base::checksum::unseal(&fixture().text).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&object).unwrap();
    f(&mut v);
    bench_base::checksum::seal(&serde_json::to_string(&v).unwrap())
}

#[test]
fn the_valid_checkpoint_loads() {
    let state = parse(&fixture().text).unwrap();
    assert_eq!(state.run.done(), 150);
    assert_eq!(state.record.checkpoints.len(), 1);
    assert_eq!(
        state.run.agent().learner().problem(),
        fixture().task.problem()
    );
}

#[test]
fn bad_checkpoints_give_clear_errors() {
    let good = &fixture().text;
    let cases: Vec<(&str, String, &str)> = vec![
        ("empty", String::new(), "corrupt or truncated"),
        (
            "truncated",
            good[..good.len() / 2].to_string(),
            "corrupt or truncated",
        ),
        ("not json", "checkpoint".into(), "corrupt or truncated"),
        (
            "a rule file",
            r#"{"format": "cl-core/rules", "version": 1}"#.into(),
            "not a checkpoint",
        ),
        (
            "no format",
            edit(|v| v["format"] = serde_json::Value::Null),
            "not a checkpoint",
        ),
        (
            "future version",
            edit(|v| v["version"] = 4.into()),
            "version 4",
        ),
        (
            "no checksum",
            bench_base::checksum::unseal(good).unwrap(),
            "no checksum",
        ),
        (
            "stream before its time",
            edit(|v| v["training"]["episode"]["stream"]["current"]["start_time"] = (-1e300).into()),
            "does not contain the run's time",
        ),
        (
            "stream after its time",
            edit(|v| v["training"]["episode"]["stream"]["current"]["start_time"] = 1e300.into()),
            "does not contain the run's time",
        ),
        (
            "segment too long",
            edit(|v| v["training"]["episode"]["stream"]["current"]["duration"] = 1e300.into()),
            "duration",
        ),
        (
            "segment target",
            edit(|v| v["training"]["episode"]["stream"]["current"]["to"] = 7.0.into()),
            "outside the targets",
        ),
        (
            "no version",
            edit(|v| v["version"] = serde_json::Value::Null),
            "version <missing>",
        ),
        (
            "unknown field",
            edit(|v| v["extra"] = 1.into()),
            "invalid checkpoint",
        ),
        (
            "wrong type",
            edit(|v| v["training"]["done"] = "many".into()),
            "invalid checkpoint",
        ),
        (
            "missing field",
            edit(|v| {
                v["training"]["episode"]
                    .as_object_mut()
                    .unwrap()
                    .remove("arm");
            }),
            "invalid checkpoint",
        ),
        ("other run", edit(|v| v["run"] = 1.into()), "not cl run 0"),
        (
            "other config",
            edit(|v| v["config"] = "cl_paper".into()),
            "not cl run 0",
        ),
        (
            "other task",
            edit(|v| v["training"]["task"]["actions"] = 9.into()),
            "another task",
        ),
        (
            "other protocol",
            edit(|v| v["protocol"]["seed"] = 4.into()),
            "another protocol",
        ),
        (
            "done 0",
            edit(|v| v["training"]["done"] = 0.into()),
            "done = 0",
        ),
        (
            "done past the end",
            edit(|v| v["training"]["done"] = 300.into()),
            "done = 300",
        ),
        (
            "done without its windows",
            edit(|v| v["training"]["done"] = 210.into()),
            "reward curve",
        ),
        (
            "evaluations missing",
            edit(|v| v["checkpoints"] = serde_json::json!([])),
            "evaluations",
        ),
        (
            "values",
            edit(|v| v["training"]["episode"]["values"] = serde_json::json!([0.0])),
            "one finite value per detector",
        ),
        (
            "stream",
            edit(|v| v["training"]["episode"]["stream"]["config"]["steepness"] = 1.0.into()),
            "the task's training reference",
        ),
        (
            "learner version",
            edit(|v| v["training"]["agent"]["learner"]["version"] = 99.into()),
            "learner",
        ),
        (
            "learner rules",
            edit(|v| v["training"]["agent"]["learner"]["rules"] = serde_json::json!([])),
            "learner",
        ),
        (
            "learner config",
            // The embedded rule file's checksum refuses the edit before the configurations are compared.
            edit(|v| v["training"]["agent"]["learner"]["config"]["target"]["gamma"] = 0.5.into()),
            "checksum",
        ),
    ];
    for (name, text, needle) in cases {
        assert_ne!(&text, good, "case {name} did not change the file");
        match parse(&text) {
            Err(e @ BenchError::Format { .. }) => {
                let BenchError::Format { path, .. } = &e else {
                    unreachable!()
                };
                assert_eq!(path, Path::new("ck.json"), "case {name}");
                let message = chain(&e);
                assert!(message.contains(needle), "case {name}: {message}");
            }
            Err(other) => panic!("case {name}: not a format error: {other}"),
            Ok(_) => panic!("case {name}: accepted"),
        }
    }
}

#[test]
fn flipped_bits_are_refused_by_the_checksum() {
    let good = fixture().text.as_bytes();
    let stride = (good.len() / 400).max(1);
    for i in (0..good.len()).step_by(stride) {
        for bit in 0..8 {
            let mut bytes = good.to_vec();
            bytes[i] ^= 1 << bit;
            let text = String::from_utf8_lossy(&bytes);
            match parse(&text) {
                Err(BenchError::Format { path, .. }) => assert_eq!(path, Path::new("ck.json")),
                Err(other) => panic!("bit {bit} of byte {i}: not a format error: {other}"),
                Ok(_) => panic!("bit {bit} of byte {i} flipped: accepted"),
            }
        }
    }
    let mut bytes = good.to_vec();
    let digit = good.len() / 2
        + good[good.len() / 2..]
            .iter()
            .position(u8::is_ascii_digit)
            .unwrap();
    bytes[digit] ^= 1;
    let Err(e @ BenchError::Format { .. }) = parse(&String::from_utf8(bytes).unwrap()) else {
        panic!("a changed digit was accepted");
    };
    let message = chain(&e);
    assert!(message.contains("checksum mismatch"), "{message}");
}

#[test]
fn a_checkpoint_of_another_problem_is_refused() {
    let mut other = task_config();
    other.detectors[2].features = 10;
    let other = Task::new(other).unwrap();
    let Err(BenchError::Format { message, .. }) =
        parse_with(&fixture().text, &other, &protocol(), 0)
    else {
        panic!("accepted for another problem");
    };
    assert!(message.contains("another task"), "{message}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: test_support::json_fuzz::cases(64), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let text = String::from_utf8_lossy(&bytes);
        prop_assert!(parse(&text).is_err());
    }

    #[test]
    fn mutated_checkpoints_never_panic(
        edits in proptest::collection::vec((any::<proptest::sample::Index>(), any::<u8>()), 1..6),
        cut in any::<proptest::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let mut bytes = fixture().text.clone().into_bytes();
        for (at, b) in edits {
            let i = at.index(bytes.len());
            bytes[i] = b;
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len()));
        }
        let text = String::from_utf8_lossy(&bytes);
        // Either a clear error or a checkpoint that passes every check: never a panic.
        if let Ok(state) = parse(&text) {
            prop_assert!(state.run.done() > 0 && state.run.done() < 300);
        }
    }

    /// Edits of the checkpoint's JSON, sealed again, reach the checks behind the checksum: a checkpoint that passes
    /// them continues to the end of its run (or fails it with an error), within the time limit.
    #[test]
    fn resealed_edited_checkpoints_are_refused_or_continue(m in test_support::json_fuzz::mutation()) {
        let text = test_support::json_fuzz::mutate(&fixture().text, &m, true);
        let (send, receive) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let f = fixture();
            let outcome = parse(&text).map(|state| {
                cl_experiment::protocol::resume_run(
                    &expected(&f.task),
                    state,
                    RunOptions::default(),
                    &cl_experiment::protocol::Silent,
                )
                .map(|r| r.summary.mse)
            });
            let _ = send.send(outcome.map(|r| r.map_err(|e| chain(&e))).map_err(|e| chain(&e)));
        });
        match receive.recv_timeout(std::time::Duration::from_secs(20)) {
            Ok(Err(message)) => prop_assert!(message.contains("ck.json"), "no file named: {message}"),
            Ok(Ok(Ok(mse))) => prop_assert!(mse.is_finite() && mse >= 0.0, "a continued run of MSE {mse}"),
            Ok(Ok(Err(_))) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => prop_assert!(false, "a hang"),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => prop_assert!(false, "a panic"),
        }
    }
}
