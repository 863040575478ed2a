//! The sections of [`LearnerConfig`] (its named configurations are in `named.rs`).
//!
//! Every section has `#[serde(default)]`: a field left out takes the value of [`LearnerConfig::recommended`];
//! unknown fields are refused, with their name.

use serde::{Deserialize, Serialize};

use super::eviction::{CapacitySchedule, Consolidate, Dominated, Protect, Subsume};

/// Which active rule predicts the q value of an action (the *winner* of equations 1 and 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum WinnerRule {
    /// The paper (section 2): the rule with the lowest dispersion drawn from equation 1, among the competing rules.
    Dispersion,
    /// The most specific (highest-order) competing rule; the dispersion drawn from equation 1 breaks ties between
    /// rules of that order.
    MostSpecific,
    /// Specificity by inclusion: among the competing rules, those whose view is not strictly included in another
    /// competing rule's view; the lowest dispersion drawn from equation 1 among them. Unlike
    /// [`WinnerRule::MostSpecific`], a rule over two irrelevant detectors does not outrank a rule over one relevant
    /// detector just by having more features.
    Maximal,
}

/// How the winners of the next situation are chosen for the Bellman target (equation 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum TargetWinner {
    /// Drawn as in action selection (equation 1 sampled): the literal reading, at the cost of one more draw per rule.
    Sampled,
    /// The deterministic counterpart: the sampled dispersion replaced by its upper 95 % confidence bound.
    Deterministic,
}

/// When the redundancy test of elimination runs on a rule that has just been updated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum EliminationSchedule {
    /// After every update once the rule has the test's `min_samples`.
    EveryUpdate,
    /// When the rule's sample count reaches `min_samples` · 2^k, k = 0, 1, 2, … (few tests, each with more power
    /// than the last).
    Doubling,
}

/// Action selection in learning mode (equations 1–2, plus exploration).
///
/// Defaults: `winner = "most_specific"`, `min_samples = 2`, `exploration = 0.4`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Selection {
    /// Which active rule is an action's winner (equations 1–2); also used, deterministically, by the target and
    /// evaluation.
    pub winner: WinnerRule,
    /// Minimum samples n for a rule to compete for winner, at least 2 (equation 1 needs f = n − 1 ≥ 1).
    pub min_samples: u32,
    /// ε in [0, 1], the probability of a uniformly random action in learning mode ([`crate::Learner::select`]).
    /// The paper relies only on the exploration of equations 1–2 (ε = 0).
    pub exploration: f64,
}

/// The Bellman target (equation 3).
///
/// Defaults: `gamma = 0.7`, `winner = "deterministic"`, `steps = 1`, `watkins = false`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Target {
    /// γ in [0, 1), the discount factor.
    pub gamma: f64,
    /// How the next situation's winners are chosen.
    pub winner: TargetWinner,
    /// n in 1..=16: the target of a transition sums the n rewards from it on, discounted, and bootstraps on the
    /// winners of the situation n steps later (1: equation 3). Learning is delayed by n − 1 steps.
    #[serde(skip_serializing_if = "is_one")]
    pub steps: u32,
    /// Watkins's correction of the n-step target (needs `steps` > 1): the return is cut at the first exploratory
    /// action after the transition, an action whose deterministic winner's q is below the best action's in its
    /// situation; the target then bootstraps on the winners' max at that situation. Off: the uncorrected return.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub watkins: bool,
}

fn is_one(n: &u32) -> bool {
    *n == 1
}

/// Evaluation mode ([`crate::Learner::greedy`]).
///
/// Default: `lower_bound = 1`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Evaluation {
    /// k ≥ 0, finite: each action's winner is ranked by q − k · sqrt(e²/n) (0: by q).
    pub lower_bound: f64,
    /// Whether the greedy action is chosen only among the actions whose winners are of the highest order any
    /// action's winner has in the situation (ours; `false`, the default, is the paper's comparison of every
    /// action's winner). An action valued only by a more general rule than the others is then not chosen over them.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub same_order: bool,
}

/// Habituation: a rule used repeatedly in close succession is updated at a lower rate.
///
/// At each use the habituation level h ← h · exp(−Δ/τ) + 1, Δ the steps since the rule's last use; the sample
/// weighs w = 1/h and the update rate is α = w / (W + w), W the total weight of the rule's earlier samples (so q
/// stays a weighted mean of its targets).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Habituation {
    /// τ > 0, finite: habituation's memory in learning steps.
    pub time: f64,
}

/// The learning rate of equation 4.
///
/// Default: no habituation, α = 1/(1 + n).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearningRate {
    /// Habituation on (`Some`) or off (`None`, every sample weighs 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub habituation: Option<Habituation>,
}

