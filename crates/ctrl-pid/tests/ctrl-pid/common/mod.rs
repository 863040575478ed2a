//! Plants with analytically known ultimate points, simulated for the tuner tests.

#![allow(dead_code)]

use ctrl_pid::ExperimentTrace;

/// `y = x3` of the cascade `x1' = u + load − x1`, `x2' = x1 − x2`, `x3' = x2 − x3`: `G(s) = 1/(s+1)³`.
///
/// The controller acts continuously (it is evaluated at every RK4 stage), so the loop is the continuous one,
/// with ultimate gain 8 and ultimate frequency √3: the phase `−3 atan ω` reaches `−π` at `ω = √3`, where
/// `|G| = (1 + 3)^{−3/2} = 1/8`.
/// `h` is the RK4 step; the output is recorded every `record_every` steps.
pub fn third_order_lag<C: FnMut(f64) -> f64>(
    mut control: C,
    load: f64,
    h: f64,
    record_every: usize,
    samples: usize,
) -> (Vec<f64>, Vec<f64>) {
    let f = |x: [f64; 3], u: f64| [u + load - x[0], x[0] - x[1], x[1] - x[2]];
    let mut x = [0.0f64; 3];
    let (mut out, mut controls) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
    for _ in 0..samples {
        out.push(x[2]);
        controls.push(control(x[2]));
        for _ in 0..record_every {
            let add = |x: [f64; 3], k: [f64; 3], s: f64| {
                [x[0] + s * k[0], x[1] + s * k[1], x[2] + s * k[2]]
            };
            let k1 = f(x, control(x[2]));
            let x2 = add(x, k1, h / 2.0);
            let k2 = f(x2, control(x2[2]));
            let x3 = add(x, k2, h / 2.0);
            let k3 = f(x3, control(x3[2]));
            let x4 = add(x, k3, h);
            let k4 = f(x4, control(x4[2]));
            for i in 0..3 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    (out, controls)
}

/// P control of `1/(s+1)³` with a load of 0.5 at the plant input and a set-point step to 1:
/// the output oscillates about `(K + 0.5) / (K + 1)`, not about zero. Sampled every 0.1 s for 150 s.
pub fn third_order_p_experiment(k: f64, limits: Option<(f64, f64)>) -> ExperimentTrace {
    let clip = |u: f64| limits.map_or(u, |(lo, hi)| u.clamp(lo, hi));
    let (y, u) = third_order_lag(|y| clip(k * (1.0 - y)), 0.5, 0.01, 10, 1500);
    let trace = ExperimentTrace::new(0.1, y);
    match limits {
        Some(l) => trace.with_control(&u, l),
        None => trace,
    }
}

/// The sampled integrating plant `y(k+1) = y(k) + c (u(k−1) + load)` (an integrator with one sample of
/// transport delay), sampled every `dt`.
pub struct DelayedIntegrator {
    pub c: f64,
    pub load: f64,
    pub dt: f64,
}

impl DelayedIntegrator {
    /// Runs `samples` steps with the control law `control(y)`, from `y = 0`.
    pub fn run<C: FnMut(f64) -> f64>(
        &self,
        mut control: C,
        samples: usize,
    ) -> (Vec<f64>, Vec<f64>) {
        let (mut y, mut u_prev) = (0.0, 0.0);
        let (mut out, mut controls) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
        for _ in 0..samples {
            out.push(y);
            let u = control(y);
            controls.push(u);
            y += self.c * (u_prev + self.load);
            u_prev = u;
        }
        (out, controls)
    }
}
