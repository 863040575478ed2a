//! The result of a protocol does not depend on the number of threads, and a diverging run is reported, not fatal.

use arm_task::task::Task;
use bench_base::ProtocolConfig;
use cl_core::LearnerConfig;
use cl_experiment::protocol::{
    Configuration, Events, PeriodFn, RunOptions, RunPeriods, RunResult, RunStore, Silent,
    run_protocol, run_protocol_on, run_protocols,
};
use cl_experiment::report::FailedRun;
use cl_experiment::report::without_timing;
use cl_experiment::reproduce::{ReproduceSpec, reproduce};
use control_traits::Plant;
use plant_dcmotor::{ArmState, SampledArm, SimError};
use std::cell::Cell;
use std::sync::Mutex;

/// The task's arm with a NaN voltage at training iteration `at` (0-based): a fault that makes the run diverge.
struct NanAt<'a> {
    arm: &'a SampledArm,
    at: u64,
    steps: Cell<u64>,
}

impl Plant for NanAt<'_> {
    type State = ArmState;
    type Input = f64;
    type Error = SimError;

    fn step(&self, state: &mut ArmState, volt: f64) -> Result<(), SimError> {
        let step = self.steps.replace(self.steps.get() + 1);
        self.arm
            .step(state, if step == self.at { f64::NAN } else { volt })
    }
}

/// Run `run` trains on [`NanAt`] with the fault at iteration `at`; the other runs on the task's arm.
struct FaultAt {
    run: usize,
    at: u64,
}

impl RunPeriods<Task> for FaultAt {
    fn periods<'a>(&'a self, run: usize, task: &'a Task) -> Option<PeriodFn<'a, Task>> {
        (run == self.run).then(|| {
            let plant = NanAt {
                arm: task.control().plant(),
                at: self.at,
                steps: Cell::new(0),
            };
            Box::new(move |episode: &mut _, action| task.step_on(&plant, episode, action))
                as PeriodFn<'a, Task>
        })
    }
}

fn tiny() -> ReproduceSpec {
    let mut spec = ReproduceSpec::new(true);
    spec.protocol = ProtocolConfig {
        runs: 3,
        iterations: 600,
        checkpoint_every: 200,
        reward_window: 100,
        seed: 99,
        acceptable_factor: 2.0,
    };
    spec.task.reference.eval_segments = 4;
    spec
}

fn report_text(threads: usize) -> String {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let rep = pool.install(|| reproduce(&tiny(), &Silent)).unwrap();
    let value = serde_json::to_value(&rep.report).unwrap();
    serde_json::to_string_pretty(&without_timing(&value)).unwrap()
}

#[test]
fn report_is_the_same_with_1_and_2_threads() {
    let one = report_text(1);
    let two = report_text(2);
    assert!(one.contains("\"cl_paper\""));
    assert_eq!(
        one, two,
        "the serialized reports differ between 1 and 2 threads"
    );
}

/// The runs of each configuration, serialized without their timing fields.
fn runs_text(outcome: &cl_experiment::protocol::ProtocolOutcome) -> Vec<String> {
    outcome
        .runs
        .iter()
        .map(|r| serde_json::to_string(&without_timing(&serde_json::to_value(r).unwrap())).unwrap())
        .collect()
}

#[test]
fn configurations_from_one_queue_give_each_protocol_alone() {
    let spec = tiny();
    let task = Task::new(spec.task.clone()).unwrap();
    let (paper, recommended) = (LearnerConfig::paper(), LearnerConfig::recommended());
    let other_seed = ProtocolConfig {
        seed: 100,
        runs: 2,
        ..spec.protocol.clone()
    };
    let alone = [
        run_protocol(
            &task,
            "a",
            &recommended,
            &spec.protocol,
            RunOptions::default(),
            &Silent,
        ),
        run_protocol(
            &task,
            "b",
            &paper,
            &other_seed,
            RunOptions::default(),
            &Silent,
        ),
    ];
    // Whichever configuration starts first and whatever the number of threads.
    for (costs, threads) in [
        ([1.0, 2.0], 2),
        ([2.0, 1.0], 2),
        ([1.0, 1.0], 1),
        ([1.0, 2.0], 3),
    ] {
        let configurations = [
            Configuration {
                name: "a",
                agent: &recommended,
                protocol: &spec.protocol,
                cost: costs[0],
            },
            Configuration {
                name: "b",
                agent: &paper,
                protocol: &other_seed,
                cost: costs[1],
            },
        ];
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let together =
            pool.install(|| run_protocols(&task, &configurations, RunOptions::default(), &Silent));
        assert_eq!(together.len(), 2);
        for (t, a) in together.iter().zip(&alone) {
            assert_eq!(t.runs.len(), a.runs.len());
            assert_eq!(
                runs_text(t),
                runs_text(a),
                "costs {costs:?}, {threads} threads"
            );
        }
    }
}

