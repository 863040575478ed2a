//! Checkpoint and resume: a run stopped and continued from its checkpoint gives bit for bit the result of the uninterrupted run
//! (also with a capacity that evicts, the replay buffer and n-step targets),
//! and an interrupted reproduction keeps its finished runs.

use arm_task::task::Task;
use bench_base::ProtocolConfig;
use cl_core::{Capacity, LearnerConfig, Victim};
use cl_experiment::protocol::{
    CheckpointInterval, ProtocolOutcome, RunOptions, RunResult, Silent, run_protocol,
};
use cl_experiment::report::without_timing;
use cl_experiment::reproduce::{ReproduceSpec, reproduce_with};
use cl_experiment::run_files::RunFiles;
use std::path::PathBuf;

fn tiny() -> ReproduceSpec {
    let mut spec = ReproduceSpec::new(true);
    spec.protocol = ProtocolConfig {
        runs: 2,
        iterations: 600,
        checkpoint_every: 200,
        reward_window: 100,
        seed: 7,
        acceptable_factor: 2.0,
    };
    spec.task.reference.eval_segments = 4;
    spec
}

/// A fresh scratch path, not yet created, inside a directory removed with the guard returned with it.
fn dir(name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("cl-bench-resume-{name}-"))
        .tempdir()
        .unwrap();
    let d = guard.path().join(name);
    (guard, d)
}

/// The serialized run (timing fields aside) and its final rule set.
fn canonical(r: &RunResult) -> (String, String) {
    let v = serde_json::to_value(r).unwrap();
    (
        serde_json::to_string(&without_timing(&v)).unwrap(),
        r.rules_json.clone().expect("rules kept"),
    )
}

fn canonical_all(o: &ProtocolOutcome) -> Vec<(String, String)> {
    o.runs.iter().map(canonical).collect()
}

#[test]
fn a_resumed_run_is_bit_for_bit_the_uninterrupted_one() {
    let spec = tiny();
    let task = Task::new(spec.task.clone()).unwrap();
    // Replay and n-step targets: the checkpoint carries the replay buffer and the waiting transitions.
    let mut n_step = LearnerConfig::sample_efficient();
    n_step.target.steps = 3;
    // A capacity: the checkpoint carries the slot layout and the eviction hand. compact() itself, a capacity that the
    // runs reach early, and the same with the crowding victim, which also reads the empty rule.
    let order1 = cl_core::Learner::new(
        task.problem().clone(),
        LearnerConfig::recommended().check().unwrap(),
    )
    .rules_total();
    let mut small = LearnerConfig::compact();
    small.generation.min_samples = 2;
    small.capacity = Some(Capacity {
        max_rules: order1 + 20,
        victim: Victim::LeastSamples,
        candidates: 16,
        protect: None,
        subsume: None,
        dominated: None,
        schedule: None,
        consolidate: None,
        evict_order1: false,
        share: false,
    });
    let mut crowded = small.clone();
    crowded.capacity = Some(Capacity {
        victim: Victim::Crowded,
        ..small.capacity.clone().unwrap()
    });
    for (name, learner) in [
        ("cl", LearnerConfig::recommended()),
        ("cl_paper", LearnerConfig::paper()),
        ("cl_sample_efficient", LearnerConfig::sample_efficient()),
        ("cl_n_step", n_step),
        ("cl_compact", LearnerConfig::compact()),
        ("cl_compact_small", small),
        ("cl_compact_crowded", crowded),
    ] {
        let keep = RunOptions {
            keep_rules: true,
            ..RunOptions::default()
        };
        let whole = run_protocol(&task, name, &learner, &spec.protocol, keep, &Silent);
        assert_eq!(whole.runs.len(), 2);
        if name.starts_with("cl_compact_") {
            for r in &whole.runs {
                let rules: serde_json::Value =
                    serde_json::from_str(r.rules_json.as_ref().unwrap()).unwrap();
                let evictions = rules["counters"]["evictions"].as_u64();
                assert!(
                    evictions.is_some_and(|n| n > 0),
                    "{name}: no eviction: {} rules, {}",
                    rules["rules"].as_array().unwrap().len(),
                    rules["counters"]
                );
            }
        }
        // Stop between two evaluations and between two reward windows, then again after a resume, then finish.
        let (_d_guard, d) = dir(name);
        let progress = RunFiles::new(Some(d.join("runs")));
        for (stop, every) in [(Some(250), 100), (Some(430), 0), (None, 150)] {
            let options = RunOptions {
                keep_rules: true,
                checkpoints: CheckpointInterval::every(every),
                stop_after: stop,
                resume: stop != Some(250),
            };
            let o = run_protocol(&task, name, &learner, &spec.protocol, options, &progress);
            if stop.is_some() {
                assert_eq!(o.stopped, vec![0, 1], "{name} stop {stop:?}");
                assert!(o.runs.is_empty() && o.failed.is_empty());
                for k in 0..2 {
                    assert!(d.join(format!("runs/{name}-{k}.checkpoint.json")).is_file());
                }
            } else {
                assert!(o.stopped.is_empty() && o.failed.is_empty());
                assert_eq!(
                    canonical_all(&o),
                    canonical_all(&whole),
                    "{name}: the resumed runs differ from the uninterrupted ones"
                );
                for k in 0..2 {
                    assert!(
                        !d.join(format!("runs/{name}-{k}.checkpoint.json")).exists(),
                        "a finished run's checkpoint is removed"
                    );
                }
            }
        }
        // A further --resume keeps the finished runs (read back from their files) instead of running them again.
        let options = RunOptions {
            keep_rules: true,
            resume: true,
            ..RunOptions::default()
        };
        let again = run_protocol(&task, name, &learner, &spec.protocol, options, &progress);
        assert_eq!(canonical_all(&again), canonical_all(&whole));
    }
}

