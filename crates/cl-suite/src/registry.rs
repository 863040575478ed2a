//! The suite's tasks: one [`Entry`] each, and nothing else. Adding a task to the suite is adding its entry to
//! [`registry`]: a task type that is a `LearningTask` and a `ResumableTask` (with `BenchError` as its evaluation
//! error), its simple baseline, its model-based reference, its other classical controllers, and its budget. Its
//! learners (the CL presets, tabular Q where the table fits, SARSA(λ)) come from its detectors.
//!
//! The simple baseline is the simplest controller that leaves the learners' normalised scores readable: no input
//! where doing nothing is a fair zero (the swing-ups, the balance task, the two-link arm), the PID tuned at the
//! nominal load on the variable-load arm, where doing nothing lets the arm hang and every tracking controller
//! would score 1 to within 2·10⁻³ (`docs/suite.md`, chosen on the tuning cases).

use bench_base::BenchError;
use control_traits::Controller;
use ctrl_lqr::{RiccatiOptions, dlqr, zero_order_hold};
use learning_task::{Case, LearningTask, SetName};
use nalgebra::DMatrix;
use task_armload::ArmLoadTask;
use task_pendulum::{Balance, Pd, Pendulum, State};
use task_swingup::{CartPoleSwingUpTask, NoForce, NoTorque, PendulumSwingUpTask};
use task_twolink::TwoLinkTask;

use crate::arm;
use crate::entry::{Budget, Entry, Fixed, SuiteTask};
use crate::external::DeepRl;
use crate::learners::{ClSetting, Presets, QParams, SarsaParams};

