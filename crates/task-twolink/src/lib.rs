//! task-twolink: the two-link planar arm tracking joint references, a task of the benchmark suite, as a
//! [`LearningTask`](learning_task::LearningTask).
//!
//! The plant is `plant-twolink`'s [`SampledTwoLink`] ([`TwoLinkParams::standard`]: two rods in a vertical plane,
//! torque limits of 40 and 20 N·m), sampled at `plant-twolink`'s standard 10 ms ([`PERIOD`], 5 RK4 steps of 2 ms): the light
//! second link (0.05 kg·m² about its joint) needs a faster loop than the paper's 50 ms for any PID to hold it. Each joint follows its own sigma-shaped reference (the arm
//! task's [`ReferenceConfig`] shape with the ranges of [`joint_reference`]); the coupling between the joints —
//! the inertia joint 1 sees depends on `q₂`, Coriolis and centrifugal torques, gravity on both angles — is what
//! independent joint PIDs do not model and computed torque cancels.
//!
//! - **Training**: episodes of [`EPISODE_PERIODS`] periods (10 s) on two endless training streams drawn from the
//!   run's seed, cut by [`learning_task::End::TimeLimit`]; each starts at rest on the references.
//! - **Cases**: the tuning (4) and test (10) cases are pairs of references drawn from their own seeds; the fixed
//!   case is the first pair of [`FIXED_SEEDS`]. The quick variant has shorter references and 2 and 3 cases.
//! - **Actions**: one per pair of joint torques, five levels of each joint ([`JOINT_TORQUES`], 25 actions):
//!   one learner chooses both torques, so it can learn what the coupling asks of both joints at once; the one
//!   training loop drives one agent with one action index.
//! - **Detectors**: for each joint the position error (a fine and a coarse detector), its rate and its integral
//!   (eight, [`DETECTORS`]).
//! - **Reward**: `−(|e₁| + |e₂|)`, equation 7 summed over the joints. **Score**: the mean over the samples after
//!   each action of `e₁² + e₂²` ([`TwoLinkEvaluation::mse`]), lower is better.
//!
//! The fixed controllers ([`controllers::Fixed`]): Ziegler–Nichols joint PIDs, joint PIDs tuned by Nelder–Mead on
//! the tuning cases ([`BASELINE`], the classical baseline; the suite's score 0 is no torque), and computed torque
//! with the exact model ([`REFERENCE`], score 1). See `docs/twolink.md` ("The tracking task").

pub mod controllers;
mod episode;

use arm_task::observe::{Errors, IntegralConfig};
use arm_task::reference::{Reference, ReferenceConfig};
/// The harness's one error type (re-exported: the crate's one path to it).
pub use bench_base::BenchError;
use cl_core::{Detector, Problem};
use ctrl_computed_torque::{JointReference, Tracking};
use learning_task::{Case, SetName};
use plant_twolink::{SampledTwoLink, TwoLinkParams};
use serde::{Deserialize, Serialize};

pub use controllers::{BASELINE, Fixed, JointPids, REFERENCE, TunedJoints, TwoLinkController};
pub use episode::{SavedTwoLinkEpisode, TwoLinkEpisode};

/// The task's control period, s.
pub const PERIOD: f64 = 0.01;
/// RK4 steps per period (2 ms each).
pub const SUBSTEPS: u32 = 5;
/// Periods per training episode (10 s).
pub const EPISODE_PERIODS: u64 = 1000;
/// Each joint's five torques, N·m: a ladder whose smallest step changes the joint's velocity by about 0.12 rad/s
/// (joint 1, stretched out) and 0.28 rad/s (joint 2) over one period, and whose largest exceeds the joint's
/// greatest gravity torque (13.7 and 2.0 N·m) with room to accelerate; within the limits of 40 and 20 N·m.
pub const JOINT_TORQUES: [[f64; 5]; 2] =
    [[-24.0, -8.0, 0.0, 8.0, 24.0], [-6.0, -1.5, 0.0, 1.5, 6.0]];
