//! The ends of episodes in the one training loop: what the agent is told, and the new episode after an end.

use super::*;
use crate::{Period, SetName};
use cl_core::{Detector, Problem};

/// x ← x + 1 per period; x = `terminal` is terminal, and an episode is cut after `limit` periods.
struct Counter {
    problem: Problem,
    terminal: f64,
    limit: u64,
}

impl LearningTask for Counter {
    type Observation = f64;
    type Input = f64;
    /// (x, periods of this episode, episodes started)
    type Episode = (Vec<f64>, u64, u64);
    type Evaluation = f64;
    type Error = std::convert::Infallible;
    type EvalError = std::convert::Infallible;
    fn problem(&self) -> &Problem {
        &self.problem
    }
    fn start(&self, seed: u64) -> Self::Episode {
        (vec![0.0], 0, seed)
    }
    fn reset(&self, e: &mut Self::Episode) {
        *e = (vec![0.0], 0, e.2 + 1);
    }
    fn values<'e>(&self, e: &'e Self::Episode) -> &'e [f64] {
        &e.0
    }
    fn step(&self, e: &mut Self::Episode, _: usize) -> Result<Period, Self::Error> {
        e.0[0] += 1.0;
        e.1 += 1;
        let end = if e.0[0] >= self.terminal {
            End::Terminal
        } else if e.1 >= self.limit {
            End::TimeLimit
        } else {
            End::Continues
        };
        Ok(Period {
            reward: e.0[0],
            end,
        })
    }
    fn detector_values(&self, o: &f64, out: &mut [f64]) {
        out[0] = *o;
    }
    fn input(&self, a: usize) -> f64 {
        a as f64
    }
    fn cases(&self, _: SetName) -> usize {
        0
    }
    fn evaluate<C, CE>(&self, _: Case, _: &mut C) -> Result<f64, Self::EvalError>
    where
        C: Controller<f64, Action = f64, Error = CE>,
        Self::EvalError: From<CE>,
    {
        Ok(0.0)
    }
    fn score(&self, e: &f64) -> f64 {
        *e
    }
    fn baseline(&self, _: SetName) -> Result<Vec<f64>, Self::EvalError> {
        Ok(Vec::new())
    }
}

/// Records every transition as (x, reward, x', end).
#[derive(Default)]
struct Recorder(Vec<(f64, f64, f64, End)>);

struct Zero;
impl Controller<[f64]> for Zero {
    type Action = usize;
    type Error = std::convert::Infallible;
    fn act(&mut self, _: &[f64]) -> Result<usize, Self::Error> {
        Ok(0)
    }
}

impl TaskAgent for Recorder {
    type Percept = f64;
    type Error = std::convert::Infallible;
    type PolicyError = std::convert::Infallible;
    type Policy<'a> = Zero;
    fn percept(&self, v: &[f64]) -> Result<f64, ProblemError> {
        Ok(v[0])
    }
    fn perceive(&self, v: &[f64], p: &mut f64) -> Result<(), ProblemError> {
        *p = v[0];
        Ok(())
    }
    fn explore(&mut self, _: &f64) -> Result<usize, Self::Error> {
        Ok(0)
    }
    fn learn(&mut self, t: Transition<'_, f64, usize>) -> Result<(), Self::Error> {
        self.0.push((*t.observation, t.reward, *t.next, t.end));
        Ok(())
    }
    fn policy(&mut self) -> Zero {
        Zero
    }
}

fn counter(terminal: f64, limit: u64) -> Counter {
    let problem = Problem::new(
        vec![Detector::uniform("x", 4, 0.0, 4.0).unwrap()],
        vec!["a".into()],
        &[],
    )
    .unwrap();
    Counter {
        problem,
        terminal,
        limit,
    }
}

#[test]
fn the_agent_is_told_each_end_and_learns_from_the_next_observation_before_the_new_episode() {
    let task = counter(3.0, 2);
    let mut run = Run::new(&task, Recorder::default(), 0).unwrap();
    for _ in 0..5 {
        run.iterate().unwrap();
    }
    // Cut at two periods each time: the transition into x = 2 is the last of its episode, and the next one starts
    // from x = 0 in a new episode.
    assert_eq!(
        run.agent().0,
        [
            (0.0, 1.0, 1.0, End::Continues),
            (1.0, 2.0, 2.0, End::TimeLimit),
            (0.0, 1.0, 1.0, End::Continues),
            (1.0, 2.0, 2.0, End::TimeLimit),
            (0.0, 1.0, 1.0, End::Continues),
        ]
    );
    assert_eq!(run.episode().2, 2, "two new episodes");
    assert_eq!(run.done(), 5);
}

#[test]
fn a_terminal_observation_ends_the_episode_before_its_time_limit() {
    let task = counter(2.0, 5);
    let mut run = Run::new(&task, Recorder::default(), 0).unwrap();
    let ends: Vec<End> = (0..3).map(|_| run.iterate().unwrap().end).collect();
    assert_eq!(ends, [End::Continues, End::Terminal, End::Continues]);
    // Resumed mid-episode, the run continues from the saved episode.
    let (episode, agent) = run.into_parts();
    let mut run = Run::resume(&task, episode, agent, 3).unwrap();
    assert_eq!(run.iterate().unwrap().end, End::Terminal);
    assert_eq!(run.done(), 4);
}
