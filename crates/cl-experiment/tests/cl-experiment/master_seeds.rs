//! `--seeds K`: the held-out figures pool the runs of K master seeds, each exactly as a reproduction under that seed alone gives them.

use arm_task::reference::SetName;
use bench_base::ProtocolConfig;
use cl_experiment::held_out::ScoredRun;
use cl_experiment::protocol::Silent;
use cl_experiment::reproduce::{ReproduceSpec, reproduce};

fn tiny(seed: u64, master_seeds: usize) -> ReproduceSpec {
    let mut spec = ReproduceSpec::new(true);
    spec.protocol = ProtocolConfig {
        runs: 2,
        iterations: 400,
        checkpoint_every: 200,
        reward_window: 100,
        seed,
        acceptable_factor: 2.0,
    };
    spec.task.reference.eval_segments = 4;
    spec.task.reference_sets.tuning.count = 2;
    spec.task.reference_sets.test.count = 3;
    spec.master_seeds = master_seeds;
    spec
}

#[test]
fn two_master_seeds_pool_the_runs_of_each_seed_alone() {
    let both = reproduce(&tiny(40, 2), &Silent).unwrap().report;
    assert_eq!(both.master_seeds, [40, 41]);
    let alone = [40, 41].map(|s| reproduce(&tiny(s, 1), &Silent).unwrap().report);
    // The Figure 2 figures are the first master seed's.
    let finals = |r: &cl_experiment::report::Report| -> Vec<f64> {
        r.learners[0].runs.iter().map(|x| x.mse).collect()
    };
    assert_eq!(finals(&both), finals(&alone[0]));
    assert_eq!(both.learners[0].mse_mean, alone[0].learners[0].mse_mean);
    for (l, lr) in both.learners.iter().enumerate() {
        for set in [SetName::Test, SetName::Tuning] {
            let pooled = lr.sets.iter().find(|s| s.set == set).unwrap();
            let mut expected = Vec::new();
            for a in &alone {
                let one = a.learners[l].sets.iter().find(|s| s.set == set).unwrap();
                expected.extend(one.rows.iter().cloned());
            }
            assert_eq!(pooled.rows, expected, "{} {set:?}", lr.name);
            assert_eq!(pooled.rows.len(), 4);
            assert_eq!(
                pooled.rows[3].source,
                ScoredRun {
                    master_seed: 41,
                    run: 1
                }
            );
            assert_eq!(
                pooled.reference_seeds.len(),
                if set == SetName::Test { 3 } else { 2 }
            );
            assert!(pooled.summary.is_some());
        }
    }
    // Each run's set MSEs are those of the run's summary.
    let s = &alone[0].learners[0];
    let test = s.sets.iter().find(|x| x.set == SetName::Test).unwrap();
    assert_eq!(test.rows[1].mse, s.runs[1].scores.test());
}

#[test]
fn zero_master_seeds_is_a_configuration_error() {
    let err = reproduce(&tiny(40, 0), &Silent).unwrap_err().to_string();
    assert!(err.contains("--seeds"), "{err}");
}
