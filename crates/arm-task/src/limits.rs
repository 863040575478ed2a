//! The upper limits of every count, duration and size that bounds a loop or an allocation, and the range checks that enforce them.
//!
//! Each limit is checked when a configuration or the command line is read, so memory and time of a run are bounded
//! by its configuration, and a value that would fail later (an overflowing step count, a non-finite span) is refused
//! up front with its field, its value and the allowed range. `docs/reliability.md` tabulates them.

pub use bench_base::limits::{
    MAX_ACCEPTABLE_FACTOR, MAX_EVALUATIONS, MAX_ITERATIONS, MAX_REWARD_WINDOWS, MAX_RUNS, compact,
    count_in, in_range, num, positive_at_most,
};

/// Shortest control period, s.
pub const MIN_CONTROL_PERIOD: f64 = 1e-4;
/// Longest control period, s.
pub const MAX_CONTROL_PERIOD: f64 = 10.0;
/// Most integration steps per control period.
pub const MAX_SUBSTEPS: f64 = 1e6;
/// Least voltage limit, V: below it the action voltages of a subnormal limit round to one value (and their labels
/// repeat), which the learner's problem refuses.
pub const MIN_VOLTAGE: f64 = 1e-3;
/// Largest voltage limit, V.
pub const MAX_VOLTAGE: f64 = 1e4;
/// Least steepness of a reference transition, 1/s.
pub const MIN_STEEPNESS: f64 = 1e-3;
/// Largest steepness of a reference transition, 1/s.
pub const MAX_STEEPNESS: f64 = 1e4;
/// Longest reference segment, s.
pub const MAX_SEGMENT_DURATION: f64 = 1e4;
/// Largest magnitude of a target or start angle, rad.
pub const MAX_ANGLE: f64 = 1e3;
/// Most segments of the evaluation reference.
pub const MAX_EVAL_SEGMENTS: usize = 100_000;
/// Most master seeds of one reproduction (`--seeds`) or sweep.
pub const MAX_MASTER_SEEDS: usize = 10_000;
/// Most references of the tuning set and of the test set (`task.reference_sets.*.count`).
pub const MAX_SET_REFERENCES: usize = 1_000;
/// Most control periods of the evaluation reference (`eval_segments × duration_max / control_period`): the evaluation trace's length.
pub const MAX_EVAL_STEPS: f64 = 1e6;
/// Most integration steps of one evaluation (`eval_segments × duration_max / integration_step`): its time.
pub const MAX_EVAL_INTEGRATION_STEPS: f64 = 1e8;
/// Largest magnitude of an integral clamp, rad·s, and of a leak rate, 1/s.
pub const MAX_INTEGRAL_PARAMETER: f64 = 1e6;
/// Most features of one detector.
pub const MAX_FEATURES: u16 = 4096;
/// Largest magnitude of a detector's range end.
pub const MAX_DETECTOR_BOUND: f64 = 1e6;
/// Narrowest detector range (`max − min`).
pub const MIN_DETECTOR_SPAN: f64 = 1e-9;
/// Most worker threads, whatever the machine (`--threads`).
pub const MAX_THREADS: usize = 1024;
/// Most worker threads per available core (`--threads`).
pub const THREADS_PER_CORE: usize = 4;
/// Longest `--name`, bytes.
pub const MAX_NAME_LEN: usize = 64;

/// The most worker threads on this machine: [`THREADS_PER_CORE`] per available core, at most [`MAX_THREADS`].
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    (cores * THREADS_PER_CORE).min(MAX_THREADS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_compact() {
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(-1.7e308), "-1.7e308");
        assert_eq!(num(1e-300), "1e-300");
        assert_eq!(num(0.05), "0.05");
        assert_eq!(num(48.0), "48");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(compact(&format!("{}", 1e308)), "1e308");
        assert_eq!(compact("0.7"), "0.7");
    }

    #[test]
    fn range_checks_refuse_out_of_range_and_non_finite() {
        assert!(in_range("f", 1.0, 0.0, 2.0, "").is_ok());
        for v in [f64::NAN, f64::INFINITY, -0.5, 2.5] {
            assert!(in_range("f", v, 0.0, 2.0, "").is_err(), "{v}");
        }
        assert!(positive_at_most("f", 0.0, 1.0, "").is_err());
        assert!(positive_at_most("f", 1.0, 1.0, "").is_ok());
        assert!(count_in("f", 0, 1, 3).is_err() && count_in("f", 3, 1, 3).is_ok());
        assert!((1..=MAX_THREADS).contains(&max_threads()));
    }
}
