//! Tests of the search against problems with known answers and against the exhaustive search.

use std::convert::Infallible;

use super::*;

/// x ← a x + b u.
struct Linear {
    a: f64,
    b: f64,
}

impl Plant for Linear {
    type State = f64;
    type Input = f64;
    type Error = Infallible;
    fn step(&self, x: &mut f64, u: f64) -> Result<(), Infallible> {
        *x = self.a * *x + self.b * u;
        Ok(())
    }
}

/// An integrator that fails when |x| would exceed `limit`.
struct Fenced {
    limit: f64,
}

#[derive(Debug, thiserror::Error)]
#[error("out of the fence")]
struct OutOfFence;

impl Plant for Fenced {
    type State = f64;
    type Input = f64;
    type Error = OutOfFence;
    fn step(&self, x: &mut f64, u: f64) -> Result<(), OutOfFence> {
        if (*x + u).abs() > self.limit {
            return Err(OutOfFence);
        }
        *x += u;
        Ok(())
    }
}

/// A damped pendulum under gravity, (θ, ω), one explicit Euler step of 10 ms per period: nonlinear, with many near-ties.
#[derive(Clone, Debug)]
struct Pendulum;

impl Plant for Pendulum {
    type State = (f64, f64);
    type Input = f64;
    type Error = Infallible;
    fn step(&self, s: &mut (f64, f64), u: f64) -> Result<(), Infallible> {
        let dt = 0.01;
        let alpha = u - 9.81 * s.0.cos() - 0.5 * s.1;
        s.0 += dt * s.1;
        s.1 += dt * alpha;
        Ok(())
    }
}

fn seventeen() -> Vec<f64> {
    (0..17).map(|i| -48.0 + 6.0 * i as f64).collect()
}

#[test]
fn one_stage_picks_the_action_nearest_the_analytic_optimum() {
    // One period of x ← a x + b u with cost (x − r)²: the optimum is the action nearest (r − a x) / b.
    let plant = Linear { a: 0.9, b: 0.5 };
    let actions = seventeen();
    let rhc = RecedingHorizon::new(plant, actions.clone(), Horizon { stages: 1, hold: 1 }).unwrap();
    let r = 1.0;
    for i in 0..200 {
        let x = -20.0 + 0.2 * i as f64 + 0.013;
        let plan = rhc.plan(&x, |_, y| (y - r).powi(2)).unwrap();
        let ideal = (r - 0.9 * x) / 0.5;
        let nearest = (0..actions.len())
            .min_by(|&p, &q| {
                (actions[p] - ideal)
                    .abs()
                    .total_cmp(&(actions[q] - ideal).abs())
            })
            .unwrap();
        assert_eq!(plan.action, nearest, "x = {x}");
        assert!(plan.leaves >= 1 && plan.leaves <= 17);
    }
}

#[test]
fn two_stages_find_the_unique_zero_cost_sequence_of_a_double_integrator() {
    // (p, v) ← (p + v + u, v + u): from rest at 0, +1 then −1 reaches p = 1 at rest, J = 0, and no other sequence does.
    struct DoubleIntegrator;
    impl Plant for DoubleIntegrator {
        type State = (f64, f64);
        type Input = f64;
        type Error = Infallible;
        fn step(&self, s: &mut (f64, f64), u: f64) -> Result<(), Infallible> {
            s.1 += u;
            s.0 += s.1;
            Ok(())
        }
    }
    let cost = |_: usize, s: &(f64, f64)| (s.0 - 1.0).powi(2);
    for search in [Search::BranchAndBound, Search::Exhaustive] {
        let rhc = RecedingHorizon::new(
            DoubleIntegrator,
            vec![-1.0, 0.0, 1.0],
            Horizon { stages: 2, hold: 1 },
        )
        .unwrap()
        .with_search(search);
        let plan = rhc.plan(&(0.0, 0.0), cost).unwrap();
        assert_eq!((plan.action, plan.cost), (2, 0.0), "{search:?}");
    }
}

#[test]
fn branch_and_bound_returns_the_exhaustive_action_with_fewer_simulations() {
    let horizon = Horizon { stages: 3, hold: 2 };
    let bnb = RecedingHorizon::new(Pendulum, seventeen(), horizon).unwrap();
    let all = bnb.clone().with_search(Search::Exhaustive);
    let (mut simulated_bnb, mut simulated_all) = (0, 0);
    for i in 0..60 {
        let state = (-1.5 + 0.05 * i as f64, 2.0 * (i as f64 * 0.7).sin());
        let target = 0.3 * (i as f64 * 1.3).cos();
        let cost = |_: usize, s: &(f64, f64)| (s.0 - target).powi(2);
        let a = bnb.plan(&state, cost).unwrap();
        let b = all.plan(&state, cost).unwrap();
        assert_eq!((a.action, a.cost), (b.action, b.cost), "state {state:?}");
        assert_eq!(b.leaves, 17u64.pow(3));
        assert_eq!(b.simulated_periods, 2 * (17 + 17 * 17 + 17 * 17 * 17));
        simulated_bnb += a.simulated_periods;
        simulated_all += b.simulated_periods;
    }
    assert!(
        simulated_bnb < simulated_all,
        "{simulated_bnb} vs {simulated_all}"
    );
}

