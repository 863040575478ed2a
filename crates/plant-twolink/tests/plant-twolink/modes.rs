//! Small oscillations about the hanging configuration: the two normal modes of `det(K − ω² M) = 0` in closed form,
//! and the arm released in each mode's shape oscillates at that mode's period.

use control_traits::Plant;
use plant_twolink::{SampledTwoLink, TwoLinkParams, TwoLinkState};

#[test]
fn normal_modes_have_the_closed_form_periods() {
    let params = TwoLinkParams::standard().conservative();
    let plant = SampledTwoLink::new(params, 1e-3, 1).unwrap();
    let arm = plant.arm();
    let hanging = [-std::f64::consts::FRAC_PI_2, 0.0];
    let [a, b] = params.links;
    let g = params.gravity;
    // The stiffness ∂g/∂q at the hanging configuration.
    let k22 = b.mass * b.com_distance * g;
    let k = [
        [(a.mass * a.com_distance + b.mass * a.length) * g + k22, k22],
        [k22, k22],
    ];
    let m = arm.mass_matrix(hanging);
    // det(K − λ M) = 0: a λ² + b λ + c = 0 with λ = ω².
    let qa = m[0][0] * m[1][1] - m[0][1] * m[0][1];
    let qb = -(k[0][0] * m[1][1] + k[1][1] * m[0][0] - 2.0 * k[0][1] * m[0][1]);
    let qc = k[0][0] * k[1][1] - k[0][1] * k[0][1];
    let root = (qb * qb - 4.0 * qa * qc).sqrt();
    for lambda in [(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)] {
        let period = 2.0 * std::f64::consts::PI / lambda.sqrt();
        // The mode's shape v solves (K − λ M) v = 0.
        let shape = [k[0][1] - lambda * m[0][1], -(k[0][0] - lambda * m[0][0])];
        let norm = shape[0].hypot(shape[1]);
        let eps = 1e-5 / norm;
        let mut s =
            TwoLinkState::at_rest([hanging[0] + eps * shape[0], hanging[1] + eps * shape[1]]);
        // Both joints move in phase with the mode: time the upward crossings of q₁'s rest angle.
        let mut crossings = Vec::new();
        let mut t = 0.0;
        while crossings.len() < 3 {
            let before = s.q[0] - hanging[0];
            plant.step(&mut s, [0.0, 0.0]).unwrap();
            let after = s.q[0] - hanging[0];
            if before.signum() != after.signum() {
                crossings.push(t + 1e-3 * before / (before - after));
            }
            t += 1e-3;
        }
        let measured = crossings[2] - crossings[0];
        assert!(
            (measured / period - 1.0).abs() < 1e-5,
            "mode λ = {lambda}: {measured} s vs {period} s"
        );
    }
}
