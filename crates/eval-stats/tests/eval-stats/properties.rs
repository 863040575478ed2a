//! Properties every score matrix must satisfy, checked on random matrices.

use eval_stats::{Bootstrap, Scores, Statistic};
use proptest::prelude::*;

const AGGREGATES: [Statistic; 4] = [
    Statistic::Mean,
    Statistic::Median,
    Statistic::MedianOfReferenceMeans,
    Statistic::Iqm,
];

/// Runs × references matrices of 1–6 runs and 1–5 references, scores in [0.01, 10].
fn matrices() -> impl Strategy<Value = Vec<Vec<f64>>> {
    (1usize..=6, 1usize..=5).prop_flat_map(|(runs, references)| {
        prop::collection::vec(prop::collection::vec(0.01f64..10.0, references), runs)
    })
}

fn bootstrap(seed: u64) -> Bootstrap {
    Bootstrap::new(seed).with_resamples(300).expect("300 > 0")
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

proptest! {
    #[test]
    fn a_constant_matrix_aggregates_to_the_constant(
        c in -5.0f64..5.0, runs in 1usize..6, references in 1usize..5, seed: u64,
    ) {
        let scores = Scores::from_runs(&vec![vec![c; references]; runs]).unwrap();
        for e in bootstrap(seed).estimates(&scores, &AGGREGATES).unwrap() {
            prop_assert!(close(e.point, c) && close(e.interval.lower, c) && close(e.interval.upper, c), "{e:?}");
        }
    }

    #[test]
    fn estimates_lie_within_the_scores(rows in matrices(), seed: u64) {
        let scores = Scores::from_runs(&rows).unwrap();
        let all: Vec<f64> = rows.iter().flatten().copied().collect();
        let min = all.iter().copied().fold(f64::INFINITY, f64::min);
        let max = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let inside = |x: f64| min - 1e-12 <= x && x <= max + 1e-12;
        for e in bootstrap(seed).estimates(&scores, &AGGREGATES).unwrap() {
            prop_assert!(e.interval.lower <= e.interval.upper, "{e:?}");
            prop_assert!(inside(e.point) && inside(e.interval.lower) && inside(e.interval.upper), "{e:?}");
        }
        let worst = scores.worst();
        prop_assert_eq!(worst.value, max);
        prop_assert_eq!(rows[worst.cell.run][worst.cell.reference], max);
    }

    #[test]
    fn the_mean_interval_contains_the_mean(rows in matrices(), seed: u64) {
        let scores = Scores::from_runs(&rows).unwrap();
        let e = bootstrap(seed).estimate(&scores, Statistic::Mean).unwrap();
        prop_assert!(e.interval.lower <= e.point + 1e-12 && e.point <= e.interval.upper + 1e-12, "{e:?}");
    }

    #[test]
    fn point_estimates_ignore_the_order_of_runs(rows in matrices(), shift in 0usize..6) {
        // Rotate the runs of each reference by a different amount.
        let runs = rows.len();
        let permuted: Vec<Vec<f64>> = (0..runs)
            .map(|i| (0..rows[0].len()).map(|j| rows[(i + shift + j) % runs][j]).collect())
            .collect();
        let a = Scores::from_runs(&rows).unwrap();
        let b = Scores::from_runs(&permuted).unwrap();
        let bootstrap = bootstrap(0);
        let statistics = [AGGREGATES.as_slice(), &[Statistic::ProbabilityOfImprovement]].concat();
        for (x, y) in bootstrap.estimates(&a, &statistics).unwrap().iter().zip(bootstrap.estimates(&b, &statistics).unwrap()) {
            prop_assert!(close(x.point, y.point), "{x:?} vs {y:?}");
        }
        prop_assert_eq!(a.worst().value, b.worst().value);
    }

    #[test]
    fn the_profile_and_its_band_rise_with_tau(rows in matrices(), seed: u64) {
        let scores = Scores::from_runs(&rows).unwrap();
        let taus = eval_stats::log_grid(0.01, 10.0, 17).unwrap();
        let profile = bootstrap(seed).profile(&scores, &taus).unwrap();
        for pair in profile.fractions.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            prop_assert!(a.point <= b.point, "{a:?} then {b:?}");
            prop_assert!(a.interval.lower <= b.interval.lower && a.interval.upper <= b.interval.upper, "{a:?} then {b:?}");
        }
        prop_assert!(profile.fractions.iter().all(|e| (0.0..=1.0).contains(&e.interval.lower) && e.interval.upper <= 1.0));
        prop_assert_eq!(profile.fractions.last().unwrap().point, 1.0);
    }

    #[test]
    fn master_seeds_pool_into_the_runs_of_each_reference(rows in matrices(), split in 1usize..4, seed: u64) {
        // The same runs given as `split` master seeds give the same bits as given as one.
        let per_seed = rows.len();
        let seeds: Vec<Vec<Vec<f64>>> = (0..split)
            .map(|s| rows.iter().map(|r| r.iter().map(|x| x + s as f64).collect()).collect())
            .collect();
        let flat: Vec<Vec<f64>> = seeds.iter().flatten().cloned().collect();
        let a = Scores::from_seeds(&seeds).unwrap();
        let b = Scores::from_runs(&flat).unwrap();
        prop_assert_eq!((a.runs(), a.seeds(), a.runs_per_seed()), (per_seed * split, split, per_seed));
        let bootstrap = bootstrap(seed);
        prop_assert_eq!(bootstrap.estimates(&a, &AGGREGATES).unwrap(), bootstrap.estimates(&b, &AGGREGATES).unwrap());
        let worst = a.worst();
        prop_assert_eq!(worst.cell.seed, split - 1);
        prop_assert_eq!(seeds[worst.cell.seed][worst.cell.run][worst.cell.reference], worst.value);
    }

    #[test]
    fn ratios_to_the_scores_of_a_reference_divide_it(rows in matrices(), scale in 0.1f64..10.0) {
        let scores = Scores::from_runs(&rows).unwrap();
        let baseline = vec![scale; rows[0].len()];
        let ratios = scores.ratios_to(&baseline).unwrap();
        for j in 0..rows[0].len() {
            let (r, s) = (ratios.reference(j).unwrap(), scores.reference(j).unwrap());
            prop_assert!(r.iter().zip(s).all(|(r, s)| *r == s / scale));
        }
    }
}
