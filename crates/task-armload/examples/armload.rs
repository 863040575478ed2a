//! The variable-load arm's fixed controllers on the tuning cases: each case's loads, each controller's MSE, and
//! the receding-horizon bound at 1 to 5 stages.
//!
//! `cargo run --release -p task-armload --example armload [quick]`

use std::time::Instant;

use learning_task::{Case, LearningTask, SetName};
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
    for stages in 1..=5 {
        let start = Instant::now();
        let (mut mse, mut periods) = (Vec::new(), 0);
        for i in 0..task.cases(SetName::Tuning) {
            let case = Case::Held(SetName::Tuning, i);
            let mut rhc = task.rhc(case, stages)?;
            mse.push(task.evaluate_case(case, &mut rhc)?.mse);
            periods += rhc.simulated_periods();
        }
        println!(
            "rhc with {stages} stages: mean MSE {:.3e} rad², {periods} model periods ({:.1} s)",
            mse.iter().sum::<f64>() / mse.len() as f64,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