/// Every task of the suite, in the tables' order.
pub fn registry() -> Vec<Box<dyn SuiteTask>> {
    vec![
        Box::new(Entry {
            name: "arm",
            about: "the paper's arm (48 V, 10 kg) tracking the paper's task's references; the mean squared position error",
            build: arm::build,
            simple: Fixed {
                name: "pid-zn",
                about: "the Ziegler–Nichols PID of the ultimate-gain experiment: the paper's baseline, and the denominator of the arm comparison's ratios",
                score: arm::zn_pid,
            },
            reference: Fixed {
                name: "rhc-exact",
                about: "the receding-horizon bound over the 17 voltages, 5 single-period stages, with the exact model and the true future reference: the arm comparison's bound",
                score: arm::rhc_exact,
            },
            classical: vec![
                Fixed {
                    name: "no-voltage",
                    about: "no voltage: the arm hangs",
                    score: |t, c| score(t, c, &mut ZeroTorque),
                },
                Fixed {
                    name: "pid-tuned",
                    about: "the PID tuned by Nelder–Mead on the tuning references from the Ziegler–Nichols gains",
                    score: arm::tuned_pid,
                },
            ],
            iterations: Budget {
                full: 50_000,
                quick: 10_000,
            },
            deep_rl: DeepRl::Committed,
            presets: Presets {
                cl: ClSetting {
                    gamma: 0.99,
                    exploration: 0.4,
                },
                q: None,
                sarsa: SarsaParams {
                    alpha: 0.2,
                    gamma: 0.95,
                    ..SarsaParams::UNTUNED
                },
            },
        }),
        Box::new(Entry {
            name: "pendulum-swingup",
            about: "Gymnasium's Pendulum-v1 rod (2 N·m against a gravity torque of 5 N·m) swung up from around hanging and balanced; Gymnasium's cost per period",
            build: PendulumSwingUpTask::standard,
            simple: Fixed {
                name: "no-torque",
                about: "no torque: no linear law lifts the rod, so doing nothing is the simple baseline",
                score: |t, c| score(t, c, &mut NoTorque),
            },
            reference: Fixed {
                name: "energy-lqr",
                about: "energy pumping under the torque limit, then an LQR of the linearised model near the top",
                score: |t, c| score(t, c, &mut t.classical()),
            },
            classical: vec![],
            iterations: Budget {
                full: 1_000_000,
                quick: 20_000,
            },
            deep_rl: DeepRl::Committed,
            presets: Presets {
                cl: ClSetting {
                    gamma: 0.9,
                    exploration: 0.4,
                },
                q: Some(QParams {
                    gamma: 0.9,
                    epsilon: 0.1,
                    rate: Some(0.1),
                }),
                sarsa: SarsaParams {
                    alpha: 0.2,
                    gamma: 0.99,
                    ..SarsaParams::UNTUNED
                },
            },
        }),
        Box::new(Entry {
            name: "cartpole-swingup",
            about: "Gymnasium's CartPole-v1 cart and pole (10 N) on a ±2.4 m track, the pole swung up from around hanging and balanced; a cost of the angle, the pole's velocity and the cart's position",
            build: CartPoleSwingUpTask::standard,
            simple: Fixed {
                name: "no-force",
                about: "no force: the pole hangs, the cart stays on the track",
                score: |t, c| score(t, c, &mut NoForce),
            },
            reference: Fixed {
                name: "energy-lqr",
                about: "energy pumping of the pole by the cart, then an LQR of the linearised cart-pole near the top",
                score: |t, c| score(t, c, &mut t.classical()),
            },
            classical: vec![],
            iterations: Budget {
                full: 1_000_000,
                quick: 20_000,
            },
            deep_rl: DeepRl::Committed,
            presets: Presets {
                cl: ClSetting {
                    gamma: 0.9,
                    exploration: 0.15,
                },
                q: None,
                sarsa: SarsaParams {
                    alpha: 0.2,
                    gamma: 0.99,
                    ..SarsaParams::UNTUNED
                },
            },
        }),
        Box::new(Entry {
            name: "pendulum-balance",
            about: "a torque-driven pendulum (5 N·m, stronger than gravity's pull near the top) balanced from starts near upright; the mean θ²",
            build: || Balance::new(Pendulum::standard()),
            simple: Fixed {
                name: "no-torque",
                about: "no torque: the pendulum falls from near upright and swings about hanging",
                score: |t, c| score(t, c, &mut ZeroTorque),
            },
            reference: Fixed {
                name: "lqr",
                about: "the discrete LQR of the upright linearisation (zero-order hold), Q = diag(1, 0), R chosen on the tuning starts, clipped at the limit",
                score: |t, c| score(t, c, &mut BalanceLqr::tuned(t)?),
            },
            classical: vec![Fixed {
                name: "pd",
                about: "the task's hand-written PD law, k_p = 20 N·m/rad, k_d = 4 N·m·s/rad",
                score: |t, c| {
                    let mut pd = Pd::BASELINE;
                    score(t, c, &mut pd)
                },
            }],
            iterations: Budget {
                full: 400_000,
                quick: 20_000,
            },
            deep_rl: DeepRl::Committed,
            presets: Presets {
                cl: ClSetting {
                    gamma: 0.9,
                    exploration: 0.15,
                },
                q: Some(QParams {
                    gamma: 0.9,
                    epsilon: 0.1,
                    rate: None,
                }),
                sarsa: SarsaParams {
                    alpha: 0.05,
                    gamma: 0.95,
                    ..SarsaParams::UNTUNED
                },
            },
        }),
        Box::new(Entry {
            name: "arm-load",
            about: "the paper's arm (48 V) tracking the arm task's references with a payload of 2–30 kg drawn per case that steps once during it; the mean squared position error",
            build: ArmLoadTask::standard,
            simple: Fixed {
                name: "pid-nominal",
                about: "the PID tuned by Nelder–Mead at the nominal 10 kg: what an engineer who tunes on the nominal arm deploys",
                score: |t, c| score(t, c, &mut t.controller(task_armload::BASELINE, c)?),
            },
            reference: Fixed {
                name: "rhc-exact",
                about: "the receding-horizon bound over the 17 voltages, 3 single-period stages, with the exact model, load schedule and future reference",
                score: |t, c| score(t, c, &mut t.controller(task_armload::REFERENCE, c)?),
            },
            classical: vec![
                Fixed {
                    name: "no-voltage",
                    about: "no voltage: the arm hangs under its load",
                    score: |t, c| score(t, c, &mut ZeroTorque),
                },
                Fixed {
                    name: "pid-zn",
                    about: "the Ziegler–Nichols PID of the ultimate-gain experiment at the nominal load",
                    score: |t, c| score(t, c, &mut t.controller(task_armload::Fixed::ZnPid, c)?),
                },
                Fixed {
                    name: "pid-range",
                    about: "the PID tuned by Nelder–Mead over the load range on the task's tuning cases",
                    score: |t, c| score(t, c, &mut t.controller(task_armload::Fixed::RangePid, c)?),
                },
            ],
            iterations: Budget {
                full: 400_000,
                quick: 20_000,
            },
            deep_rl: DeepRl::Committed,
            presets: Presets {
                cl: ClSetting {
                    gamma: 0.99,
                    exploration: 0.4,
                },
                q: None,
                sarsa: SarsaParams {
                    alpha: 0.1,
                    gamma: 0.95,
                    ..SarsaParams::UNTUNED
                },
            },
        }),
        Box::new(Entry {
            name: "two-link",
            about: "a two-link planar arm (40 and 20 N·m) in a vertical plane tracking a sigma reference per joint at 10 ms; the mean of e₁² + e₂²",
            build: TwoLinkTask::standard,
            simple: Fixed {
                name: "no-torque",
                about: "no torque: the arm hangs",
                score: |t, c| score(t, c, &mut ZeroTorques),
            },
            reference: Fixed {
                name: "computed-torque",
                about: "computed torque with the plant's own model, critically damped error dynamics at 40 rad/s",
                score: |t, c| score(t, c, &mut t.controller(task_twolink::REFERENCE, c)?),
            },
            classical: vec![
                Fixed {
                    name: "pid-zn",
                    about: "a PID per joint with Ziegler–Nichols gains from each joint's ultimate-gain experiment",
                    score: |t, c| score(t, c, &mut t.controller(task_twolink::Fixed::ZnPid, c)?),
                },
                Fixed {
                    name: "pid-tuned",
                    about: "the joint PIDs tuned by Nelder–Mead on the tuning cases",
                    score: |t, c| score(t, c, &mut t.controller(task_twolink::BASELINE, c)?),
                },
            ],
            iterations: Budget {
                full: 400_000,
                quick: 20_000,
            },
            deep_rl: DeepRl::Committed,
            presets: Presets {
                cl: ClSetting {
                    gamma: 0.99,
                    exploration: 0.15,
                },
                q: None,
                sarsa: SarsaParams {
                    alpha: 0.2,
                    gamma: 0.99,
                    ..SarsaParams::UNTUNED
                },
            },
        }),
    ]
}

