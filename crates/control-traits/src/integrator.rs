//! Fixed-step explicit integrators, generic over the state dimension: the one RK4 step of the workspace's plants.
//!
//! A plant's dynamics is a pure function `f(x) -> ẋ` of its state (its input held over the step); an [`Integrator`]
//! advances any such function by one step `dt`. [`Rk4`] (classical fourth-order Runge–Kutta) is the scheme every
//! sampled plant steps with; [`Heun`] (second order) and [`Euler`] (first order) are there to swap in and to check
//! convergence orders against.

/// One fixed step of an explicit scheme for an autonomous system `ẋ = f(x)` (inputs are held over the step).
pub trait Integrator {
    /// Global order of accuracy: halving `dt` divides the error by about `2^order`.
    fn order(&self) -> u32;

    /// Whether the scheme is the classical fourth-order Runge–Kutta method, `false` unless a scheme says so.
    ///
    /// A plant may then step with a kernel that writes the same scheme out for its own equations
    /// (`plant_dcmotor::Arm::advance_with` does, see its documentation).
    /// Set it only for a scheme whose step equals [`Rk4`]'s up to rounding.
    const CLASSICAL_RK4: bool = false;

    /// Advances `x` by one step `dt`.
    fn step<const N: usize, F>(&self, f: F, x: [f64; N], dt: f64) -> [f64; N]
    where
        F: Fn(&[f64; N]) -> [f64; N];
}

/// `x + h k` componentwise.
#[inline(always)]
fn axpy<const N: usize>(x: &[f64; N], h: f64, k: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| x[i] + h * k[i])
}

/// The classical fourth-order Runge–Kutta scheme.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rk4;

impl Integrator for Rk4 {
    const CLASSICAL_RK4: bool = true;

    fn order(&self) -> u32 {
        4
    }

    #[inline(always)]
    fn step<const N: usize, F>(&self, f: F, x: [f64; N], dt: f64) -> [f64; N]
    where
        F: Fn(&[f64; N]) -> [f64; N],
    {
        let h2 = 0.5 * dt;
        let k1 = f(&x);
        let k2 = f(&axpy(&x, h2, &k1));
        let k3 = f(&axpy(&x, h2, &k2));
        let k4 = f(&axpy(&x, dt, &k3));
        let h6 = dt / 6.0;
        std::array::from_fn(|i| x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]))
    }
}

/// Heun's method (explicit trapezoid), second order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Heun;

impl Integrator for Heun {
    fn order(&self) -> u32 {
        2
    }

    #[inline(always)]
    fn step<const N: usize, F>(&self, f: F, x: [f64; N], dt: f64) -> [f64; N]
    where
        F: Fn(&[f64; N]) -> [f64; N],
    {
        let k1 = f(&x);
        let k2 = f(&axpy(&x, dt, &k1));
        std::array::from_fn(|i| x[i] + 0.5 * dt * (k1[i] + k2[i]))
    }
}

/// The explicit (forward) Euler scheme, first order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Euler;

impl Integrator for Euler {
    fn order(&self) -> u32 {
        1
    }

    #[inline(always)]
    fn step<const N: usize, F>(&self, f: F, x: [f64; N], dt: f64) -> [f64; N]
    where
        F: Fn(&[f64; N]) -> [f64; N],
    {
        axpy(&x, dt, &f(&x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Error at t = 1 of ẋ = -x, x(0) = 1, with `steps` steps.
    fn decay_error<I: Integrator>(integ: &I, steps: u32) -> f64 {
        let dt = 1.0 / f64::from(steps);
        let mut x = [1.0];
        for _ in 0..steps {
            x = integ.step(|x| [-x[0]], x, dt);
        }
        (x[0] - (-1.0f64).exp()).abs()
    }

    fn check_order<I: Integrator>(integ: &I) {
        let ratio = decay_error(integ, 20) / decay_error(integ, 40);
        let expected = 2f64.powi(integ.order() as i32);
        assert!(
            (ratio / expected - 1.0).abs() < 0.15,
            "order {}: ratio {ratio}",
            integ.order()
        );
    }

    #[test]
    fn orders_on_exponential_decay() {
        check_order(&Euler);
        check_order(&Heun);
        check_order(&Rk4);
    }

    #[test]
    fn rk4_is_exact_on_cubics() {
        // ẋ = 3t² written autonomously as (t, x): RK4 integrates polynomials of degree ≤ 3 exactly.
        let y = Rk4.step(|x| [1.0, 3.0 * x[0] * x[0]], [0.0, 0.0], 0.5);
        assert_eq!(y, [0.5, 0.125]);
    }
}
