//! The named configurations of [`LearnerConfig`]: the paper's literal reading and the project's presets.

use super::sections::*;

impl LearnerConfig {
    /// The literal reading of section 2; where the paper gives no value, the most neutral one.
    ///
    /// Winner by lowest sampled dispersion (eq. 1), its sampled mean (eq. 2), highest wins; target winners sampled
    /// as in selection; rules generated for the executed action only, after 20 samples of every used rule;
    /// no exploration beyond equations 1–2; α = 1/(1+n) with habituation (τ = 20 steps); elimination by Welch's
    /// test at level 0.05 once both rules have 20 samples, on the doubling schedule;
    /// each elimination multiplies the combination's generation probability by 0.9 (floor 0.01).
    /// γ = 0.9 (the paper gives none).
    pub fn paper() -> Self {
        LearnerConfig {
            selection: Selection {
                winner: WinnerRule::Dispersion,
                min_samples: 2,
                exploration: 0.0,
            },
            target: Target {
                gamma: 0.9,
                winner: TargetWinner::Sampled,
                steps: 1,
                watkins: false,
            },
            evaluation: Evaluation {
                lower_bound: 0.0,
                same_order: false,
            },
            learning_rate: LearningRate {
                habituation: Some(Habituation { time: 20.0 }),
            },
            generation: Generation {
                min_samples: 20,
                rules: NewViewRules::ExecutedAction,
                probability: GenerationProbability {
                    initial: 1.0,
                    decrease: 0.1,
                    increase: 0.0,
                    min: 0.01,
                },
                max_rules: None,
                need: None,
                trigger: None,
                parents: Parents::Uniform,
            },
            capacity: None,
            elimination: Elimination::Remove {
                test: RedundancyTest::default(),
                untested_siblings: false,
            },
            pruning: None,
            replay: None,
            schedule: None,
        }
    }

    /// The project's recommended configuration: the paper completed where its literal reading fails.
    ///
    /// The best configuration of the independent prototype described beside the paper: a new view's rules for
    /// every action; the most specific rule with at least 2 samples wins (sampled dispersion breaking ties);
    /// generation after 5 samples; ε = 0.4 (the prototype's 0.1, raised after measuring on the tuning references,
    /// `docs/experiments.md`); γ = 0.7; greedy evaluation on q − sqrt(e²/n); no habituation.
    /// A generated view's rule for an action is stored only from that action's first use in the view
    /// ([`NewViewRules::OnFirstUse`]): the same decisions as creating all of them at once, with about half the
    /// rules. Elimination is off: on a tracking task shaped like the paper's it cost about 1.5× the tracking error
    /// for 2.8× fewer rules (`docs/experiments.md`). [`LearnerConfig::compact`] bounds the rules with a [`Capacity`].
    pub fn recommended() -> Self {
        let paper = Self::paper();
        LearnerConfig {
            selection: Selection {
                winner: WinnerRule::MostSpecific,
                min_samples: 2,
                exploration: 0.4,
            },
            target: Target {
                gamma: 0.7,
                winner: TargetWinner::Deterministic,
                steps: 1,
                watkins: false,
            },
            evaluation: Evaluation {
                lower_bound: 1.0,
                same_order: false,
            },
            learning_rate: LearningRate { habituation: None },
            generation: Generation {
                min_samples: 5,
                rules: NewViewRules::OnFirstUse {
                    only_on_need: false,
                },
                ..paper.generation
            },
            capacity: None,
            elimination: Elimination::Off,
            pruning: None,
            replay: None,
            schedule: None,
        }
    }

    /// The best configuration measured at or below the paper's 7 457 rules at every step: [`LearnerConfig::recommended`]
    /// with a [`Capacity`] of 7 457 rules (generation goes on, each new rule evicting the rule with the fewest samples
    /// among 256 examined; never an order-1 rule), its own ε = 0.35 (0.4 measured worse at the capacity), and a greedy
    /// action chosen among the actions whose winners are of the situation's highest order
    /// ([`Evaluation::same_order`]); chosen on the tuning references (`docs/algorithm.md` gives its test-set figures,
    /// `docs/experiments.md` the measurements).
    pub fn compact() -> Self {
        let recommended = Self::recommended();
        LearnerConfig {
            selection: Selection {
                exploration: 0.35,
                ..recommended.selection
            },
            evaluation: Evaluation {
                same_order: true,
                ..recommended.evaluation
            },
            capacity: Some(Capacity {
                max_rules: 7457,
                victim: Victim::LeastSamples,
                candidates: 256,
                protect: None,
                subsume: None,
                dominated: None,
                schedule: None,
                consolidate: None,
                evict_order1: false,
                share: false,
            }),
            ..recommended
        }
    }

    /// [`LearnerConfig::recommended`] with experience replay ([`Replay`](crate::Replay): 4 transitions
    /// replayed per step from a buffer of the last 50 000, moving q only), γ = 0.8 (replay carries the longer
    /// horizon's values back through the holds) and its own ε = 0.35 (the centre of the plateau 0.30–0.40 measured
    /// with replay on its task): more learning from the same number of iterations, at about 2.2 × the cost of a
    /// training iteration. Chosen on the tuning references, on the task with the finer position detector
    /// (`docs/experiments.md`).
    pub fn sample_efficient() -> Self {
        let recommended = Self::recommended();
        LearnerConfig {
            selection: Selection {
                exploration: 0.35,
                ..recommended.selection
            },
            target: Target {
                gamma: 0.8,
                ..recommended.target.clone()
            },
            replay: Some(super::replay::Replay {
                capacity: 50_000,
                per_step: 4,
                rate: 1.0,
                every: 1,
            }),
            ..recommended
        }
    }
}