#[test]
fn ties_go_to_the_lowest_action_in_both_searches() {
    // A cost that ignores the state: every sequence ties at 0.
    for search in [Search::BranchAndBound, Search::Exhaustive] {
        let rhc = RecedingHorizon::new(Pendulum, seventeen(), Horizon { stages: 2, hold: 3 })
            .unwrap()
            .with_search(search);
        let plan = rhc.plan(&(0.0, 0.0), |_, _| 0.0).unwrap();
        assert_eq!((plan.action, plan.cost), (0, 0.0));
    }
}

#[test]
fn the_stage_cost_sees_every_period_ahead_in_order() {
    let rhc = RecedingHorizon::new(
        Linear { a: 1.0, b: 1.0 },
        vec![1.0],
        Horizon { stages: 3, hold: 2 },
    )
    .unwrap();
    let mut seen = Vec::new();
    let plan = rhc
        .plan(&0.0, |j, x| {
            seen.push((j, *x));
            0.0
        })
        .unwrap();
    let expected: Vec<(usize, f64)> = (1..=6).map(|j| (j, j as f64)).collect();
    assert_eq!(seen, expected);
    assert_eq!(plan.simulated_periods, 6);
}

#[test]
fn sequences_on_which_the_model_fails_are_infeasible_not_fatal() {
    let actions = vec![-1.0, 0.0, 1.0, 2.0];
    let rhc = RecedingHorizon::new(
        Fenced { limit: 1.5 },
        actions.clone(),
        Horizon { stages: 1, hold: 1 },
    )
    .unwrap();
    // The target 10 is out of the fence: +2 would be best but fails, so +1 (index 2) is chosen.
    let plan = rhc.plan(&0.0, |_, x| (x - 10.0).powi(2)).unwrap();
    assert_eq!(plan.action, 2);
    // Every action leaves a fence of ±0.5.
    let rhc = RecedingHorizon::new(
        Fenced { limit: 0.5 },
        vec![1.0, 2.0],
        Horizon { stages: 1, hold: 1 },
    )
    .unwrap();
    assert_eq!(
        rhc.plan(&0.0, |_, _| 0.0),
        Err(RhcError::NoFeasibleSequence)
    );
}

#[test]
fn a_negative_or_nan_stage_cost_is_an_error_naming_how_far_ahead() {
    let rhc = RecedingHorizon::new(Pendulum, seventeen(), Horizon { stages: 2, hold: 2 }).unwrap();
    let err = rhc
        .plan(&(0.0, 0.0), |j, _| if j == 3 { -1.0 } else { 0.0 })
        .unwrap_err();
    assert_eq!(
        err,
        RhcError::BadCost {
            periods_ahead: 3,
            value: -1.0
        }
    );
    let err = rhc.plan(&(0.0, 0.0), |_, _| f64::NAN).unwrap_err();
    assert!(
        matches!(
            err,
            RhcError::BadCost {
                periods_ahead: 1,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn bad_shapes_are_named() {
    let h = Horizon { stages: 2, hold: 1 };
    let field = |e: RhcError| match e {
        RhcError::OutOfRange { field, .. } => field,
        other => panic!("{other}"),
    };
    assert_eq!(
        field(RecedingHorizon::new(Pendulum, vec![], h).unwrap_err()),
        "actions"
    );
    let zero_stages = Horizon { stages: 0, hold: 1 };
    assert_eq!(
        field(RecedingHorizon::new(Pendulum, seventeen(), zero_stages).unwrap_err()),
        "horizon.stages"
    );
    let zero_hold = Horizon { stages: 1, hold: 0 };
    assert_eq!(
        field(RecedingHorizon::new(Pendulum, seventeen(), zero_hold).unwrap_err()),
        "horizon.hold"
    );
    // 17^6 = 24 137 569 > 2^24.
    let too_deep = Horizon { stages: 6, hold: 1 };
    assert_eq!(
        field(RecedingHorizon::new(Pendulum, seventeen(), too_deep).unwrap_err()),
        "horizon.stages"
    );
    assert!(RecedingHorizon::new(Pendulum, seventeen(), Horizon { stages: 5, hold: 1 }).is_ok());
}
