//! The two-link tracking task as a [`LearningTask`] and a [`ResumableTask`]: its training episodes, its evaluation.

use crate::BenchError;
use arm_task::observe::ErrorTracker;
use arm_task::reference::ReferenceStream;
use bench_base::ResumableTask;
use cl_core::Problem;
use control_traits::{Controller, Plant};
use ctrl_computed_torque::{JointReference, Tracking};
use learning_task::{Case, End, LearningTask, Period, SetName};
use learning_task::{RunError, run_controller};
use plant_twolink::{StepError, TwoLinkState};
use serde::{Deserialize, Serialize};

use crate::{
    DETECTORS, EPISODE_PERIODS, JOINT2_SALT, LinkIdentity, TwoLinkEvaluation, TwoLinkIdentity,
    TwoLinkObservation, TwoLinkTask, detector_values, reward,
};

/// A training episode: the arm, each joint's error tracker and training stream, the detector values, the
/// periods of this episode and the run's clock.
#[derive(Clone, Debug)]
pub struct TwoLinkEpisode {
    /// The arm's state.
    pub state: TwoLinkState,
    trackers: [ErrorTracker; 2],
    /// The joints' training reference streams.
    pub streams: [ReferenceStream; 2],
    /// The detector values of the current observation.
    pub values: [f64; 8],
    /// Periods of this episode.
    pub periods: u64,
    /// Periods since the run started (the streams' clock).
    pub clock: u64,
}

/// The saved form of a [`TwoLinkEpisode`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedTwoLinkEpisode {
    /// Joint angles, rad.
    pub q: [f64; 2],
    /// Joint velocities, rad/s.
    pub qd: [f64; 2],
    /// Each joint's error integral, rad·s.
    pub integrals: [f64; 2],
    /// The joints' training reference streams.
    pub streams: [ReferenceStream; 2],
    /// The detector values.
    pub values: [f64; 8],
    /// Periods of this episode.
    pub periods: u64,
    /// The run's clock.
    pub clock: u64,
}

impl TwoLinkTask {
    fn begin(&self, e: &mut TwoLinkEpisode) {
        let t = e.clock as f64 * self.plant().period();
        let r = [e.streams[0].at(t), e.streams[1].at(t)];
        e.state = TwoLinkState::at_rest([r[0].theta, r[1].theta]);
        e.trackers = [self.tracker(), self.tracker()];
        e.periods = 0;
        let errors = [0, 1].map(|j| e.trackers[j].observe(r[j], r[j].theta, 0.0));
        detector_values(&errors, &mut e.values);
    }

    /// Runs `controller` over `case` (the loop of [`LearningTask::evaluate`]).
    ///
    /// # Errors
    /// [`BenchError::Diverged`] if the arm diverges; the controller's error.
    pub fn evaluate_case<C>(
        &self,
        case: Case,
        controller: &mut C,
    ) -> Result<TwoLinkEvaluation, BenchError>
    where
        C: Controller<TwoLinkObservation, Action = [f64; 2]>,
        BenchError: From<C::Error>,
    {
        let c = self.case(case);
        let ts = self.plant().period();
        let steps = c.steps(ts);
        let start = c.at(0.0);
        let mut state = TwoLinkState::at_rest(start.q);
        let mut trackers = [self.tracker(), self.tracker()];
        let mut sq = [0.0; 2];
        let observe = |k: usize, s: &TwoLinkState| {
            let reference: JointReference = c.at(k as f64 * ts);
            let errors = [0, 1].map(|j| {
                let r = arm_task::reference::RefPoint {
                    theta: reference.q[j],
                    omega: reference.qd[j],
                };
                trackers[j].observe(r, s.q[j], s.qd[j])
            });
            TwoLinkObservation {
                index: k,
                tracking: Tracking {
                    state: *s,
                    reference,
                },
                errors,
            }
        };
        let record = |k: usize, o: &TwoLinkObservation, _: Option<&[f64; 2]>| {
            if k > 0 {
                for (s, e) in sq.iter_mut().zip(&o.errors) {
                    *s += e.position * e.position;
                }
            }
        };
        match run_controller(self.plant(), &mut state, steps, controller, observe, record) {
            Ok(()) => {
                let n = steps.max(1) as f64;
                Ok(TwoLinkEvaluation {
                    mse: (sq[0] + sq[1]) / n,
                    joint_mse: sq.map(|s| s / n),
                })
            }
            Err(RunError { sample, error }) => Err(match error {
                learning_task::StepError::Controller(e) => e.into(),
                learning_task::StepError::Observation(e) => e.into(),
                learning_task::StepError::Plant(e) => BenchError::Diverged {
                    config: "two-link tracking".into(),
                    run: 0,
                    iteration: sample as u64,
                    state: format!("evaluation of {case:?}: {state:?}"),
                    source: Box::new(e),
                },
            }),
        }
    }
}

impl LearningTask for TwoLinkTask {
    type Observation = TwoLinkObservation;
    type Input = [f64; 2];
    type Episode = TwoLinkEpisode;
    type Evaluation = TwoLinkEvaluation;
    type Error = StepError;
    type EvalError = BenchError;

    fn problem(&self) -> &Problem {
        &self.problem
    }

