//! A learner that corrects a PID: the arm with a PID in the loop, the CL learner's actions offsets (V) added to the
//! PID's voltage. Learning starts from the PID (action 0 is the zero offset, the greedy choice of a learner that
//! knows nothing), and the learner can only improve on it where it has learned an offset that helps.
//!
//! At sample k the PID sees the errors at t_k and gives u_PID (clipped at the task's voltage limit); the learner
//! sees the same errors through its detectors and chooses an offset δ_a; the arm holds u_PID + δ_a for the period
//! (saturated by the arm). The reward, the references, the error tracker and the training stream are the task's.
//! The PID's state (its integral) is part of the plant the learner sees: it is reset with the arm, at the start of a
//! run and of every evaluation.

use bench_base::ResumableTask;
use cl_core::{Learner, LearnerConfig};
use control_traits::Controller;
use ctrl_pid::{AntiWindup, ParallelGains};
use learning_task::{Case, LearningTask, Period, Run, SetName};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::config::TaskConfig;
use crate::control::{ClAgent, Greedy};
use crate::error::BenchError;
use crate::feedforward::{Feedforward, FeedforwardPid, PidFeedforward};
use crate::learning::{ArmEpisode, ArmEpisodeState};
use crate::observe::Errors;
use crate::reference::Reference;
use crate::rng::{BenchRng, RunSeeds};
use crate::task::{ArmTask, Evaluation, Task};
use crate::tuned_pid::PidSetup;

/// The task of a learner that corrects a PID: the tracking task, the PID and the learner's offsets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualSpec {
    /// The tracking task (arm, detectors, references); its voltages are not the actions.
    pub task: TaskConfig,
    /// The PID whose output the learner corrects.
    pub pid: PidSetup,
    /// The PID's feedforward of the reference's motion (none by default).
    #[serde(default)]
    pub feedforward: Feedforward,
    /// The offsets, V, one per action; the first is the one a learner without experience chooses (0 V).
    pub offsets: Vec<f64>,
    /// The plant steps spent choosing the PID (its tuning), counted with the learner's.
    pub pid_steps: u64,
    /// What an offset multiplies before it is added (volts as they are by default).
    #[serde(default, skip_serializing_if = "OffsetScale::is_volts")]
    pub scale: OffsetScale,
}

/// What the learner's offsets multiply: the voltage added at a period is δ_a · s, s given by the scale.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum OffsetScale {
    /// s = 1: the offsets are volts.
    #[default]
    Volts,
    /// s = α_r, the reference's acceleration (rad/s²): each offset is a correction of the acceleration
    /// feedforward's gain, V·s²/rad, chosen per situation.
    ReferenceAcceleration,
    /// s = |α_r|: an offset grows with the reference's acceleration; its sign is the learner's.
    AccelerationMagnitude,
    /// s = u, the corrected controller's own voltage: each offset is a relative correction of it.
    BaseOutput,
}

impl OffsetScale {
    /// Whether the offsets are volts as they are.
    pub fn is_volts(&self) -> bool {
        *self == Self::Volts
    }

    /// s at a period whose errors are `errors` and whose corrected controller gives `base`, V.
    pub fn factor(self, errors: &Errors, base: f64) -> f64 {
        match self {
            Self::Volts => 1.0,
            Self::ReferenceAcceleration => errors.reference_acceleration,
            Self::AccelerationMagnitude => errors.reference_acceleration.abs(),
            Self::BaseOutput => base,
        }
    }
}

