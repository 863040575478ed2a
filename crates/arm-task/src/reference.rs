//! The reference trajectory: chained sigma-shaped sub-trajectories.
//!
//! Each sub-trajectory (a *segment*) moves the reference angle from where the previous one ended to a random target, over a random duration.
//! Its shape is a logistic transition centred in the segment, rescaled so that it starts exactly at the segment's start angle and ends exactly at its target:
//!
//! θ_r(τ) = θ_from + (θ_to − θ_from) · (σ(k (τ − T/2)) − σ(−k T/2)) / (σ(k T/2) − σ(−k T/2)), 0 ≤ τ ≤ T,
//!
//! with σ the logistic function, k the steepness (1/s) and T the segment's duration.
//! The angle is continuous, and so is the velocity up to k e^(−kT/2) (below 10⁻⁵ rad/s for the default ranges).
//! The steepness is calibrated against the PID (see `docs/reproduction.md`).
//!
//! Training uses an endless [`ReferenceStream`]; evaluation uses one fixed [`Reference`] of 20 segments generated from a constant seed.

use rand::{Rng, RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::limits::num;
use crate::rng::BenchRng;

/// Shape and random ranges of the reference trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceConfig {
    /// Steepness k of each logistic transition, 1/s (10–90 % rise in 4.39 / k seconds).
    pub steepness: f64,
    /// Shortest segment duration, s.
    pub duration_min: f64,
    /// Longest segment duration, s.
    pub duration_max: f64,
    /// Lowest target angle, rad.
    pub target_min: f64,
    /// Highest target angle, rad.
    pub target_max: f64,
    /// Number of segments of the evaluation reference (the paper: 20).
    pub eval_segments: usize,
    /// Seed of the evaluation reference; constant, so every run and the PID see the same reference.
    pub eval_seed: u64,
    /// Reference angle at the start of training and of the evaluation reference, rad.
    pub start_angle: f64,
}

impl ReferenceConfig {
    /// The reproduction's reference: steepness 23 1/s, durations 1.5–5.5 s, targets within ±1 rad, 20 evaluation segments.
    ///
    /// The ranges follow the paper's Figure 2 (20 sub-trajectories in about 70 s, angle within about ±1 rad).
    /// The steepness is the calibration documented in `docs/reproduction.md`.
    pub fn paper() -> Self {
        Self {
            steepness: 23.0,
            duration_min: 1.5,
            duration_max: 5.5,
            target_min: -1.0,
            target_max: 1.0,
            eval_segments: 20,
            eval_seed: 118_800,
            start_angle: 0.0,
        }
    }

    /// The training stream's distribution: as [`ReferenceConfig::paper`] with targets within ±1.5 rad.
    ///
    /// Training on wider targets than the evaluation's ±1 rad puts the evaluation reference inside the training distribution
    /// rather than at its edge, and visits the large-error situations of big transitions more often (see `docs/reproduction.md`).
    pub fn training() -> Self {
        Self {
            target_min: -1.5,
            target_max: 1.5,
            ..Self::paper()
        }
    }

    /// Draws one segment starting at `start_time` from angle `from`.
    fn draw_segment<R: Rng + ?Sized>(&self, start_time: f64, from: f64, rng: &mut R) -> Segment {
        let duration =
            self.duration_min + (self.duration_max - self.duration_min) * rng.random::<f64>();
        let to = self.target_min + (self.target_max - self.target_min) * rng.random::<f64>();
        Segment {
            start_time,
            duration,
            from,
            to,
            steepness: self.steepness,
        }
    }
}

/// A documented sequence of reference seeds: `first`, `first + 1`, …, `first + count − 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedSequence {
    /// The first seed.
    pub first: u64,
    /// How many seeds (references).
    pub count: usize,
}

