//! The two tracking tasks as [`Tracked`]: the arm with a variable load (`task-armload`) and the two-link arm
//! (`task-twolink`), each through its crate's public API.

use arm_task::config::Signal;
use arm_task::observe::{ErrorTracker, Errors};
use learning_task::{Case, LearningTask, SetName};
use plant_twolink::TwoLinkState;
use task_armload::{ArmLoadTask, BenchError, LoadObservation, LoadedState};
use task_twolink::{TwoLinkObservation, TwoLinkTask};

use crate::tracking::{Observed, Tracked};

/// The observed signals of the arm task's detectors: the position error, its rate and its integral.
fn arm_observed(task: &ArmLoadTask) -> Vec<Observed> {
    let config = task.arm_task().config();
    [
        Signal::PositionError,
        Signal::VelocityError,
        Signal::IntegralError,
    ]
    .into_iter()
    .filter_map(|s| {
        let detector = config.detectors.iter().position(|d| d.signal == s)?;
        let (low, high) = crate::arm::signal_range(config, s);
        Some(Observed {
            detector,
            low,
            high,
            position: s == Signal::PositionError,
        })
    })
    .collect()
}

impl Tracked for ArmLoadTask {
    const NAME: &'static str = "armload";
    const TITLE: &'static str = "arm with a variable load";
    const TRAINING_PERIODS: u64 = task_armload::EPISODE_PERIODS;
    type State = LoadedState;
    type Trackers = ErrorTracker;

    fn build(quick: bool) -> Result<Self, BenchError> {
        if quick {
            Self::quick()
        } else {
            Self::standard()
        }
    }
    fn period(&self) -> f64 {
        self.plant().period()
    }
    fn observed(&self) -> Vec<Observed> {
        arm_observed(self)
    }
    fn input_numbers(&self, action: usize) -> Vec<f64> {
        vec![self.input(action)]
    }
    fn zero() -> f64 {
        0.0
    }
    fn training_state(episode: &task_armload::LoadEpisode) -> LoadedState {
        episode.state
    }
    fn episode_periods(episode: &task_armload::LoadEpisode) -> u64 {
        episode.state.periods
    }
    fn numbers(s: &LoadedState) -> Vec<f64> {
        vec![s.arm.theta, s.arm.omega, s.mass()]
    }
    fn observation_state(o: &LoadObservation) -> LoadedState {
        o.state
    }
    fn observation_errors(o: &LoadObservation) -> Vec<f64> {
        vec![o.errors.position]
    }
    fn case_steps(&self, case: Case) -> usize {
        self.case(case).reference.steps(self.period())
    }
    fn case_start(&self, case: Case) -> (LoadedState, ErrorTracker) {
        let c = self.case(case);
        let state = LoadedState::at_rest(c.reference.at(0.0).theta, c.load);
        (state, self.arm_task().tracker())
    }
    fn advance(
        &self,
        s: &mut LoadedState,
        action: usize,
    ) -> Result<(), task_armload::LoadStepError> {
        control_traits::Plant::step(self.plant(), s, self.input(action))
    }
    fn case_observe(
        &self,
        case: Case,
        k: usize,
        s: &LoadedState,
        tracker: &mut ErrorTracker,
        values: &mut [f64],
    ) -> f64 {
        let reference = self.case(case).reference.at(k as f64 * self.period());
        let errors = tracker.observe(reference, s.arm.theta, s.arm.omega);
        self.arm_task().detector_values(&errors, values);
        arm_task::observe::reward(errors.position)
    }
    fn controllers() -> (Vec<&'static str>, &'static str, &'static str) {
        use task_armload::{BASELINE, Fixed, REFERENCE};
        (
            Fixed::ALL.iter().map(|f| f.name()).collect(),
            BASELINE.name(),
            REFERENCE.name(),
        )
    }
    fn fixed_mse(&self, name: &str, set: SetName) -> Result<Vec<f64>, BenchError> {
        let fixed = task_armload::Fixed::ALL
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| unknown_controller::<Self>(name))?;
        ArmLoadTask::fixed_mse(self, fixed, set)
    }
}

