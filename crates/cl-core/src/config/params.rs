//! The checked configuration as the learner's steps read it: one enum per choice whose options exclude each other,
//! one named struct per group of numbers. [`LearnerConfig::check`](super::LearnerConfig::check) builds it; the
//! learner matches on it.

use super::eviction::{CapacitySchedule, Consolidate, Preferences};
use super::replay::ReplayParams;
use super::schedule::ScheduleParams;
use super::sections::{EliminationSchedule, ErrorScale, TargetWinner, Victim, WinnerRule};

/// The checked configuration, by mechanism.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Params {
    /// Winner selection (equations 1–2) and exploration.
    pub selection: SelectionParams,
    /// The target (equation 3) and how many steps it sums.
    pub target: TargetParams,
    /// The greedy evaluation policy.
    pub greedy: GreedyParams,
    /// τ of habituation; `None`: off (every sample weighs 1).
    pub habituation_time: Option<f64>,
    /// Rule generation.
    pub generation: GenerationParams,
    /// The bound on the number of rules.
    pub budget: RuleBudget,
    /// The redundancy test and what its verdicts do.
    pub elimination: EliminationParams,
    /// Pruning of stale rules; `None`: off.
    pub pruning: Option<PruningParams>,
    /// Experience replay; `None`: off.
    pub replay: Option<ReplayParams>,
    /// The schedule of exploration and of the rate's floor; `None`: constant ε, equation 4.
    pub schedule: Option<ScheduleParams>,
}

/// Action selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SelectionParams {
    /// Which active rule is an action's winner.
    pub winner: WinnerRule,
    /// The samples a rule needs to compete for winner.
    pub min_samples: u32,
    /// ε, the probability of a uniformly random action.
    pub exploration: f64,
}

/// The target of a transition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TargetParams {
    /// γ.
    pub gamma: f64,
    /// How the bootstrap situation's winners are chosen.
    pub winner: TargetWinner,
    /// How many rewards the target sums before it bootstraps.
    pub steps: TargetSteps,
}

/// How many rewards a target sums.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TargetSteps {
    /// Equation 3: the reward and the next situation's winners.
    OneStep,
    /// The n-step return (n ≥ 2), uncorrected.
    NStep {
        /// n.
        steps: u32,
    },
    /// The n-step return (n ≥ 2) cut at the first exploratory action (Watkins).
    Watkins {
        /// n.
        steps: u32,
    },
}

impl TargetSteps {
    /// n (1 for [`TargetSteps::OneStep`]).
    pub fn n(self) -> u32 {
        match self {
            TargetSteps::OneStep => 1,
            TargetSteps::NStep { steps } | TargetSteps::Watkins { steps } => steps,
        }
    }
}

/// The greedy policy's ranking of the actions' winners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GreedyParams {
    /// k of q − k · sqrt(e²/n).
    pub lower_bound: f64,
    /// Which actions are compared.
    pub compared: Compared,
}

/// Which actions the greedy policy compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Compared {
    /// Every action (the paper).
    EveryAction,
    /// Only the actions whose winners are of the highest order among the actions' winners.
    HighestOrder,
}

/// Rule generation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GenerationParams {
    /// The samples every used rule needs before a new view is generated.
    pub min_samples: u32,
    /// Which rules of a new view are created, and when.
    pub new_views: NewViews,
    /// Which steps generate.
    pub trigger: Trigger,
    /// The generation probabilities.
    pub probability: Probabilities,
    /// The scale of the parents' bias; `None`: uniform parents.
    pub parents: Option<ErrorScale>,
}

/// Which rules of a new view are created, and when.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum NewViews {
    /// Only the executed action's rule.
    ExecutedAction,
    /// Every action's rule, with the view.
    AllActions,
    /// The executed action's rule with the view, every other action's at its first use in the view.
    OnFirstUse,
    /// As [`NewViews::OnFirstUse`], but a rule is stored at a use only at a step that generates.
    OnFirstUseAtNeed,
}

impl NewViews {
    /// Whether the executed action's missing rules of the active views are stored at this step (`generates`:
    /// whether the step generates).
    #[inline]
    pub fn stores_at_use(self, generates: bool) -> bool {
        match self {
            NewViews::ExecutedAction | NewViews::AllActions => false,
            NewViews::OnFirstUse => true,
            NewViews::OnFirstUseAtNeed => generates,
        }
    }
}

/// Which learning steps generate a new view (when the sample condition holds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Trigger {
    /// Every step (the paper).
    Always,
    /// A step where the executed action's most precise rule mispredicted by more than its dispersion explains.
    Need(NeedTest),
    /// A step where that rule's error exceeds a multiple of a running error scale.
    Error(ErrorTriggerParams),
}