/// Which rules of a newly generated view are created, and when.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum NewViewRules {
    /// The paper: only the executed action's rule.
    ExecutedAction,
    /// Every action's rule, all created with the view.
    AllActions,
    /// Every action's rule, the executed action's created with the view and each other action's at its first use
    /// in the view. A rule with no sample never competes, so the decisions are those of
    /// [`NewViewRules::AllActions`]; only rules that are used are stored.
    OnFirstUse {
        /// With [`Generation::need`] or [`Generation::trigger`]: a rule is created at a use only at a step with a
        /// need (otherwise at the action's first use in the view). Needs `need` or `trigger`.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        only_on_need: bool,
    },
}

/// Need-driven generation: a new view is generated only at a step where the executed action's winner (the
/// deterministic winner among its active rules, before the update) mispredicted the target by more than its own
/// dispersion explains: |target − q_w| > `factor` · sqrt(e²_w) + `floor`. With no competing rule of the action,
/// the need is always there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Need {
    /// k ≥ 0, finite: the part relative to the winner's dispersion.
    pub factor: f64,
    /// ≥ 0, finite: the absolute part, in units of the return.
    #[serde(default)]
    pub floor: f64,
}

/// The probability of generating a rule of each detector combination, and how elimination moves it.
///
/// Defaults: `initial = 1`, `decrease = 0.1`, `increase = 0`, `min = 0.01`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GenerationProbability {
    /// The initial probability of every combination, in (0, 1].
    pub initial: f64,
    /// On an elimination (or a redundant verdict of [`Elimination::FeedbackOnly`]), the combination's probability
    /// is multiplied by (1 − this), in [0, 1).
    pub decrease: f64,
    /// When a rule passes the redundancy test (it is not redundant), its combination's probability p moves towards
    /// 1: p ← p + this · (1 − p), in [0, 1].
    pub increase: f64,
    /// The floor of the probabilities, in (0, `initial`].
    pub min: f64,
}

/// Rule generation (section 2).
///
/// Defaults: `min_samples = 5`, `rules = "on_first_use"`, the probabilities of [`GenerationProbability`], no cap,
/// no need test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Generation {
    /// Minimum samples of every used rule before a new view is generated (at least 1).
    pub min_samples: u32,
    /// Which rules of a new view are created, and when.
    pub rules: NewViewRules,
    /// The generation probabilities.
    pub probability: GenerationProbability,
    /// A cap (at least 1) on the total number of rules: generation stops at the cap; `None`: no cap.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_rules: Option<usize>,
    /// Need-driven generation on (`Some`); `None`: generation whenever the sample condition holds (the paper).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub need: Option<Need>,
    /// Error-triggered generation on (`Some`, the parent algorithm's trigger); `None`: off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trigger: Option<ErrorTrigger>,
    /// How the pair of used rules combined into a new view is chosen.
    #[serde(default, skip_serializing_if = "Parents::is_uniform")]
    pub parents: Parents,
}

/// The scale against which [`ErrorTrigger`] judges a prediction error, and [`Parents::Closer`] a parent's error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ErrorScale {
    /// The dispersion sqrt(e²) of the empty rule: a rule with no feature, always active and in accordance with
    /// every action, updated towards every target (the parent algorithm's average error ē).
    EmptyRule,
    /// The running mean of the errors |target − q_p| measured so far (every step with a competing rule).
    MeanError,
}

/// Error-triggered generation (the parent algorithm's trigger, Porta & Celaya 2005): views are generated only at a
/// step where the executed action's most precise competing rule p (the lowest upper confidence bound of the
/// dispersion, before the update) mispredicted the target by more than `factor` times the average error:
/// |target − q_p| > `factor` · scale. At most `views` views are generated at such a step. With no competing rule
/// of the action, the trigger always fires. Conflicts with [`Generation::need`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ErrorTrigger {
    /// k > 0, finite: the multiple of the scale above which an error triggers generation.
    pub factor: f64,
    /// τ ≥ 1: the most views generated at one triggering step (distinct detector combinations).
    #[serde(default = "one")]
    pub views: u32,
    /// The average error.
    #[serde(default = "empty_rule")]
    pub scale: ErrorScale,
}

fn one() -> u32 {
    1
}

fn empty_rule() -> ErrorScale {
    ErrorScale::EmptyRule
}

/// How generation chooses the two used rules whose views are combined.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum Parents {
    /// Every new combination of two used rules' views equally likely (the paper).
    #[default]
    Uniform,
    /// Biased towards rules whose prediction was closer to the target (the parent algorithm): a pair weighs
    /// w₁ · w₂ with w = 1 / (1 + |target − q| / s), s the [`ErrorScale`]; a combination weighs its best pair.
    Closer {
        /// The scale s.
        scale: ErrorScale,
    },
}

