//! Properties: the gain conversion round-trips, and the trace analysis recovers period and growth of
//! sampled exponentially growing or decaying sinusoids about any level, at any phase.

use ctrl_pid::{
    AnalysisOptions, ExperimentTrace, ParallelGains, PidGains, Response, analyze_oscillation,
};
use proptest::prelude::*;

proptest! {
    #[test]
    fn ideal_parallel_round_trip(kp in -100.0f64..100.0, ti in 0.01f64..100.0, td in 0.0f64..10.0) {
        prop_assume!(kp.abs() > 1e-6);
        let g = PidGains::new(kp, ti, td).unwrap();
        let back = PidGains::try_from(ParallelGains::from(g)).unwrap();
        prop_assert!((back.kp - kp).abs() <= 1e-12 * kp.abs());
        prop_assert!((back.ti - ti).abs() <= 1e-9 * ti);
        prop_assert!((back.td - td).abs() <= 1e-9 * td.max(1.0));
    }

    #[test]
    fn sampled_sinusoid(
        period in 0.35f64..3.0,
        sigma_t in -0.3f64..0.3,
        offset in -10.0f64..10.0,
        phase in 0.0f64..std::f64::consts::TAU,
        amplitude in 0.01f64..100.0,
    ) {
        // 50 ms samples, 7 to 60 per period, 40 periods.
        let dt = 0.05;
        let n = (40.0 * period / dt) as usize;
        let w = std::f64::consts::TAU / period;
        let sigma = sigma_t / period;
        let y = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                offset + amplitude * (sigma * (t - 20.0 * period)).exp() * (w * t + phase).sin()
            })
            .collect();
        let trace = ExperimentTrace::new(dt, y);
        let options = AnalysisOptions::default();
        match analyze_oscillation(&trace, &options, 1.0).unwrap() {
            Response::Oscillating(o) => {
                prop_assert!((o.period / period - 1.0).abs() < 5e-3, "period {} vs {period}", o.period);
                prop_assert!((o.log_growth() - sigma_t).abs() < 0.02, "σT {} vs {sigma_t}", o.log_growth());
            }
            other => prop_assert!(false, "{other:?}"),
        }
    }
}
