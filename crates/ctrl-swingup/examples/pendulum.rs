//! Swings the Gymnasium rod up from rest and prints the trajectory, one line per control period
//! (`t θ θ̇ u mode`), for a look at the controller's phases.

use control_traits::{Controller, Plant};
use ctrl_swingup::{PendulumSwingUp, PendulumSwingUpConfig};
use plant_pendulum::{PendulumParams, PendulumState, SampledPendulum, wrap_angle};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = SampledPendulum::standard(PendulumParams::gymnasium())?;
    let mut controller = PendulumSwingUp::new(&plant, PendulumSwingUpConfig::default())?;
    println!("gain {}", controller.lqr().gain());
    println!(
        "closed-loop spectral radius {}",
        controller.closed_loop_radius()
    );
    let mut s = PendulumState::hanging();
    for k in 0..300 {
        let u = controller.act(&s)?;
        let mode = if controller.balancing(&s) {
            "balance"
        } else {
            "swing"
        };
        println!(
            "{:.2} {:+.4} {:+.4} {:+.3} {mode}",
            f64::from(k) * plant.period(),
            wrap_angle(s.theta),
            s.omega,
            u
        );
        plant.step(&mut s, u)?;
    }
    Ok(())
}