impl Parents {
    fn is_uniform(&self) -> bool {
        *self == Parents::Uniform
    }
}

/// Which rule a full rule set removes to make room for a new one ([`Capacity`]). Order-1 rules are never removed
/// (unless [`Capacity::evict_order1`]), nor any rule active in the current situation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Victim {
    /// The candidate with the fewest samples; the least recently updated among equals.
    LeastSamples,
    /// The least recently updated (or created) candidate.
    LeastRecent,
    /// The most redundant candidate by the similarity test: the lowest Welch statistic
    /// |q − q_g| / sqrt(e²/n + e_g²/n_g) against its existing generalizations (same action); a rule or
    /// generalization with fewer than 2 samples counts as a statistic of 2.
    Redundant,
    /// XCS's deletion vote: the candidate whose combination holds the most rules, weighted by how poorly it
    /// predicts, (rules of its combination) · (1 + sqrt(e²) / sqrt(e²_∅)), e²_∅ the empty rule's dispersion.
    Crowded,
}

/// A fixed maximum of rules with eviction while generation goes on (the parent algorithm's μ): at the cap, each
/// new rule replaces one judged least useful among `candidates` rules of order ≥ 2 (of order ≥ 1 with
/// `evict_order1`) examined in turn by a rotating hand over the rule slots. Conflicts with [`Generation::max_rules`]
/// (which stops generation instead).
/// The optional [`Protect`], [`Subsume`] and [`Dominated`] sort the candidates into tiers before `victim` ranks them;
/// the optional [`CapacitySchedule`] lets the cap fall to `max_rules` during training, the optional [`Consolidate`]
/// reduces the set to `max_rules` once, by the rules' greedy decisions.
///
/// Default: off (`LearnerConfig::capacity` is `None` in [`LearnerConfig::paper`] and [`LearnerConfig::recommended`];
/// [`LearnerConfig::compact`] holds 7 457 rules).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Capacity {
    /// The most rules (at least 1).
    pub max_rules: usize,
    /// Which rule is removed.
    pub victim: Victim,
    /// How many rules (1 to 1 024) are examined per eviction.
    #[serde(default = "default_candidates")]
    pub candidates: u32,
    /// Protection of young rules (off when `None`, the default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub protect: Option<Protect>,
    /// Subsumption by a well-sampled generalization (off when `None`, the default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subsume: Option<Subsume>,
    /// The value-aware victim (off when `None`, the default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dominated: Option<Dominated>,
    /// A cap that falls to `max_rules` during training (off when `None`, the default: `max_rules` throughout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<CapacitySchedule>,
    /// A one-time reduction to `max_rules` by the rules' greedy decisions (off when `None`, the default; exclusive
    /// with `schedule`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub consolidate: Option<Consolidate>,
    /// Whether order-1 rules are candidates too (ours; `false`, the default, keeps every order-1 rule). An evicted
    /// order-1 rule is stored again, with empty statistics, at its action's next execution in a situation it
    /// covers (as a generated view's rule is stored at its action's first use), and takes that step's target as its
    /// first sample.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub evict_order1: bool,
    /// Shares of the budget learned from use (ours; `false`, the default, has none): a candidate of order ≥ 2 whose
    /// detector combination holds a larger part of the rules of order ≥ 2 than its part of the decisions is a
    /// preferred victim (as [`Subsume`]'s and [`Dominated`]'s are). A combination's decisions count the learning
    /// steps at which one of its rules was among the executed action's most specific competing rules (those of the
    /// highest order with at least `selection.min_samples` samples, before the update; every such rule counts).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub share: bool,
}

fn default_candidates() -> u32 {
    16
}

/// The similarity criterion of the redundancy test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum Similarity {
    /// The paper: Welch's t-test of `cl-stats` fails to reject equal q at this two-sided level, in (0, 1).
    /// A *higher* level rejects similarity more easily, so eliminates less.
    Welch {
        /// The two-sided level.
        level: f64,
    },
    /// Equivalence within a tolerance δ (finite, > 0): |q − q_g| + 1.645 · sqrt(e²/n + e_g²/n_g) ≤ δ (both
    /// one-sided tests of a TOST at 5 %, normal approximation). Well-sampled rules whose values agree within δ are
    /// merged; poorly sampled ones are kept.
    Equivalence {
        /// δ.
        tolerance: f64,
    },
}

/// The redundancy test: a rule of order ≥ 2 is redundant with an existing generalization (same action, view
/// strictly included) when both have `min_samples` samples and their estimates are similar.
///
/// Defaults: Welch's test at level 0.05, `min_samples = 20`, the doubling schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RedundancyTest {
    /// The similarity criterion.
    pub similarity: Similarity,
    /// Minimum samples of both rules before their similarity is tested (at least 2).
    pub min_samples: u32,
    /// When the test runs on an updated rule.
    pub schedule: EliminationSchedule,
}