impl SeedSequence {
    /// The seeds, in order (a `first + j` past `u64::MAX` wraps; validation refuses such a sequence).
    pub fn seeds(&self) -> impl Iterator<Item = u64> + '_ {
        (0..self.count as u64).map(|j| self.first.wrapping_add(j))
    }

    /// Whether `seed` is one of the sequence's seeds.
    pub fn contains(&self, seed: u64) -> bool {
        seed >= self.first && seed - self.first < self.count as u64
    }

    /// Whether the two sequences share a seed.
    pub fn overlaps(&self, other: &SeedSequence) -> bool {
        self.count > 0
            && other.count > 0
            && self.first < other.first.saturating_add(other.count as u64)
            && other.first < self.first.saturating_add(self.count as u64)
    }
}

/// The held-out evaluation references beside the Figure 2 reference: a tuning set and a test set, each from its own seed sequence.
///
/// Each reference is drawn as the Figure 2 reference is ([`Reference::evaluation`]) with its own seed in place of `eval_seed`.
/// Parameters are chosen by looking at the tuning set only; the test set is what the headline reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSets {
    /// The references every choice of a parameter may look at.
    pub tuning: SeedSequence,
    /// The references the headline figures come from; no choice looks at them.
    pub test: SeedSequence,
}

impl ReferenceSets {
    /// The reproduction's sets: tuning seeds 10 001–10 004 (4 references), test seeds 20 001–20 010 (10 references).
    pub fn paper() -> Self {
        Self {
            tuning: SeedSequence {
                first: 10_001,
                count: 4,
            },
            test: SeedSequence {
                first: 20_001,
                count: 10,
            },
        }
    }
}

/// One of the two held-out sets of [`ReferenceSets`] (the harness's held-out sets of any task).
pub use learning_task::SetName;

impl ReferenceSets {
    /// The seed sequence of `set`.
    pub fn seeds(&self, set: SetName) -> SeedSequence {
        match set {
            SetName::Tuning => self.tuning,
            SetName::Test => self.test,
        }
    }
}

impl Default for ReferenceSets {
    fn default() -> Self {
        Self::paper()
    }
}

/// The reference angle and velocity at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct RefPoint {
    /// Reference angle θ_r, rad.
    pub theta: f64,
    /// Reference velocity ω_r = dθ_r/dt, rad/s.
    pub omega: f64,
}

/// One sigma-shaped sub-trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Time at which the segment starts, s.
    pub start_time: f64,
    /// Duration T, s.
    pub duration: f64,
    /// Angle at the start, rad.
    pub from: f64,
    /// Target angle at the end, rad.
    pub to: f64,
    /// Steepness k of the logistic transition, 1/s.
    pub steepness: f64,
}

fn logistic(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

impl Segment {
    /// Time at which the segment ends, s.
    pub fn end_time(&self) -> f64 {
        self.start_time + self.duration
    }

    /// The reference at time `t` (clamped to the segment).
    pub fn at(&self, t: f64) -> RefPoint {
        let tau = (t - self.start_time).clamp(0.0, self.duration);
        let k = self.steepness;
        let half = 0.5 * self.duration;
        let lo = logistic(-k * half);
        let hi = logistic(k * half);
        let norm = hi - lo;
        let s = logistic(k * (tau - half));
        let delta = self.to - self.from;
        RefPoint {
            theta: self.from + delta * (s - lo) / norm,
            omega: delta * k * s * (1.0 - s) / norm,
        }
    }
}

/// A fixed reference made of a finite number of segments.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    segments: Vec<Segment>,
}

impl Reference {
    /// Generates `config.eval_segments` segments from `config.eval_seed`, starting at `config.start_angle` at time 0.
    ///
    /// The generator is [`BenchRng`] seeded with `seed_from_u64(config.eval_seed)`.
    pub fn evaluation(config: &ReferenceConfig) -> Self {
        Self::evaluation_with_seed(config, config.eval_seed)
    }

    /// As [`Reference::evaluation`], drawn from `seed` instead of `config.eval_seed`: one reference of a [`ReferenceSets`] set.
    pub fn evaluation_with_seed(config: &ReferenceConfig, seed: u64) -> Self {
        let mut rng = BenchRng::seed_from_u64(seed);
        let mut segments = Vec::with_capacity(config.eval_segments);
        let mut t = 0.0;
        let mut from = config.start_angle;
        for _ in 0..config.eval_segments {
            let seg = config.draw_segment(t, from, &mut rng);
            t = seg.end_time();
            from = seg.to;
            segments.push(seg);
        }
        Self { segments }
    }