impl ResidualSpec {
    /// The corrector chosen on the tuning references: the tuned PID ([`TUNED_GAINS`], no anti-windup) corrected by
    /// offsets of 0, ±0.25, ±0.5, ±1 and ±2 V on the detectors of [`TaskConfig::sample_efficient`] (Table 1's and a
    /// finer position detector). Its PID's tuning is [`TUNED_STEPS`] plant steps.
    pub fn corrector() -> Self {
        Self {
            task: TaskConfig::sample_efficient(),
            pid: PidSetup {
                gains: TUNED_GAINS,
                anti_windup: AntiWindup::None,
            },
            offsets: Self::symmetric_offsets(&[0.25, 0.5, 1.0, 2.0]),
            pid_steps: TUNED_STEPS,
            feedforward: Feedforward::NONE,
            scale: OffsetScale::Volts,
        }
    }

    /// [`ResidualSpec::corrector`] over the tuned PID with its feedforward of the reference's motion
    /// ([`Feedforward::TUNED`]), chosen on the tuning references by the screen of [`FEEDFORWARD_SCREEN_STEPS`]; its
    /// controller's choice is [`TUNED_STEPS`] and [`Feedforward::TUNED_STEPS`] plant steps.
    pub fn feedforward_corrector() -> Self {
        Self {
            feedforward: Feedforward::TUNED,
            pid_steps: TUNED_STEPS + Feedforward::TUNED_STEPS,
            ..Self::corrector()
        }
    }

    /// Offsets `0, ±steps[0], ±steps[1], …`, V: zero first, then each magnitude negative then positive.
    pub fn symmetric_offsets(steps: &[f64]) -> Vec<f64> {
        std::iter::once(0.0)
            .chain(steps.iter().flat_map(|&v| [-v, v]))
            .collect()
    }
}

/// The gains of the PID tuned on the tuning set without anti-windup ([`crate::tuned_pid::tune_on_tuning_set`] from
/// the ZN gains, default options), recorded so that a run need not repeat the search; a test repeats it.
pub const TUNED_GAINS: ParallelGains = ParallelGains {
    kp: 770.160505273068,
    ki: 132.14988969732497,
    kd: 18.886920327706918,
};

/// The plant steps of that tuning: the ultimate-gain experiment's 6 400 and the search's objective's 911 412.
pub const TUNED_STEPS: u64 = 6_400 + 911_412;

/// The plant steps of the screen that chose [`ResidualSpec::corrector`] on the tuning references
/// (`examples/residual_screen.rs`, docs/experiments.md): 9 950 000 training iterations of 42 candidates and a debug
/// run, 3 299 940 of their tuning-set evaluations, 47 142 of the search stopped at 50 000 steps whose PID three
/// candidates corrected.
pub const SCREEN_STEPS: u64 = 9_950_000 + 3_299_940 + 47_142;

/// The plant steps of the screen that chose [`ResidualSpec::feedforward_corrector`] after it: 6 candidates of
/// 3 runs × 50 000 iterations and 3 of 3 × 250 000, each run evaluated on the tuning set at five checkpoints.
pub const FEEDFORWARD_SCREEN_STEPS: u64 =
    6 * 3 * (50_000 + 5 * 5_238) + 3 * 3 * (250_000 + 5 * 5_238);

/// A [`ResidualSpec`] built: the tracking task and the learner's task over the offsets.
#[derive(Clone, Debug)]
pub struct ResidualTask {
    spec: ResidualSpec,
    task: Task,
    control: ArmTask,
    base: PidFeedforward,
    /// The PID of `base` as it starts a run or an evaluation (its integral at 0).
    pid: FeedforwardPid,
    offsets: Vec<f64>,
    scale: OffsetScale,
}