/// The detectors: name, joint, signal (0 position error, 1 its rate, 2 its integral), bins, half-range. As the arm
/// task's Table 1, each joint's position error has a fine detector (±0.2 rad) and a coarse one (±π), never
/// combined in one rule ([`EXCLUSIVE`]): the fine one resolves tracking, the coarse one tells a fallen or
/// turned-over joint which way back is.
pub const DETECTORS: [(&str, usize, usize, u16, f64); 8] = [
    ("e1_fine", 0, 0, 16, 0.2),
    ("e1", 0, 0, 16, std::f64::consts::PI),
    ("e1_dot", 0, 1, 16, 5.0),
    ("e1_int", 0, 2, 8, 0.05),
    ("e2_fine", 1, 0, 16, 0.2),
    ("e2", 1, 0, 16, std::f64::consts::PI),
    ("e2_dot", 1, 1, 16, 5.0),
    ("e2_int", 1, 2, 8, 0.05),
];
/// The pairs of [`DETECTORS`] no rule combines: each joint's fine and coarse position error.
pub const EXCLUSIVE: [(usize, usize); 2] = [(0, 1), (4, 5)];
/// The learners that apply: CL on the eight detectors, and tabular Q over the two joints' errors and rates
/// (8⁴ cells × 25 actions).
pub const LEARNERS: [&str; 2] = ["cl", "tabular-q"];
/// The seeds of the fixed, tuning and test cases: case `i` of a set uses seeds `first + 2i` and `first + 2i + 1`.
pub const FIXED_SEEDS: u64 = 70_001;
/// The first seeds of the tuning and test cases.
const SET_SEEDS: [u64; 2] = [71_001, 72_001];
/// Added to a run's seed for joint 2's training stream (joint 1's uses the seed itself).
const JOINT2_SALT: u64 = 0x4a32;
/// The integral of each joint's error is clamped at this, rad·s.
const INTEGRAL_CLAMP: f64 = 0.05;

/// Joint `joint`'s reference distribution with `segments` evaluation segments: steepness 8 1/s (a 10–90 % rise
/// in 0.55 s, which the torque limits can follow), segments of 1.5–4 s, targets within ±1 rad (joint 1, from the
/// horizontal) and ±1.2 rad (joint 2, relative to link 1), from 0.
pub fn joint_reference(joint: usize, segments: usize) -> ReferenceConfig {
    let span = if joint == 0 { 1.0 } else { 1.2 };
    ReferenceConfig {
        steepness: 8.0,
        duration_min: 1.5,
        duration_max: 4.0,
        target_min: -span,
        target_max: span,
        eval_segments: segments,
        eval_seed: 0,
        start_angle: 0.0,
    }
}

/// The acceleration of `reference` at `t` (rad/s²), from its logistic segments: `Δ k² s (1 − s)(1 − 2s) / norm`.
pub fn reference_acceleration(reference: &Reference, t: f64) -> f64 {
    let Some(seg) = reference
        .segments()
        .iter()
        .find(|s| t >= s.start_time && t <= s.end_time())
    else {
        return 0.0;
    };
    let logistic = |x: f64| 1.0 / (1.0 + (-x).exp());
    let (k, half) = (seg.steepness, 0.5 * seg.duration);
    let norm = logistic(k * half) - logistic(-k * half);
    let s = logistic(k * (t - seg.start_time - half));
    (seg.to - seg.from) * k * k * s * (1.0 - s) * (1.0 - 2.0 * s) / norm
}

/// One evaluation case: a reference per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoLinkCase {
    /// The joints' references.
    pub references: [Reference; 2],
}