/// The task's score of `controller` on `case`.
pub(crate) fn score<T, C>(task: &T, case: Case, controller: &mut C) -> Result<f64, BenchError>
where
    T: LearningTask<EvalError = BenchError>,
    C: Controller<T::Observation, Action = T::Input>,
    BenchError: From<C::Error>,
{
    Ok(task.score(&task.evaluate(case, controller)?))
}

/// No input on a task of one input: no torque on the balance task's pendulum, no voltage on the variable-load arm.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ZeroTorque;

impl<O> Controller<O> for ZeroTorque {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, _: &O) -> Result<f64, BenchError> {
        Ok(0.0)
    }
}

/// No torque at either joint of the two-link arm.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ZeroTorques;

impl<O> Controller<O> for ZeroTorques {
    type Action = [f64; 2];
    type Error = BenchError;

    fn act(&mut self, _: &O) -> Result<[f64; 2], BenchError> {
        Ok([0.0; 2])
    }
}

/// The control weights [`BalanceLqr::tuned`] chooses among.
pub const LQR_WEIGHTS: [f64; 5] = [1.0, 0.1, 0.01, 0.001, 0.0001];

/// The balance task's model-based reference: the discrete LQR of its pendulum linearised at the top,
/// `θ̈ = (g/l) θ − b θ̇ + u`, held over each 50 ms period.
#[derive(Clone, Debug)]
pub struct BalanceLqr {
    gain: [f64; 2],
    limit: f64,
}

impl BalanceLqr {
    /// The LQR of `task`'s plant whose control weight (of [`LQR_WEIGHTS`]) scores best on the tuning starts.
    ///
    /// # Errors
    /// As [`BalanceLqr::new`]; the evaluations' errors.
    pub fn tuned(task: &Balance) -> Result<Self, BenchError> {
        let mut best: Option<(f64, Self)> = None;
        for r in LQR_WEIGHTS {
            let mut lqr = Self::new(task.plant(), r)?;
            let mut total = 0.0;
            for i in 0..task.cases(SetName::Tuning) {
                total += score(task, Case::Held(SetName::Tuning, i), &mut lqr)?;
            }
            if best.as_ref().is_none_or(|(b, _)| total < *b) {
                best = Some((total, lqr));
            }
        }
        best.map(|(_, lqr)| lqr)
            .ok_or_else(|| BenchError::config("reference", "lqr", "at least one weight"))
    }

    /// The LQR of `plant`, Q = diag(1, 0), R = `r`.
    ///
    /// # Errors
    /// [`BenchError::Config`] if the Riccati iteration fails.
    pub fn new(plant: &Pendulum, r: f64) -> Result<Self, BenchError> {
        let refuse = |e: ctrl_lqr::LqrError| BenchError::config("reference", "lqr", e.to_string());
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, plant.gravity, -plant.damping]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let d = zero_order_hold(&a, &b, 0.05).map_err(refuse)?;
        let q = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        let r = DMatrix::from_element(1, 1, r);
        let lqr = dlqr(&d.a, &d.b, &q, &r, RiccatiOptions::default()).map_err(refuse)?;
        let k = lqr.gain();
        Ok(Self {
            gain: [k[(0, 0)], k[(0, 1)]],
            limit: plant.max_torque,
        })
    }
}

impl Controller<State> for BalanceLqr {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, s: &State) -> Result<f64, BenchError> {
        let theta = task_pendulum::wrapped(s.theta);
        let u = -(self.gain[0] * theta + self.gain[1] * s.omega);
        Ok(u.clamp(-self.limit, self.limit))
    }
}
