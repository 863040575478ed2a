//! A training run stopped, restored from its parts and continued is the uninterrupted run, on a task whose learner
//! sees the reference's acceleration (differenced from the last sample's reference velocity, which the parts keep).

use arm_task::config::{DetectorSpec, Signal, TaskConfig};
use arm_task::rng::run_seeds;
use arm_task::task::Task;
use arm_task::training::{Restore, TrainingRun};
use cl_core::LearnerConfig;

/// The paper's task with a detector of the reference's acceleration.
fn task() -> Task {
    let mut config = TaskConfig::paper();
    config.detectors.push(DetectorSpec {
        name: "a_r".into(),
        signal: Signal::ReferenceAcceleration,
        features: 12,
        min: -100.0,
        max: 100.0,
    });
    Task::new(config).unwrap()
}

/// The parts a checkpoint keeps of `run`.
fn parts(run: &TrainingRun<'_>) -> Restore {
    Restore {
        learner: run.learner().clone(),
        rng: run.rng().clone(),
        stream: run.stream().clone(),
        arm: run.state(),
        integral: run.integral(),
        values: run.values().to_vec(),
        done: run.done(),
        last_reference_velocity: run.last_reference_velocity(),
    }
}

/// The (action, reward bits) of `n` iterations of `run`.
fn steps(run: &mut TrainingRun<'_>, n: u64) -> Vec<(usize, u64)> {
    (0..n)
        .map(|_| {
            let s = run.iterate().unwrap();
            (s.action, s.reward.to_bits())
        })
        .collect()
}

#[test]
fn a_resumed_run_is_the_uninterrupted_run_when_the_learner_sees_the_reference_acceleration() {
    let task = task();
    let config = LearnerConfig::recommended();
    let seeds = run_seeds(2005, 3);
    let (first, rest) = (1_500, 1_500);
    let mut whole = TrainingRun::new(&task, &config, seeds).unwrap();
    let expected = steps(&mut whole, first + rest);

    let mut part = TrainingRun::new(&task, &config, seeds).unwrap();
    let mut got = steps(&mut part, first);
    let saved = parts(&part);
    assert!(saved.last_reference_velocity.is_some());
    drop(part);
    let mut resumed = TrainingRun::resume(&task, saved.clone()).unwrap();
    got.extend(steps(&mut resumed, rest));
    assert_eq!(got, expected);
    assert_eq!(resumed.state(), whole.state());
    assert_eq!(resumed.values(), whole.values());
    assert_eq!(resumed.integral().to_bits(), whole.integral().to_bits());
    assert_eq!(resumed.done(), whole.done());

    // The reference velocity is what makes it exact here: without it the first acceleration after the resume is 0.
    let mut forgetful = TrainingRun::resume(
        &task,
        Restore {
            last_reference_velocity: None,
            ..saved
        },
    )
    .unwrap();
    assert_ne!(steps(&mut forgetful, rest), expected[first as usize..]);
}
