//! The end of an episode: [`ControlTask::with_terminal`] and [`ClAgent`]'s learning into a terminal situation.

use super::*;
use cl_core::{Detector, LearnerConfig};
use rand::SeedableRng;

/// x ← x + u, one period per step.
#[derive(Clone, Debug)]
struct Integrator;

impl Plant for Integrator {
    type State = f64;
    type Input = f64;
    type Error = std::convert::Infallible;
    fn step(&self, x: &mut f64, u: f64) -> Result<(), Self::Error> {
        *x += u;
        Ok(())
    }
}

/// x over [0, 3] in three features, actions +0 and +1, reward 1 per step.
fn task() -> ControlTask<Integrator, f64> {
    let problem = Problem::new(
        vec![Detector::uniform("x", 3, 0.0, 3.0).unwrap()],
        vec!["stay".into(), "up".into()],
        &[],
    )
    .unwrap();
    ControlTask::new(
        Integrator,
        problem,
        vec![0.0, 1.0],
        |x, out| out[0] = *x,
        |_| 1.0,
    )
    .unwrap()
}

#[test]
fn a_terminal_observation_is_the_tasks_choice() {
    let endless = task();
    let episodic = task().with_terminal(|x| *x >= 2.0);
    assert!(
        episodic.is_terminal(&2.0) && !episodic.is_terminal(&1.0) && !endless.is_terminal(&2.0)
    );
    let mut x = 0.0;
    endless.step(&mut x, 1).unwrap();
    assert_eq!(x, 1.0, "action 1 applies input 1");
}

#[test]
fn the_cl_agent_learns_into_a_terminal_situation_without_bootstrapping() {
    let task = task();
    let learner = || {
        Learner::new(
            task.problem().clone(),
            LearnerConfig::recommended().check().unwrap(),
        )
    };
    let rng = || BenchRng::seed_from_u64(3);
    let (s0, s1) = (
        task.problem().situation(&[0.5]).unwrap(),
        task.problem().situation(&[1.5]).unwrap(),
    );
    // The next situation's value is made 5 first, so that bootstrapping from it shows.
    let run = |end: End| {
        let mut agent = ClAgent::new(learner(), rng());
        for _ in 0..3 {
            let t = Transition {
                observation: &s1,
                action: 1,
                reward: 5.0,
                next: &s1,
                end: End::Terminal,
            };
            agent.learn(t).unwrap();
        }
        let t = Transition {
            observation: &s0,
            action: 1,
            reward: 1.0,
            next: &s1,
            end,
        };
        agent.learn(t).unwrap();
        agent.into_parts().0.to_json().unwrap()
    };
    let direct = |terminal: bool| {
        let (mut l, mut r) = (learner(), rng());
        for _ in 0..3 {
            l.learn_terminal(&s1, 1, 5.0, &mut r).unwrap();
        }
        if terminal {
            l.learn_terminal(&s0, 1, 1.0, &mut r).unwrap();
        } else {
            l.learn(&s0, 1, 1.0, &s1, &mut r).unwrap();
        }
        l.to_json().unwrap()
    };
    assert_eq!(run(End::Terminal), direct(true));
    assert_eq!(run(End::Continues), direct(false));
    assert_eq!(
        run(End::TimeLimit),
        direct(false),
        "a time limit bootstraps"
    );
    assert_ne!(
        direct(true),
        direct(false),
        "the test tells the two targets apart"
    );
}