impl ResidualTask {
    /// Builds the task of `spec`.
    ///
    /// # Errors
    /// As [`Task::new`]; [`BenchError::Config`] naming `offsets` if an offset is not finite or the first is not 0;
    /// [`BenchError::Parameters`] if the PID's gains are refused.
    pub fn new(spec: &ResidualSpec) -> Result<Self, BenchError> {
        if spec.offsets.first() != Some(&0.0) {
            return Err(BenchError::config(
                "offsets[0]",
                format!("{:?}", spec.offsets.first()),
                "0 V: the action of a learner without experience is the PID's own",
            ));
        }
        if let Some((i, v)) = spec
            .offsets
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(BenchError::config(
                format!("offsets[{i}]"),
                v,
                "a finite voltage",
            ));
        }
        let task = Task::new(spec.task.clone())?;
        let base = PidFeedforward {
            pid: spec.pid,
            feedforward: spec.feedforward,
        };
        let pid = base.controller(&task)?;
        let control = task.control_with_inputs(spec.offsets.clone())?;
        Ok(Self {
            spec: spec.clone(),
            task,
            control,
            base,
            pid,
            offsets: spec.offsets.clone(),
            scale: spec.scale,
        })
    }

    /// The tracking task (its references, tracker, reward and arm).
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The learner's task: the arm, the detectors and one action per offset.
    pub fn control(&self) -> &ArmTask {
        &self.control
    }

    /// The PID and its feedforward: the controller the learner corrects.
    pub fn base(&self) -> &PidFeedforward {
        &self.base
    }

    /// Number of possible situations × actions of the learner's problem (the complete table's size).
    pub fn situations_total(&self) -> u64 {
        u64::try_from(self.control.problem().situations_total()).unwrap_or(u64::MAX)
    }

    /// A fresh training run of the CL learner of `config` correcting the PID, with `seeds`: the one training loop
    /// ([`Run`]) on this task.
    ///
    /// # Errors
    /// [`BenchError::LearnerConfig`] if `cl-core` rejects the configuration, [`BenchError::Problem`] if the first
    /// observation has no situation.
    pub fn run(
        &self,
        config: &LearnerConfig,
        seeds: RunSeeds,
    ) -> Result<Run<'_, Self, ClAgent>, BenchError> {
        let learner = Learner::new(self.control.problem().clone(), config.check()?);
        let agent = ClAgent::new(learner, BenchRng::seed_from_u64(seeds.learner_seed));
        Ok(Run::new(self, agent, seeds.reference_seed)?)
    }

    /// The greedy policy of `learner` with the PID on `reference`, from a fresh PID and the arm at rest.
    ///
    /// # Errors
    /// As [`Task::evaluate_on`].
    pub fn evaluate_on(
        &self,
        reference: &Reference,
        learner: &Learner,
    ) -> Result<Evaluation, BenchError> {
        self.evaluate_all(&[reference], learner)
            .map(|mut e| e.remove(0))
    }

    /// [`ResidualTask::evaluate_on`] on each of `references`, in order (one memo of the greedy actions for all).
    ///
    /// # Errors
    /// As [`Task::evaluate_on`].
    pub fn evaluate_all(
        &self,
        references: &[&Reference],
        learner: &Learner,
    ) -> Result<Vec<Evaluation>, BenchError> {
        let mut greedy = Greedy::new(&self.control, learner);
        references
            .iter()
            .map(|r| self.corrected_on(r, &mut |e| Ok(greedy.act(e)?)))
            .collect()
    }

    /// The offsets `offset` chooses added to a fresh PID's voltage on `reference`, the arm at rest.
    ///
    /// The offsets' controller is taken as a closure, its error already a [`BenchError`]: a bound converting a
    /// generic controller's error here would stand in for the conversion [`Task::evaluate_on`] needs.
    fn corrected_on(
        &self,
        reference: &Reference,
        offset: &mut dyn FnMut(&Errors) -> Result<f64, BenchError>,
    ) -> Result<Evaluation, BenchError> {
        let mut policy = Corrected {
            pid: self.pid.clone(),
            offset,
            scale: self.scale,
        };
        self.task.evaluate_on(reference, &mut policy)
    }
}

/// The PID's voltage plus an offset (scaled): the corrected controller of an evaluation.
struct Corrected<'c> {
    pid: FeedforwardPid,
    offset: &'c mut dyn FnMut(&Errors) -> Result<f64, BenchError>,
    scale: OffsetScale,
}