#[derive(Default)]
struct Record {
    finished: Mutex<Vec<usize>>,
    failed: Mutex<Vec<FailedRun>>,
}

impl RunStore for Record {}

impl Events for Record {
    fn finished(&self, _config: &str, result: &RunResult) {
        self.finished.lock().unwrap().push(result.summary.run);
    }
    fn failed(&self, _config: &str, failure: &FailedRun) {
        self.failed.lock().unwrap().push(failure.clone());
    }
}

#[test]
fn a_diverging_run_is_reported_with_its_iteration_and_state() {
    // An absurd actuator (±f64::MAX V), which would overflow the arm's state, is refused up front ...
    let mut spec = tiny();
    spec.task.voltage_limit = f64::MAX;
    match Task::new(spec.task.clone()) {
        Err(bench_base::error::BenchError::Config { field, .. }) => {
            assert_eq!(field, "task.voltage_limit")
        }
        other => panic!("an absurd actuator was accepted: {other:?}"),
    }
    // ... so a NaN voltage is injected to make a run diverge.
    let spec = tiny();
    let task = Task::new(spec.task.clone()).unwrap();
    let record = Record::default();
    let fault = FaultAt { run: 2, at: 40 };
    let outcome = run_protocol_on(
        &task,
        "cl",
        &LearnerConfig::recommended(),
        &spec.protocol,
        RunOptions::default(),
        &record,
        &fault,
    );
    assert_eq!(outcome.runs.len() + outcome.failed.len(), 3);
    assert!(!outcome.failed.is_empty());
    for f in &outcome.failed {
        assert!(
            f.error.contains(&format!("cl run {}", f.run)),
            "{}",
            f.error
        );
        assert!(f.error.contains("iteration"), "{}", f.error);
        assert!(f.error.contains("theta"), "{}", f.error);
    }
    assert_eq!(record.failed.lock().unwrap().len(), outcome.failed.len());
}

#[test]
fn a_diverging_run_keeps_the_other_runs_and_their_files() {
    let spec = tiny();
    let task = Task::new(spec.task.clone()).unwrap();
    let dir_guard = tempfile::Builder::new()
        .prefix("cl-bench-diverge-")
        .tempdir()
        .unwrap();
    let dir = dir_guard.path().join("scratch");
    let progress = cl_experiment::run_files::RunFiles::new(Some(dir.clone()));
    let fault = FaultAt { run: 1, at: 123 };
    let outcome = run_protocol_on(
        &task,
        "cl",
        &LearnerConfig::recommended(),
        &spec.protocol,
        RunOptions::default(),
        &progress,
        &fault,
    );
    let finished: Vec<usize> = outcome.runs.iter().map(|r| r.summary.run).collect();
    assert_eq!(finished, vec![0, 2]);
    assert_eq!(outcome.failed.len(), 1);
    let error = &outcome.failed[0].error;
    assert!(
        error.contains("cl run 1 diverged at iteration 123"),
        "{error}"
    );
    assert!(
        error.contains("theta = ") && error.contains("omega = "),
        "{error}"
    );
    for k in [0, 2] {
        assert!(dir.join(format!("cl-{k}.json")).is_file(), "run {k} kept");
    }
    let failed = std::fs::read_to_string(dir.join("cl-1.failed.json")).unwrap();
    assert!(failed.contains("iteration 123"), "{failed}");
}
