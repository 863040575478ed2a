//! The two-link task's fixed controllers on the tuning cases, and computed torque at other gains.
//!
//! `cargo run --release -p task-twolink --example twolink [quick]`

use std::time::Instant;

use ctrl_computed_torque::{ComputedTorque, Gains};
use learning_task::SetName;
use task_twolink::{Fixed, TwoLinkController, TwoLinkTask};

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let quick = std::env::args().nth(1).as_deref() == Some("quick");
    let task = if quick {
        TwoLinkTask::quick()?
    } else {
        TwoLinkTask::standard()?
    };
    let start = Instant::now();
    let tuned = task.tuned()?;
    println!(
        "tuning took {:.1} s, {} periods; K_u {:.2} and {:.2} N·m/rad, T_u {:.3} and {:.3} s",
        start.elapsed().as_secs_f64(),
        tuned.plant_steps,
        tuned.ultimate[0].ku,
        tuned.ultimate[1].ku,
        tuned.ultimate[0].tu,
        tuned.ultimate[1].tu
    );
    println!("ZN gains {:?}\ntuned gains {:?}", tuned.zn, tuned.tuned);
    for fixed in Fixed::ALL {
        let mse = task.fixed_mse(fixed, SetName::Tuning)?;
        let each: Vec<String> = mse.iter().map(|m| format!("{m:.2e}")).collect();
        println!(
            "{:<16} mean {:.3e} rad² [{}]",
            fixed.name(),
            mean(&mse),
            each.join(", ")
        );
    }
    for omega in [5.0, 10.0, 20.0, 40.0] {
        let gains = Gains::critically_damped([omega; 2])?;
        let mse = task.set_mse(SetName::Tuning, |_| {
            Ok(TwoLinkController::Ctc(ComputedTorque::new(
                *task.plant().arm(),
                gains,
            )))
        })?;
        println!(
            "computed torque at ω = {omega:>4}: mean {:.3e} rad²",
            mean(&mse)
        );
    }
    Ok(())
}