impl Controller<Errors> for Corrected<'_> {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, errors: &Errors) -> Result<f64, BenchError> {
        let u = self.pid.act(errors)?;
        Ok(u + self.scale.factor(errors, u) * (self.offset)(errors)?)
    }
}

/// A training episode of the corrector: the arm's episode, the PID in the loop, and the errors it acts on next.
#[derive(Clone, Debug)]
pub struct ResidualEpisode {
    /// The arm's episode (arm, integral, training stream, detector values, clock).
    pub arm: ArmEpisode,
    pid: FeedforwardPid,
    errors: Errors,
}

/// The corrector's task as a [`LearningTask`]: the arm's endless training episode with the PID in the loop, one
/// action per offset; the arm's cases, each evaluated with a fresh PID; the PID it corrects as the baseline.
impl LearningTask for ResidualTask {
    type Observation = Errors;
    type Input = f64;
    type Episode = ResidualEpisode;
    type Evaluation = Evaluation;
    type Error = BenchError;
    type EvalError = BenchError;

    fn problem(&self) -> &cl_core::Problem {
        self.control.problem()
    }

    /// The arm's first episode ([`Task::start_observed`]) and a fresh PID.
    fn start(&self, seed: u64) -> ResidualEpisode {
        let (arm, errors) = self.task.start_observed(seed);
        ResidualEpisode {
            arm,
            pid: self.pid.clone(),
            errors,
        }
    }

    /// The arm's new episode and a fresh PID (the arm's episodes never end, so the training loop never asks).
    fn reset(&self, episode: &mut ResidualEpisode) {
        self.task.reset(&mut episode.arm);
        episode.pid = self.pid.clone();
    }

    fn values<'e>(&self, episode: &'e ResidualEpisode) -> &'e [f64] {
        &episode.arm.values
    }

    /// The PID's voltage for the current errors plus offset `action`, held on the arm for one period.
    fn step(&self, episode: &mut ResidualEpisode, action: usize) -> Result<Period, BenchError> {
        let bias = episode.pid.act(&episode.errors)?;
        let input = bias + self.scale.factor(&episode.errors, bias) * self.offsets[action];
        let (period, errors) = self
            .task
            .step_input_on(self.control.plant(), &mut episode.arm, input)
            .map_err(|source| {
                BenchError::simulation(
                    format!("training diverged at iteration {}", episode.arm.periods),
                    source,
                )
            })?;
        episode.errors = errors;
        Ok(period)
    }

    fn detector_values(&self, observation: &Errors, out: &mut [f64]) {
        self.task.detector_values(observation, out);
    }

    fn input(&self, action: usize) -> f64 {
        self.offsets[action]
    }

    fn cases(&self, set: SetName) -> usize {
        self.task.set(set).len()
    }

    fn evaluate<C, CE>(&self, case: Case, controller: &mut C) -> Result<Evaluation, BenchError>
    where
        C: Controller<Errors, Action = f64, Error = CE>,
        BenchError: From<CE>,
    {
        let reference = match case {
            Case::Fixed => self.task.reference(),
            Case::Held(set, i) => &self.task.set(set)[i],
        };
        self.corrected_on(reference, &mut |e| Ok(controller.act(e)?))
    }

    fn score(&self, evaluation: &Evaluation) -> f64 {
        evaluation.mse
    }

    /// The PID it corrects, with its feedforward.
    fn baseline(&self, set: SetName) -> Result<Vec<f64>, BenchError> {
        self.task
            .set(set)
            .iter()
            .map(|r| Ok(self.task.evaluate_on(r, &mut self.pid.clone())?.mse))
            .collect()
    }
}

/// The saved form of a [`ResidualEpisode`]: the arm's episode, the PID's state and the errors it acts on next.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualEpisodeState {
    /// The arm's episode.
    pub arm: ArmEpisodeState,
    /// The PID's state in the loop (its integral, its previous error and output).
    pub pid: ctrl_pid::PidState,
    /// The errors the PID and the learner act on at the next period.
    pub errors: Errors,
}

