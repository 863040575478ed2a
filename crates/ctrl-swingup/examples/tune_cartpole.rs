//! The tuning grid of `CartPoleSwingUpConfig::default()`: each setting of the pumping acceleration, the centring
//! gains and the LQR's weight on `x`, run for 30 s on Gymnasium's cart-pole from 45 tuning starts (cart at −0.5, 0,
//! 0.5 m; pole at π, ±2.5, ±1.5 rad; pole velocity −3, 0, 3 rad/s), printed with the widest cart excursion, the
//! slowest settling (upright and centred for good) and the starts that never settled. The tests use other starts.
//!
//! `cargo run --release -p ctrl-swingup --example tune_cartpole | sort -t' ' -k14n -k10n`

use std::f64::consts::PI;

use control_traits::{Controller, Plant};
use ctrl_swingup::{CartPoleSwingUp, CartPoleSwingUpConfig};
use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole};

/// The widest excursion (m) and the settling time (s, `None` if never) of one 30 s run.
fn run(
    plant: &SampledCartPole,
    c: &mut CartPoleSwingUp,
    start: CartPoleState,
) -> (f64, Option<f64>) {
    let (mut s, mut settled, mut widest) = (start, None, 0.0f64);
    for k in 0..1500u32 {
        let wrapped = (s.theta + PI).rem_euclid(2.0 * PI) - PI;
        let near =
            wrapped.abs() < 0.05 && s.omega.abs() < 0.1 && s.x.abs() < 0.1 && s.v.abs() < 0.1;
        match (near, settled) {
            (true, None) => settled = Some(f64::from(k) * plant.period()),
            (false, Some(_)) => settled = None,
            _ => {}
        }
        let f = c.act(&s).unwrap_or_else(|e| match e {});
        plant.step(&mut s, f).expect("finite forces and states");
        widest = widest.max(s.x.abs());
    }
    (widest, settled)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = SampledCartPole::standard(CartPoleParams::gymnasium())?;
    let mut starts = Vec::new();
    for x in [-0.5, 0.0, 0.5] {
        for theta in [PI, 2.5, -2.5, 1.5, -1.5] {
            for omega in [-3.0, 0.0, 3.0] {
                starts.push(CartPoleState::new(x, 0.0, theta, omega));
            }
        }
    }
    for pump in [4.0, 6.0, 8.0] {
        for kx in [1.0, 2.0, 4.0] {
            for kv in [1.0, 2.0, 4.0] {
                for q0 in [1.0, 5.0] {
                    let config = CartPoleSwingUpConfig {
                        pump_acceleration: pump,
                        centring_position: kx,
                        centring_velocity: kv,
                        q: [q0, 1.0, 10.0, 1.0],
                        ..CartPoleSwingUpConfig::default()
                    };
                    let mut c = CartPoleSwingUp::new(&plant, config)?;
                    let (mut widest, mut slowest, mut fails) = (0.0f64, 0.0f64, 0);
                    for start in &starts {
                        let (w, settled) = run(&plant, &mut c, *start);
                        widest = widest.max(w);
                        match settled {
                            Some(t) => slowest = slowest.max(t),
                            None => fails += 1,
                        }
                    }
                    println!(
                        "pump {pump} kx {kx} kv {kv} q0 {q0}: widest {widest:.2} slowest {slowest:.2} fails {fails}"
                    );
                }
            }
        }
    }
    Ok(())
}