impl TwoLinkCase {
    /// The joint reference (positions, velocities, accelerations) at `t`.
    pub fn at(&self, t: f64) -> JointReference {
        let [a, b] = [self.references[0].at(t), self.references[1].at(t)];
        JointReference {
            q: [a.theta, b.theta],
            qd: [a.omega, b.omega],
            qdd: [
                reference_acceleration(&self.references[0], t),
                reference_acceleration(&self.references[1], t),
            ],
        }
    }

    /// Control periods of an evaluation: the shorter reference's.
    pub fn steps(&self, period: f64) -> usize {
        self.references[0]
            .steps(period)
            .min(self.references[1].steps(period))
    }
}

/// What a controller sees at sample k: the arm's state with the reference (computed torque's observation) and
/// each joint's tracking errors (the PIDs' and the learners').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkObservation {
    /// The sample index k.
    pub index: usize,
    /// The state and the reference at t_k.
    pub tracking: Tracking,
    /// Each joint's errors (position, velocity, integral).
    pub errors: [Errors; 2],
}

/// One evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwoLinkEvaluation {
    /// Mean of `e₁² + e₂²` over the samples after each action, rad²: the score.
    pub mse: f64,
    /// Each joint's mean squared error, rad².
    pub joint_mse: [f64; 2],
}

/// One link's parameters, as a saved run names them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinkIdentity {
    /// kg.
    pub mass: f64,
    /// m.
    pub length: f64,
    /// m.
    pub com_distance: f64,
    /// kg·m².
    pub inertia: f64,
    /// N·m·s/rad.
    pub friction: f64,
    /// N·m.
    pub torque_limit: f64,
}

/// What names the task in a saved run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TwoLinkIdentity {
    /// The links.
    pub links: [LinkIdentity; 2],
    /// m/s².
    pub gravity: f64,
    /// s.
    pub period: f64,
    /// RK4 steps per period.
    pub substeps: u32,
    /// The joints' reference distributions.
    pub references: [ReferenceConfig; 2],
    /// Periods per training episode.
    pub episode_periods: u64,
}

/// The two-link arm's tracking task.
#[derive(Clone, Debug)]
pub struct TwoLinkTask {
    plant: SampledTwoLink,
    problem: Problem,
    references: [ReferenceConfig; 2],
    fixed: TwoLinkCase,
    tuning: Vec<TwoLinkCase>,
    test: Vec<TwoLinkCase>,
    tuned: std::sync::OnceLock<TunedJoints>,
}

impl TwoLinkTask {
    /// The task on [`TwoLinkParams::standard`] at the task's sampling, references of 8 segments.
    ///
    /// # Errors
    /// As [`TwoLinkTask::new`] (none).
    pub fn standard() -> Result<Self, BenchError> {
        Self::new(Self::plant_of(TwoLinkParams::standard())?, 8, [4, 10])
    }

    /// The quick variant for CI: references of 3 segments, 2 tuning and 3 test cases.
    ///
    /// # Errors
    /// As [`TwoLinkTask::new`] (none).
    pub fn quick() -> Result<Self, BenchError> {
        Self::new(Self::plant_of(TwoLinkParams::standard())?, 3, [2, 3])
    }

    /// `params` sampled at [`PERIOD`] in [`SUBSTEPS`] RK4 steps.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming `plant` for parameters the plant refuses.
    pub fn plant_of(params: TwoLinkParams) -> Result<SampledTwoLink, BenchError> {
        SampledTwoLink::new(params, PERIOD, SUBSTEPS)
            .map_err(|e| BenchError::config("plant", "two-link", e.to_string()))
    }