/// The corrector's task is resumable: its identity is its specification, its saved episode the arm's with the
/// PID's state, so a stopped run continues exactly.
impl ResumableTask for ResidualTask {
    type Identity = ResidualSpec;
    type Saved = ResidualEpisodeState;

    fn identity(&self) -> ResidualSpec {
        self.spec.clone()
    }

    fn save_episode(&self, episode: &ResidualEpisode) -> ResidualEpisodeState {
        ResidualEpisodeState {
            arm: episode.arm.save(),
            pid: episode.pid.state(),
            errors: episode.errors,
        }
    }

    fn restore_episode(&self, saved: ResidualEpisodeState) -> Result<ResidualEpisode, BenchError> {
        let arm = self.task.restore_episode(saved.arm)?;
        let mut pid = self.pid.clone();
        pid.restore(saved.pid)?;
        Ok(ResidualEpisode {
            arm,
            pid,
            errors: saved.errors,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pid_baseline;
    use crate::reference::SetName;
    use crate::rng::run_seeds;
    use crate::tuned_pid::tune_on_tuning_set;
    use ctrl_pid::TuneOptions;

    #[test]
    fn the_correctors_pid_is_the_tuned_pid_and_its_steps_are_the_tunings() {
        let spec = ResidualSpec::corrector();
        let task = Task::new(TaskConfig::paper()).unwrap();
        let zn = pid_baseline::tune(&task, &Default::default()).unwrap();
        let start = ParallelGains::from(zn.gains);
        let tuned =
            tune_on_tuning_set(&task, start, AntiWindup::None, &TuneOptions::default()).unwrap();
        assert_eq!(spec.pid, tuned.pid);
        assert_eq!(spec.pid_steps, zn.plant_steps(&task) + tuned.plant_steps);
        assert_eq!(spec.task.reference_sets, TaskConfig::paper().reference_sets);
        assert_eq!(spec.offsets.len(), 9);
        ResidualTask::new(&spec).unwrap();
    }

    fn spec() -> ResidualSpec {
        let task = TaskConfig::paper();
        let t = Task::new(task.clone()).unwrap();
        let zn = pid_baseline::tune(&t, &Default::default()).unwrap();
        ResidualSpec {
            task,
            pid: PidSetup::new(zn.gains, AntiWindup::None),
            offsets: ResidualSpec::symmetric_offsets(&[1.0, 4.0]),
            pid_steps: zn.plant_steps(&t),
            feedforward: Feedforward::NONE,
            scale: OffsetScale::Volts,
        }
    }

    #[test]
    fn a_learner_without_experience_is_the_pid_bit_for_bit() {
        let spec = spec();
        let task = ResidualTask::new(&spec).unwrap();
        let run = task
            .run(&LearnerConfig::recommended(), run_seeds(1, 0))
            .unwrap();
        for r in task.task().set(SetName::Tuning) {
            let corrected = task.evaluate_on(r, run.agent().learner()).unwrap();
            let pid = task
                .task()
                .evaluate_on(r, &mut spec.pid.controller(task.task()).unwrap())
                .unwrap();
            assert_eq!(corrected, pid);
        }
        assert_eq!(task.control().problem().num_actions(), 5);
        assert_eq!(task.situations_total(), 44 * 22 * 22 * 5);
    }

    #[test]
    fn a_scale_multiplies_the_offsets_and_an_untrained_learner_is_still_the_pid() {
        let e = Errors {
            reference_acceleration: -3.0,
            ..Errors::default()
        };
        assert_eq!(OffsetScale::Volts.factor(&e, 7.0), 1.0);
        assert_eq!(OffsetScale::ReferenceAcceleration.factor(&e, 7.0), -3.0);
        assert_eq!(OffsetScale::AccelerationMagnitude.factor(&e, 7.0), 3.0);
        assert_eq!(OffsetScale::BaseOutput.factor(&e, 7.0), 7.0);
        let r = &Task::new(TaskConfig::paper()).unwrap().set(SetName::Tuning)[0].clone();
        let mut mse = Vec::new();
        for scale in [OffsetScale::ReferenceAcceleration, OffsetScale::BaseOutput] {
            let spec = ResidualSpec { scale, ..spec() };
            let task = ResidualTask::new(&spec).unwrap();
            let run = task
                .run(&LearnerConfig::recommended(), run_seeds(1, 0))
                .unwrap();
            let pid = task
                .task()
                .evaluate_on(r, &mut spec.pid.controller(task.task()).unwrap())
                .unwrap();
            assert_eq!(task.evaluate_on(r, run.agent().learner()).unwrap(), pid);
            let mut run = run;
            for _ in 0..2_000 {
                run.iterate().unwrap();
            }
            mse.push(task.evaluate_on(r, run.agent().learner()).unwrap().mse);
        }
        assert_ne!(mse[0], mse[1]);
    }

    #[test]
    fn training_moves_the_policy_off_the_pid_and_is_reproducible() {
        let spec = spec();
        let task = ResidualTask::new(&spec).unwrap();
        let r = &task.task().set(SetName::Tuning)[0];
        let train = || {
            let mut run = task
                .run(&LearnerConfig::recommended(), run_seeds(1, 0))
                .unwrap();
            for _ in 0..2_000 {
                run.iterate().unwrap();
            }
            assert_eq!(run.done(), 2_000);
            task.evaluate_on(r, run.agent().learner()).unwrap().mse
        };
        let (a, b) = (train(), train());
        assert_eq!(a.to_bits(), b.to_bits());
        let pid = task
            .task()
            .evaluate_on(r, &mut spec.pid.controller(task.task()).unwrap())
            .unwrap()
            .mse;
        assert_ne!(a, pid);
    }

    #[test]
    fn offsets_that_do_not_start_at_zero_or_are_not_finite_are_refused() {
        let mut bad = spec();
        bad.offsets = vec![1.0, 0.0];
        let e = ResidualTask::new(&bad).unwrap_err().to_string();
        assert!(e.contains("offsets[0]"), "{e}");
        bad.offsets = vec![0.0, f64::NAN];
        let e = ResidualTask::new(&bad).unwrap_err().to_string();
        assert!(e.contains("offsets[1]"), "{e}");
    }

    #[test]
    fn a_saved_episode_continues_exactly_and_its_pid_state_matters() {
        let task = ResidualTask::new(&spec()).unwrap();
        let actions = |k: usize| (k * 7 + 3) % task.offsets.len();
        let mut episode = task.start(5);
        for k in 0..300 {
            task.step(&mut episode, actions(k)).unwrap();
        }
        let saved: ResidualEpisodeState =
            serde_json::from_str(&serde_json::to_string(&task.save_episode(&episode)).unwrap())
                .unwrap();
        let mut restored = task.restore_episode(saved.clone()).unwrap();
        let mut fresh_pid = task.restore_episode(saved).unwrap();
        fresh_pid.pid = task.pid.clone();
        let (mut same, mut differ) = (true, false);
        for k in 300..400 {
            let a = task.step(&mut episode, actions(k)).unwrap();
            let b = task.step(&mut restored, actions(k)).unwrap();
            let c = task.step(&mut fresh_pid, actions(k)).unwrap();
            same &= a.reward.to_bits() == b.reward.to_bits() && episode.errors == restored.errors;
            differ |= a.reward.to_bits() != c.reward.to_bits();
        }
        assert!(same, "the restored episode left the uninterrupted one");
        assert!(
            differ,
            "a fresh PID continued the same: the test shows nothing"
        );
        assert_eq!(task.values(&episode), task.values(&restored));
    }
}
