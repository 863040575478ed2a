//! Swings Gymnasium's cart-pole up from rest hanging and prints the trajectory every 0.1 s
//! (`t x ẋ cos θ F mode`), for a look at the controller's phases, then when it settled and how far the cart went.

use control_traits::{Controller, Plant};
use ctrl_swingup::{CartPoleSwingUp, CartPoleSwingUpConfig};
use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = SampledCartPole::standard(CartPoleParams::gymnasium())?;
    let mut controller = CartPoleSwingUp::new(&plant, CartPoleSwingUpConfig::default())?;
    println!("gain {}", controller.lqr().gain());
    println!(
        "closed-loop spectral radius {}",
        controller.closed_loop_radius()
    );
    let mut s = CartPoleState::hanging();
    let (mut settled, mut widest) = (None, 0.0f64);
    for k in 0..1500 {
        let wrapped = (s.theta + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        let near =
            wrapped.abs() < 0.05 && s.omega.abs() < 0.1 && s.x.abs() < 0.1 && s.v.abs() < 0.1;
        match (near, settled) {
            (true, None) => settled = Some(f64::from(k) * plant.period()),
            (false, Some(_)) => settled = None,
            _ => {}
        }
        widest = widest.max(s.x.abs());
        let f = controller.act(&s)?;
        if k % 5 == 0 {
            let mode = if controller.balancing(&s) {
                "balance"
            } else {
                "swing"
            };
            let t = f64::from(k) * plant.period();
            println!(
                "{t:.2} {:+.4} {:+.4} {:+.4} {:+.3} {mode}",
                s.x,
                s.v,
                s.theta.cos(),
                f
            );
        }
        plant.step(&mut s, f)?;
    }
    println!(
        "upright and centred for good from {settled:?} s; the cart went at most {widest:.3} m from the origin"
    );
    Ok(())
}