/// Elimination of redundant rules (section 2).
///
/// Default: `Off` ([`LearnerConfig::recommended`], [`LearnerConfig::compact`]); [`LearnerConfig::paper`] uses
/// `Remove` with the default [`RedundancyTest`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum Elimination {
    /// No test, no elimination.
    Off,
    /// A redundant rule is removed and its combination's generation probability lowered.
    Remove {
        /// The redundancy test.
        #[serde(default)]
        test: RedundancyTest,
        /// When a rule is eliminated, the rules of the same view with fewer than the test's `min_samples` samples
        /// (never tested) are eliminated with it.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        untested_siblings: bool,
    },
    /// The verdicts only move the generation probabilities; no rule is removed.
    FeedbackOnly {
        /// The redundancy test.
        #[serde(default)]
        test: RedundancyTest,
    },
}

/// Pruning of stale rules: a rule of order ≥ 2 with fewer than `min_samples` samples that has not been used
/// (updated) for `age` learning steps is removed; the sweep runs every `age` / 8 steps.
/// Unlike elimination it does not change the generation probabilities.
///
/// Default: off (`LearnerConfig::pruning` is `None` in every named configuration).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pruning {
    /// Rules with fewer samples than this (at least 1) may be pruned.
    pub min_samples: u32,
    /// The age in learning steps (since creation or the last update), at least 8.
    pub age: u32,
}

/// Every open parameter and completion of the CL algorithm (section 2), in sections; [`LearnerConfig::check`]
/// turns it into the [`ValidConfig`](crate::ValidConfig) that [`crate::Learner::new`] takes.
///
/// Serializes with `deny_unknown_fields`, so it can be embedded in a TOML or JSON configuration; a section or field
/// left out takes [`LearnerConfig::recommended`]'s value.
///
/// The sections, each documented with its defaults: [`Selection`], [`Target`], [`Evaluation`], [`LearningRate`]
/// (with [`Habituation`]), [`Generation`] (with [`NewViewRules`], [`GenerationProbability`], [`Need`]),
/// [`Elimination`] (with [`RedundancyTest`], [`Similarity`]) and [`Pruning`]. The table of the three named
/// configurations is in `docs/algorithm.md`.
///
/// # Examples
///
/// ```
/// use cl_core::{Elimination, LearnerConfig};
///
/// let mut config = LearnerConfig::recommended();
/// config.selection.exploration = 0.1;
/// assert_eq!(config.elimination, Elimination::Off);
/// let valid = config.check()?;
/// assert_eq!(valid.sections().selection.exploration, 0.1);
/// # Ok::<(), cl_core::ConfigError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnerConfig {
    /// Action selection (equations 1–2).
    pub selection: Selection,
    /// The Bellman target (equation 3).
    pub target: Target,
    /// Evaluation mode.
    pub evaluation: Evaluation,
    /// The learning rate (equation 4, habituation).
    pub learning_rate: LearningRate,
    /// Rule generation.
    pub generation: Generation,
    /// A maximum of rules with eviction (`None`: off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub capacity: Option<Capacity>,
    /// Elimination of redundant rules.
    pub elimination: Elimination,
    /// Pruning of stale rules (`None`: off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pruning: Option<Pruning>,
    /// Experience replay (`None`: off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replay: Option<super::replay::Replay>,
    /// The schedule of exploration and of the learning rate (`None`: constant ε, equation 4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule: Option<super::schedule::Schedule>,
}

impl Default for LearnerConfig {
    /// [`LearnerConfig::recommended`].
    fn default() -> Self {
        Self::recommended()
    }
}

macro_rules! default_from_recommended {
    ($($section:ident: $ty:ty),*) => {
        $(impl Default for $ty {
            /// This section of [`LearnerConfig::recommended`].
            fn default() -> Self {
                LearnerConfig::recommended().$section
            }
        })*
    };
}
default_from_recommended!(selection: Selection, target: Target, evaluation: Evaluation, generation: Generation);

impl Default for GenerationProbability {
    /// The probabilities of every named configuration.
    fn default() -> Self {
        LearnerConfig::recommended().generation.probability
    }
}

impl Default for RedundancyTest {
    /// The paper's test: Welch's test at level 0.05 once both rules have 20 samples, on the doubling schedule.
    fn default() -> Self {
        RedundancyTest {
            similarity: Similarity::Welch { level: 0.05 },
            min_samples: 20,
            schedule: EliminationSchedule::Doubling,
        }
    }
}