#[test]
fn an_interrupted_reproduction_resumes_to_the_same_report() {
    let spec = tiny();
    let report = |r: &cl_experiment::reproduce::Reproduction| {
        serde_json::to_string_pretty(&without_timing(&serde_json::to_value(&r.report).unwrap()))
            .unwrap()
    };
    let whole = reproduce_with(&spec, RunOptions::default(), &Silent).unwrap();
    let (_d_guard, d) = dir("reproduce");
    let progress = RunFiles::new(Some(d.join("runs")));
    // Every run stops after 300 iterations with its checkpoint saved.
    let stop = RunOptions {
        checkpoints: CheckpointInterval::every(200),
        stop_after: Some(300),
        ..RunOptions::default()
    };
    let first = reproduce_with(&spec, stop, &progress).unwrap();
    assert_eq!(first.outcomes[0].stopped, vec![0, 1]);
    assert_eq!(first.outcomes[1].stopped, vec![0, 1]);
    // Simulate a crash that lost nothing but the state after 300 iterations of run 1: remove its checkpoint.
    std::fs::remove_file(d.join("runs/cl-1.checkpoint.json")).unwrap();
    let resume = RunOptions {
        checkpoints: CheckpointInterval::every(200),
        resume: true,
        ..RunOptions::default()
    };
    let resumed = reproduce_with(&spec, resume, &progress).unwrap();
    assert_eq!(report(&resumed), report(&whole));
    for (a, b) in resumed.outcomes.iter().zip(&whole.outcomes) {
        for (x, y) in a.runs.iter().zip(&b.runs) {
            assert_eq!(x.evaluation, y.evaluation);
        }
    }
}

#[test]
fn another_learners_kept_result_is_refused_on_resume() {
    let spec = tiny();
    let (_d_guard, d) = dir("other-learner");
    let progress = RunFiles::new(Some(d.join("runs")));
    reproduce_with(&spec, RunOptions::default(), &progress).unwrap();
    // Run 0 of the second learner has run 0's seeds: only its learner configuration tells it from the first's.
    let (a, b) = (&spec.learners[0].0, &spec.learners[1].0);
    let runs = d.join("runs");
    std::fs::copy(
        runs.join(format!("{b}-0.json")),
        runs.join(format!("{a}-0.json")),
    )
    .unwrap();
    let resume = RunOptions {
        resume: true,
        ..RunOptions::default()
    };
    let text = match reproduce_with(&spec, resume, &progress) {
        Err(e) => e.to_string(),
        Ok(r) => r
            .outcomes
            .iter()
            .flat_map(|o| o.failed.iter().map(|f| f.error.clone()))
            .collect::<Vec<_>>()
            .join("\n"),
    };
    assert!(
        text.contains(&format!("{a}-0.json")) && text.contains("another learner configuration"),
        "another learner's result was kept: {text}"
    );
}