    /// Builds a reference from explicit segments (they must be chained: each starts where and when the previous ends).
    pub fn from_segments(segments: Vec<Segment>) -> Self {
        Self { segments }
    }

    /// The segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Total duration, s.
    pub fn duration(&self) -> f64 {
        self.segments.last().map_or(0.0, Segment::end_time)
    }

    /// The reference at time `t`; before the start it is the first angle, after the end the last target, both at rest.
    pub fn at(&self, t: f64) -> RefPoint {
        let Some(first) = self.segments.first() else {
            return RefPoint::default();
        };
        if t <= first.start_time {
            return RefPoint {
                theta: first.from,
                omega: 0.0,
            };
        }
        // Segments are sorted by start time: binary search for the last one starting at or before t.
        let idx = self
            .segments
            .partition_point(|s| s.start_time <= t)
            .saturating_sub(1);
        let seg = &self.segments[idx];
        if t >= seg.end_time() {
            return RefPoint {
                theta: seg.to,
                omega: 0.0,
            };
        }
        seg.at(t)
    }

    /// Number of control periods of length `period` the reference spans (whole periods only).
    pub fn steps(&self, period: f64) -> usize {
        (self.duration() / period + 1e-9).floor() as usize
    }
}

/// The endless reference of training: segments are drawn on demand from the run's own generator.
///
/// It serializes with its generator's state, so a checkpointed stream continues with the same segments.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceStream {
    config: ReferenceConfig,
    rng: BenchRng,
    current: Segment,
}

impl ReferenceStream {
    /// A stream starting at `config.start_angle` at time 0, drawn from [`BenchRng`] seeded with `seed`.
    pub fn new(config: &ReferenceConfig, seed: u64) -> Self {
        let mut rng = BenchRng::seed_from_u64(seed);
        let current = config.draw_segment(0.0, config.start_angle, &mut rng);
        Self {
            config: config.clone(),
            rng,
            current,
        }
    }

    /// The distribution the stream draws from.
    pub fn config(&self) -> &ReferenceConfig {
        &self.config
    }

    /// Checks a stream read back from a file for continuing at time `t`: its current segment must be one this
    /// distribution can draw (duration, target, steepness) and must span `t`, so the next query draws at most one segment.
    ///
    /// # Errors
    /// What is inconsistent, with the values found.
    pub fn check_resumable(&self, t: f64) -> Result<(), String> {
        let (c, s) = (&self.config, &self.current);
        // The draws are affine maps of a uniform number in [0, 1): allow their rounding.
        let slack = |hi: f64| 1e-9 * (hi.abs() + 1.0);
        if !(c.duration_min..=c.duration_max + slack(c.duration_max)).contains(&s.duration) {
            return Err(format!(
                "the current segment's duration {} is outside [{}, {}] s",
                num(s.duration),
                num(c.duration_min),
                num(c.duration_max)
            ));
        }
        let targets = c.target_min - slack(c.target_min)..=c.target_max + slack(c.target_max);
        if !targets.contains(&s.to) || !s.from.is_finite() {
            return Err(format!(
                "the current segment moves from {} to {}, outside the targets [{}, {}] rad",
                num(s.from),
                num(s.to),
                num(c.target_min),
                num(c.target_max)
            ));
        }
        if s.steepness != c.steepness {
            return Err(format!(
                "the current segment's steepness {} is not the distribution's {}",
                num(s.steepness),
                num(c.steepness)
            ));
        }
        if !(s.start_time <= t && t < s.end_time()) {
            return Err(format!(
                "the current segment spans [{}, {}) s, which does not contain the run's time {} s",
                num(s.start_time),
                num(s.end_time()),
                num(t)
            ));
        }
        Ok(())
    }

