//! The bootstrap is a pure function of its seed, its number of resamples and its input.

use eval_stats::{Bootstrap, Scores, Statistic};

fn scores() -> Scores {
    Scores::from_runs(&[
        [0.61, 1.30, 0.92, 2.10],
        [0.75, 0.98, 1.05, 1.60],
        [0.58, 1.12, 0.88, 2.70],
        [0.83, 1.41, 1.20, 1.95],
        [0.66, 0.93, 0.79, 3.05],
    ])
    .expect("a valid matrix")
}

#[test]
fn the_same_seed_gives_the_same_bits_and_another_seed_other_intervals() {
    let a = Bootstrap::new(5).summary(&scores());
    let b = Bootstrap::new(5).summary(&scores());
    let c = Bootstrap::new(6).summary(&scores());
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    assert_eq!(a.iqm.point, c.iqm.point);
    assert_ne!(a.iqm.interval, c.iqm.interval);
}

#[test]
fn one_call_or_many_give_the_same_estimates() {
    let bootstrap = Bootstrap::new(11);
    let summary = bootstrap.summary(&scores());
    let each = |s| bootstrap.estimate(&scores(), s).expect("valid");
    assert_eq!(summary.iqm, each(Statistic::Iqm));
    assert_eq!(summary.mean, each(Statistic::Mean));
    assert_eq!(summary.median, each(Statistic::Median));
    assert_eq!(
        summary.probability_of_improvement,
        each(Statistic::ProbabilityOfImprovement)
    );
    // A curve of one checkpoint is that checkpoint's estimate.
    let curve = bootstrap.curve(&[scores()], Statistic::Iqm).expect("valid");
    assert_eq!(curve.points, [summary.iqm]);
}

#[test]
fn intervals_are_stable_across_versions_and_platforms() {
    // ChaCha8 streams and the index draw are fixed by the crate's documentation: these bits must not move.
    let e = Bootstrap::new(2026).summary(&scores());
    let bits = |x: f64| format!("{x:?}");
    assert_eq!(
        [
            e.iqm.interval.lower,
            e.iqm.interval.upper,
            e.probability_of_improvement.interval.lower
        ]
        .map(bits),
        ["0.9610000000000001", "1.160025", "0.35"]
    );
}

#[test]
fn ties_at_one_count_one_half_towards_the_probability_of_improvement() {
    let scores = Scores::from_runs(&[[0.5, 1.0], [1.0, 2.0]]).expect("valid");
    let p = Bootstrap::new(0)
        .estimate(&scores, Statistic::ProbabilityOfImprovement)
        .expect("valid");
    assert_eq!(p.point, (1.0 + 0.5 + 0.5) / 4.0);
    let strict = Bootstrap::new(0)
        .estimate(&scores, Statistic::FractionBelow(1.0))
        .expect("valid");
    assert_eq!(strict.point, 0.25);
}