    /// Joint 1's training stream drawn from `seed`, joint 2's from `seed` + a salt.
    fn start(&self, seed: u64) -> TwoLinkEpisode {
        let streams = [
            ReferenceStream::new(&self.references()[0], seed),
            ReferenceStream::new(&self.references()[1], seed.wrapping_add(JOINT2_SALT)),
        ];
        let mut e = TwoLinkEpisode {
            state: TwoLinkState::default(),
            trackers: [self.tracker(), self.tracker()],
            streams,
            values: [0.0; 8],
            periods: 0,
            clock: 0,
        };
        self.begin(&mut e);
        e
    }

    fn reset(&self, episode: &mut TwoLinkEpisode) {
        self.begin(episode);
    }

    fn values<'e>(&self, episode: &'e TwoLinkEpisode) -> &'e [f64] {
        &episode.values
    }

    /// One period; on a plant error the episode is unchanged.
    fn step(&self, e: &mut TwoLinkEpisode, action: usize) -> Result<Period, StepError> {
        self.plant().step(&mut e.state, self.torques(action))?;
        let t = (e.clock + 1) as f64 * self.plant().period();
        let errors = [0, 1].map(|j| {
            let r = e.streams[j].at(t);
            e.trackers[j].observe(r, e.state.q[j], e.state.qd[j])
        });
        detector_values(&errors, &mut e.values);
        e.clock += 1;
        e.periods += 1;
        let end = if e.periods >= EPISODE_PERIODS {
            End::TimeLimit
        } else {
            End::Continues
        };
        Ok(Period {
            reward: reward(&errors),
            end,
        })
    }

    fn detector_values(&self, o: &TwoLinkObservation, out: &mut [f64]) {
        detector_values(&o.errors, out);
    }

    fn input(&self, action: usize) -> [f64; 2] {
        self.torques(action)
    }

    fn cases(&self, set: SetName) -> usize {
        self.set(set).len()
    }

    fn evaluate<C, CE>(
        &self,
        case: Case,
        controller: &mut C,
    ) -> Result<TwoLinkEvaluation, BenchError>
    where
        C: Controller<TwoLinkObservation, Action = [f64; 2], Error = CE>,
        BenchError: From<CE>,
    {
        self.evaluate_case(case, controller)
    }

    fn score(&self, evaluation: &TwoLinkEvaluation) -> f64 {
        evaluation.mse
    }

    /// The joint PIDs tuned on the tuning cases ([`crate::BASELINE`]).
    fn baseline(&self, set: SetName) -> Result<Vec<f64>, BenchError> {
        self.fixed_mse(crate::BASELINE, set)
    }
}

impl ResumableTask for TwoLinkTask {
    type Identity = TwoLinkIdentity;
    type Saved = SavedTwoLinkEpisode;

    fn identity(&self) -> TwoLinkIdentity {
        let p = self.plant().arm().params();
        TwoLinkIdentity {
            links: p.links.map(|l| LinkIdentity {
                mass: l.mass,
                length: l.length,
                com_distance: l.com_distance,
                inertia: l.inertia,
                friction: l.friction,
                torque_limit: l.torque_limit,
            }),
            gravity: p.gravity,
            period: self.plant().period(),
            substeps: self.plant().substeps(),
            references: self.references().clone(),
            episode_periods: EPISODE_PERIODS,
        }
    }

    fn save_episode(&self, e: &TwoLinkEpisode) -> SavedTwoLinkEpisode {
        SavedTwoLinkEpisode {
            q: e.state.q,
            qd: e.state.qd,
            integrals: [e.trackers[0].integral(), e.trackers[1].integral()],
            streams: e.streams.clone(),
            values: e.values,
            periods: e.periods,
            clock: e.clock,
        }
    }

    fn restore_episode(&self, s: SavedTwoLinkEpisode) -> Result<TwoLinkEpisode, BenchError> {
        let state = TwoLinkState::new(s.q, s.qd);
        let finite = s.values.iter().chain(&s.integrals).all(|v| v.is_finite());
        if !state.is_finite()
            || !finite
            || s.periods >= EPISODE_PERIODS
            || s.values.len() != DETECTORS.len()
        {
            return Err(BenchError::config(
                "episode",
                format!("{state:?}, periods {}", s.periods),
                "a finite state, integrals and values inside an episode",
            ));
        }
        let t = s.clock as f64 * self.plant().period();
        for (j, stream) in s.streams.iter().enumerate() {
            if stream.config() != &self.references()[j] {
                return Err(BenchError::config(
                    "streams",
                    j,
                    "the task's joint references",
                ));
            }
            stream
                .check_resumable(t)
                .map_err(|m| BenchError::config("streams", j, m))?;
        }
        let mut trackers = [self.tracker(), self.tracker()];
        for (tr, i) in trackers.iter_mut().zip(s.integrals) {
            tr.set_integral(i);
        }
        Ok(TwoLinkEpisode {
            state,
            trackers,
            streams: s.streams,
            values: s.values,
            periods: s.periods,
            clock: s.clock,
        })
    }
}

/// An evaluation as a protocol run's result keeps it (`cl_experiment::protocol`); its score is the MSE.
impl bench_base::Scored for TwoLinkEvaluation {
    fn score(&self) -> f64 {
        self.mse
    }
}

/// A divergence names the arm's state (`cl_experiment::protocol`, which `cl-suite train` runs).
impl bench_base::ProtocolTask for TwoLinkTask {
    fn describe(&self, episode: &TwoLinkEpisode) -> String {
        let s = &episode.state;
        format!("q = {:?} rad, qd = {:?} rad/s", s.q, s.qd)
    }
}