impl Tracked for TwoLinkTask {
    const NAME: &'static str = "twolink";
    const TITLE: &'static str = "two-link arm";
    const TRAINING_PERIODS: u64 = task_twolink::EPISODE_PERIODS;
    type State = TwoLinkState;
    type Trackers = [ErrorTracker; 2];

    fn build(quick: bool) -> Result<Self, BenchError> {
        if quick {
            Self::quick()
        } else {
            Self::standard()
        }
    }
    fn period(&self) -> f64 {
        self.plant().period()
    }
    fn observed(&self) -> Vec<Observed> {
        let d = &task_twolink::DETECTORS;
        let mut out = Vec::new();
        for joint in 0..2 {
            for signal in 0..3 {
                let reading = || d.iter().filter(|x| x.1 == joint && x.2 == signal);
                let (Some(detector), Some(high)) = (
                    d.iter().position(|x| x.1 == joint && x.2 == signal),
                    reading().map(|x| x.4).reduce(f64::max),
                ) else {
                    continue;
                };
                out.push(Observed {
                    detector,
                    low: -high,
                    high,
                    position: signal == 0,
                });
            }
        }
        out
    }
    fn input_numbers(&self, action: usize) -> Vec<f64> {
        self.input(action).to_vec()
    }
    fn zero() -> [f64; 2] {
        [0.0; 2]
    }
    fn training_state(episode: &task_twolink::TwoLinkEpisode) -> TwoLinkState {
        episode.state
    }
    fn episode_periods(episode: &task_twolink::TwoLinkEpisode) -> u64 {
        episode.periods
    }
    fn numbers(s: &TwoLinkState) -> Vec<f64> {
        s.to_array().to_vec()
    }
    fn observation_state(o: &TwoLinkObservation) -> TwoLinkState {
        o.tracking.state
    }
    fn observation_errors(o: &TwoLinkObservation) -> Vec<f64> {
        o.errors.iter().map(|e| e.position).collect()
    }
    fn case_steps(&self, case: Case) -> usize {
        self.case(case).steps(self.period())
    }
    fn case_start(&self, case: Case) -> (TwoLinkState, [ErrorTracker; 2]) {
        let state = TwoLinkState::at_rest(self.case(case).at(0.0).q);
        (state, [self.tracker(), self.tracker()])
    }
    fn advance(&self, s: &mut TwoLinkState, action: usize) -> Result<(), plant_twolink::StepError> {
        control_traits::Plant::step(self.plant(), s, self.input(action))
    }
    fn case_observe(
        &self,
        case: Case,
        k: usize,
        s: &TwoLinkState,
        trackers: &mut [ErrorTracker; 2],
        values: &mut [f64],
    ) -> f64 {
        let reference = self.case(case).at(k as f64 * self.period());
        let errors: [Errors; 2] = [0, 1].map(|j| {
            let r = arm_task::reference::RefPoint {
                theta: reference.q[j],
                omega: reference.qd[j],
            };
            trackers[j].observe(r, s.q[j], s.qd[j])
        });
        task_twolink::detector_values(&errors, values);
        task_twolink::reward(&errors)
    }
    fn controllers() -> (Vec<&'static str>, &'static str, &'static str) {
        use task_twolink::{BASELINE, Fixed, REFERENCE};
        (
            Fixed::ALL.iter().map(|f| f.name()).collect(),
            BASELINE.name(),
            REFERENCE.name(),
        )
    }
    fn fixed_mse(&self, name: &str, set: SetName) -> Result<Vec<f64>, BenchError> {
        let fixed = task_twolink::Fixed::ALL
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| unknown_controller::<Self>(name))?;
        TwoLinkTask::fixed_mse(self, fixed, set)
    }
}

/// The error for a fixed controller `name` that `T` does not have.
fn unknown_controller<T: Tracked>(name: &str) -> BenchError {
    BenchError::config(
        "controller",
        format!("{name:?}"),
        format!("one of {:?} ({})", T::controllers().0, T::NAME),
    )
}