/// The need test: |target − q| > `factor` · sqrt(e²) + `floor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NeedTest {
    /// k, relative to the rule's dispersion.
    pub factor: f64,
    /// The absolute part.
    pub floor: f64,
}

/// The error trigger: |target − q| > `factor` · the scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ErrorTriggerParams {
    /// k.
    pub factor: f64,
    /// Views generated per trigger.
    pub views: u32,
    /// The scale the error is compared with.
    pub scale: ErrorScale,
}

/// The generation probabilities and how the redundancy test moves them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Probabilities {
    /// Every combination's initial probability.
    pub initial: f64,
    /// The factor (1 − this) of a redundant verdict.
    pub decrease: f64,
    /// The move towards 1 of a passed test.
    pub increase: f64,
    /// The floor.
    pub min: f64,
}

/// The bound on the number of rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RuleBudget {
    /// No bound.
    Unbounded,
    /// Generation stops at `max_rules`.
    Stop {
        /// The cap.
        max_rules: usize,
    },
    /// Each new rule beyond the capacity evicts one.
    Evict(CapacityParams),
}

impl RuleBudget {
    /// The capacity, if rules are evicted.
    #[inline]
    pub fn capacity(&self) -> Option<&CapacityParams> {
        match self {
            RuleBudget::Evict(c) => Some(c),
            _ => None,
        }
    }

    /// The lowest order an eviction may remove (1 with `capacity.evict_order1`, else 2).
    #[inline]
    pub fn min_victim_order(&self) -> u32 {
        self.capacity().map_or(2, |c| c.min_victim_order)
    }

    /// Whether shares of the budget are learned from use (`capacity.share`).
    #[inline]
    pub fn share(&self) -> bool {
        self.capacity().is_some_and(|c| c.share)
    }
}

/// A capacity with eviction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CapacityParams {
    /// The most rules (at the end of a schedule, after a one-time reduction).
    pub max_rules: usize,
    /// How the victim is chosen among the candidates.
    pub victim: Victim,
    /// The candidates examined per eviction.
    pub candidates: u32,
    /// The victim preferences.
    pub preferences: Preferences,
    /// How the cap moves during training.
    pub size: CapacitySize,
    /// The lowest order an eviction may remove.
    pub min_victim_order: u32,
    /// Whether shares of the budget are learned from use.
    pub share: bool,
}

/// How the capacity's cap moves during training.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CapacitySize {
    /// `max_rules` throughout.
    Fixed,
    /// Falling to `max_rules` on a schedule.
    Scheduled(CapacitySchedule),
    /// Reduced to `max_rules` once, by the rules' decisions.
    Consolidated(Consolidate),
}

/// The redundancy test and what its verdicts do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum EliminationParams {
    /// No test.
    Off,
    /// Redundant rules are removed (and their combination's probability lowered).
    Remove {
        /// The test.
        test: TestParams,
        /// The never-tested rules of an eliminated rule's view go with it.
        untested_siblings: bool,
    },
    /// The verdicts only move the generation probabilities.
    FeedbackOnly {
        /// The test.
        test: TestParams,
    },
}

impl EliminationParams {
    /// The redundancy test, if it runs.
    #[inline]
    pub fn test(&self) -> Option<&TestParams> {
        match self {
            EliminationParams::Off => None,
            EliminationParams::Remove { test, .. } | EliminationParams::FeedbackOnly { test } => {
                Some(test)
            }
        }
    }
}

/// The redundancy test's numbers (the Welch test's critical values are in the [`super::ValidConfig`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TestParams {
    /// The samples both rules need.
    pub min_samples: u32,
    /// When an updated rule is tested.
    pub schedule: EliminationSchedule,
    /// The equivalence tolerance δ; `None`: Welch's test.
    pub tolerance: Option<f64>,
}

impl TestParams {
    /// The paper's test ([`super::RedundancyTest::default`]): Welch's, once both rules have 20 samples, on the
    /// doubling schedule; what [`crate::Learner::eliminate_redundant`] applies with elimination off.
    pub const PAPER: TestParams = TestParams {
        min_samples: 20,
        schedule: EliminationSchedule::Doubling,
        tolerance: None,
    };
}

/// Pruning of stale rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PruningParams {
    /// Rules with fewer samples may be pruned.
    pub min_samples: u32,
    /// Steps without an update after which they are.
    pub age: u32,
}

impl Params {
    /// Whether the empty rule and the running mean error are kept (the error trigger, the parents' bias or the
    /// crowded victim reads them).
    #[inline]
    pub fn tracks_errors(&self) -> bool {
        matches!(self.generation.trigger, Trigger::Error(_))
            || self.generation.parents.is_some()
            || self
                .budget
                .capacity()
                .is_some_and(|c| c.victim == Victim::Crowded)
    }
}