    /// The reference at time `t`; `t` must not decrease from one call to the next.
    pub fn at(&mut self, t: f64) -> RefPoint {
        while t >= self.current.end_time() {
            let next =
                self.config
                    .draw_segment(self.current.end_time(), self.current.to, &mut self.rng);
            self.current = next;
        }
        self.current.at(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_starts_and_ends_exactly() {
        let s = Segment {
            start_time: 1.0,
            duration: 2.0,
            from: 0.3,
            to: -0.7,
            steepness: 20.0,
        };
        assert_eq!(s.at(1.0).theta, 0.3);
        assert!((s.at(3.0).theta - (-0.7)).abs() < 1e-15);
        assert!(s.at(1.0).omega.abs() < 1e-6);
        assert!(s.at(2.0).omega < -1.0);
    }

    #[test]
    fn velocity_is_the_derivative_of_the_angle() {
        let s = Segment {
            start_time: 0.0,
            duration: 3.0,
            from: -0.2,
            to: 0.9,
            steepness: 20.0,
        };
        for i in 1..300 {
            let t = i as f64 * 0.01;
            let h = 1e-6;
            let fd = (s.at(t + h).theta - s.at(t - h).theta) / (2.0 * h);
            assert!(
                (fd - s.at(t).omega).abs() < 1e-5,
                "t = {t}: {fd} vs {}",
                s.at(t).omega
            );
        }
    }

    #[test]
    fn evaluation_reference_is_fixed_continuous_and_in_range() {
        let cfg = ReferenceConfig::paper();
        let a = Reference::evaluation(&cfg);
        let b = Reference::evaluation(&cfg);
        assert_eq!(a, b);
        assert_eq!(a.segments().len(), 20);
        let d = a.duration();
        assert!((40.0..=100.0).contains(&d), "duration {d}");
        let mut prev = a.at(0.0).theta;
        let mut t = 0.0;
        while t < d {
            t += 0.001;
            let p = a.at(t);
            assert!(p.theta.abs() <= 1.0 + 1e-12);
            assert!((p.theta - prev).abs() < 0.05, "jump at {t}");
            prev = p.theta;
        }
    }

    #[test]
    fn stream_is_deterministic_and_chained() {
        let cfg = ReferenceConfig::paper();
        let mut a = ReferenceStream::new(&cfg, 7);
        let mut b = ReferenceStream::new(&cfg, 7);
        let mut prev = a.at(0.0).theta;
        for k in 0..200_000 {
            let t = k as f64 * 0.001;
            let (pa, pb) = (a.at(t), b.at(t));
            assert_eq!(pa, pb);
            assert!((pa.theta - prev).abs() < 0.02, "jump at {t}");
            assert!(pa.theta.abs() <= 1.0 + 1e-12);
            prev = pa.theta;
        }
    }

    #[test]
    fn seed_sequences_list_contain_and_overlap_as_documented() {
        let a = SeedSequence {
            first: 10,
            count: 3,
        };
        assert_eq!(a.seeds().collect::<Vec<_>>(), [10, 11, 12]);
        assert!(a.contains(12) && !a.contains(13) && !a.contains(9));
        let b = SeedSequence {
            first: 12,
            count: 1,
        };
        let c = SeedSequence {
            first: 13,
            count: 5,
        };
        assert!(a.overlaps(&b) && b.overlaps(&a));
        assert!(!a.overlaps(&c) && !c.overlaps(&a));
        assert!(!a.overlaps(&SeedSequence {
            first: 11,
            count: 0
        }));
        let sets = ReferenceSets::paper();
        assert!(!sets.tuning.overlaps(&sets.test));
        assert!(!sets.tuning.contains(118_800) && !sets.test.contains(118_800));
        assert!(sets.test.count >= 8);
    }

    #[test]
    fn set_references_differ_from_each_other_and_from_figure_2() {
        let cfg = ReferenceConfig::paper();
        let fig2 = Reference::evaluation(&cfg);
        assert_eq!(Reference::evaluation_with_seed(&cfg, cfg.eval_seed), fig2);
        let a = Reference::evaluation_with_seed(&cfg, 20_001);
        let b = Reference::evaluation_with_seed(&cfg, 20_002);
        assert_ne!(a, fig2);
        assert_ne!(a, b);
        assert_eq!(a.segments().len(), cfg.eval_segments);
    }
}