    /// The task on `plant`, with references of `segments` segments and `counts` tuning and test cases.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming `segments` if 0, or `torque_limit` if a joint's limit is below its largest
    /// torque of [`JOINT_TORQUES`]; [`BenchError::Problem`] if `cl-core` rejects the detectors.
    pub fn new(
        plant: SampledTwoLink,
        segments: usize,
        counts: [usize; 2],
    ) -> Result<Self, BenchError> {
        if segments == 0 {
            return Err(BenchError::config("segments", 0, "at least 1"));
        }
        let detectors = DETECTORS
            .iter()
            .map(|&(name, _, _, bins, r)| Detector::uniform(name, bins, -r, r))
            .collect::<Result<Vec<_>, _>>()?;
        let limits = plant.arm().params().links.map(|l| l.torque_limit);
        for (j, levels) in JOINT_TORQUES.iter().enumerate() {
            if levels.iter().any(|t| t.abs() > limits[j]) {
                return Err(BenchError::config(
                    "torque_limit",
                    limits[j],
                    format!(
                        "at least joint {}'s largest torque, {} N·m",
                        j + 1,
                        levels[4]
                    ),
                ));
            }
        }
        let actions = (0..25)
            .map(|a| {
                let [t1, t2] = torques(a);
                format!("({t1:+}, {t2:+}) N·m")
            })
            .collect();
        let problem = Problem::new(detectors, actions, &EXCLUSIVE)?;
        let references = [joint_reference(0, segments), joint_reference(1, segments)];
        let case = |first: u64| TwoLinkCase {
            references: [0, 1]
                .map(|j| Reference::evaluation_with_seed(&references[j], first + j as u64)),
        };
        let set =
            |first: u64, count: usize| (0..count as u64).map(|i| case(first + 2 * i)).collect();
        Ok(Self {
            plant,
            problem,
            fixed: case(FIXED_SEEDS),
            tuning: set(SET_SEEDS[0], counts[0]),
            test: set(SET_SEEDS[1], counts[1]),
            references,
            tuned: std::sync::OnceLock::new(),
        })
    }

    /// The plant.
    pub fn plant(&self) -> &SampledTwoLink {
        &self.plant
    }

    /// The joints' reference distributions.
    pub fn references(&self) -> &[ReferenceConfig; 2] {
        &self.references
    }

    /// The case `case`.
    pub fn case(&self, case: Case) -> &TwoLinkCase {
        match case {
            Case::Fixed => &self.fixed,
            Case::Held(SetName::Tuning, i) => &self.tuning[i],
            Case::Held(SetName::Test, i) => &self.test[i],
        }
    }

    /// The held cases of `set`.
    pub fn set(&self, set: SetName) -> &[TwoLinkCase] {
        match set {
            SetName::Tuning => &self.tuning,
            SetName::Test => &self.test,
        }
    }

    /// A fresh tracker of one joint's errors: wrapped to (−π, π] as the arm task's (a joint that turns over is a full turn off, not far off), the integral clamped at ±0.05 rad·s.
    pub fn tracker(&self) -> arm_task::observe::ErrorTracker {
        let integral = IntegralConfig {
            clamp: Some(INTEGRAL_CLAMP),
            leak: 0.0,
        };
        arm_task::observe::ErrorTracker::new(self.plant.period(), true, &integral)
    }

    /// The torques of action `a`, N·m.
    pub fn torques(&self, a: usize) -> [f64; 2] {
        torques(a)
    }
}

/// The torques of action `a`: joint 1's level `a / 5`, joint 2's `a % 5`.
fn torques(a: usize) -> [f64; 2] {
    [JOINT_TORQUES[0][a / 5], JOINT_TORQUES[1][a % 5]]
}

/// The reward of a period that ends at the joints' errors `errors`: `−(|e₁| + |e₂|)`, equation 7 summed over the
/// joints.
pub fn reward(errors: &[Errors; 2]) -> f64 {
    -(errors[0].position.abs() + errors[1].position.abs())
}

/// The detector values of the joints' errors, in [`DETECTORS`] order.
pub fn detector_values(errors: &[Errors; 2], out: &mut [f64]) {
    for (o, &(_, joint, signal, _, _)) in out.iter_mut().zip(&DETECTORS) {
        let e = &errors[joint];
        *o = [e.position, e.velocity, e.integral][signal];
    }
}
