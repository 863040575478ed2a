//! The variable-load arm's fixed controllers on the tuning cases: each case's loads and each controller's MSE.
//!
//! `cargo run --release -p task-armload --example armload [quick]`

use std::time::Instant;

use learning_task::SetName;
use task_armload::{ArmLoadTask, Fixed};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let quick = std::env::args().nth(1).as_deref() == Some("quick");
    let task = if quick {
        ArmLoadTask::quick()?
    } else {
        ArmLoadTask::standard()?
    };
    for (i, c) in task.set(SetName::Tuning).iter().enumerate() {
        let l = c.load;
        println!(
            "tuning case {i}: {:.1} kg, then {:.1} kg from period {}",
            l.before, l.after, l.at
        );
    }
    let start = Instant::now();
    let tuned = task.tuned()?;
    println!(
        "tuning took {:.1} s; the range search simulated {} periods",
        start.elapsed().as_secs_f64(),
        tuned.range_plant_steps
    );
    for fixed in Fixed::ALL {
        let start = Instant::now();
        let mse = task.fixed_mse(fixed, SetName::Tuning)?;
        let mean = mse.iter().sum::<f64>() / mse.len() as f64;
        let each: Vec<String> = mse.iter().map(|m| format!("{m:.2e}")).collect();
        println!(
            "{:<12} mean MSE {mean:.3e} rad² [{}] ({:.1} s)",
            fixed.name(),
            each.join(", "),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
