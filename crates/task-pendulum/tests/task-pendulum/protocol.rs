//! The protocol on the user's task, through the public API: the CL learner and the user's tabular Q agent run as
//! independent runs evaluated at checkpoints, stop with their checkpoint files, resume from them and end with the
//! results of the uninterrupted runs; a second resume keeps the finished runs.

use bench_base::error::BenchError;
use cl_compare::Memory;
use cl_core::LearnerConfig;
use cl_experiment::agents::Values;
use cl_experiment::protocol::ProtocolConfig;
use cl_experiment::protocol::{
    AgentFactory, CheckpointInterval, RunOptions, RunResult, Silent, run_protocol,
};
use cl_experiment::report::ClCensus;
use cl_experiment::run_files::RunFiles;
use learning_task::{LearningTask, SetName};
use task_pendulum::{Balance, Pendulum};

use crate::TableQ;

fn protocol() -> ProtocolConfig {
    ProtocolConfig {
        runs: 2,
        iterations: 20_000,
        checkpoint_every: 5_000,
        reward_window: 1_000,
        seed: 11,
        acceptable_factor: 2.0,
    }
}

/// `runs` without their timing and their kept files, their census passed through `census`.
fn untimed<E, C, L>(
    mut runs: Vec<RunResult<E, C, L>>,
    census: impl Fn(&mut C),
) -> Vec<RunResult<E, C, L>> {
    for r in &mut runs {
        r.summary.wall_seconds = 0.0;
        r.rules_json = None;
        census(&mut r.summary.scores.memory);
    }
    runs
}

/// The runs of `$spec` on `$task` stopped at 7 500 iterations and resumed from their checkpoint files are the
/// uninterrupted runs, timing aside; resumed again, the finished runs are kept. (A macro: a generic function's bound
/// `BenchError: From<PolicyError>` would shadow `BenchError: From<BenchError>` for the task's evaluation errors.)
macro_rules! stops_and_resumes {
    ($task:expr, $name:expr, $spec:expr, $census:expr) => {{
        let (task, name, spec) = ($task, $name, $spec);

        let p = protocol();
        let whole = run_protocol(task, name, spec, &p, RunOptions::default(), &Silent);
        assert!(whole.failed.is_empty(), "{name}: {:?}", whole.failed);
        let dir_guard = tempfile::Builder::new()
            .prefix(&format!("task-pendulum-protocol-{name}-"))
            .tempdir()
            .unwrap();
        let dir = dir_guard.path().join("scratch");
        std::fs::create_dir_all(&dir).unwrap();
        let files = RunFiles::new(Some(dir.clone()));
        let mut options = RunOptions {
            keep_rules: true,
            checkpoints: CheckpointInterval::every(5_000),
            stop_after: Some(7_500),
            resume: false,
        };
        let stopped = run_protocol(task, name, spec, &p, options, &files);
        assert_eq!(stopped.stopped, vec![0, 1], "{name}");
        let checkpoint = dir.join(format!("{name}-0.checkpoint.json"));
        let text = std::fs::read_to_string(&checkpoint).unwrap();
        assert!(
            text.contains("\"training\":{\"format\":\"cl-bench/agent-checkpoint\""),
            "{name}: {text:.300}"
        );
        options.stop_after = None;
        options.resume = true;
        let resumed = run_protocol(task, name, spec, &p, options, &files);
        assert!(resumed.failed.is_empty(), "{name}: {:?}", resumed.failed);
        assert!(
            !checkpoint.exists(),
            "{name}: the checkpoint goes once the result is written"
        );
        let (whole_runs, resumed_runs) =
            (untimed(whole.runs, $census), untimed(resumed.runs, $census));
        assert_eq!(resumed_runs, whole_runs, "{name}: resumed as uninterrupted");
        let kept = run_protocol(task, name, spec, &p, options, &files);
        assert_eq!(
            untimed(kept.runs, $census),
            whole_runs,
            "{name}: the finished runs are kept"
        );
        whole_runs
    }};
}

#[test]
fn the_protocol_runs_cl_and_a_users_agent_on_the_users_task_and_resumes_them_exactly() {
    // The table's memory in bytes counts the capacity of its vectors, which a restored table allocates differently:
    // its count, scores and state are compared, its bytes not.
    let task = Balance::new(Pendulum::standard()).unwrap();
    let cl = stops_and_resumes!(
        &task,
        "cl",
        &LearnerConfig::recommended(),
        |_: &mut ClCensus| {}
    );
    let q = AgentFactory::new(
        "table-q".to_string(),
        |_: &Balance, seeds: bench_base::rng::RunSeeds| {
            Ok::<_, BenchError>(Values(TableQ::new(seeds.learner_seed)))
        },
    );
    let q = stops_and_resumes!(&task, "q", &q, |m: &mut Memory| m.bytes = 0);
    let tests = task.cases(SetName::Test);
    for (name, checkpoints, sets) in [
        (
            "cl",
            cl.iter()
                .map(|r| r.summary.checkpoints.len())
                .collect::<Vec<_>>(),
            cl.iter()
                .map(|r| r.summary.scores.test().len())
                .collect::<Vec<_>>(),
        ),
        (
            "q",
            q.iter().map(|r| r.summary.checkpoints.len()).collect(),
            q.iter().map(|r| r.summary.scores.test().len()).collect(),
        ),
    ] {
        assert_eq!(
            checkpoints,
            vec![4, 4],
            "{name}: an evaluation every 5 000 iterations"
        );
        assert_eq!(
            sets,
            vec![tests, tests],
            "{name}: the final policy on every test start"
        );
    }
    // What each run reports of its agent is the agent's own: CL's rule census, the table's memory.
    assert!(
        cl.iter()
            .all(|r| r.summary.scores.memory.rules_total == r.summary.checkpoints[3].rules_total)
    );
    assert!(
        q.iter()
            .all(|r| r.summary.scores.memory.count as usize == r.summary.checkpoints[3].rules_total)
    );
    // The final score is the last checkpoint's, on the task's fixed start.
    assert!(
        cl.iter()
            .all(|r| r.summary.mse == r.summary.checkpoints[3].mse)
    );
    assert!(
        q.iter()
            .all(|r| r.summary.mse == r.evaluation.mean_square_angle)
    );
}
