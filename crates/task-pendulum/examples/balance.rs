//! Trains the CL learner on the pendulum through the one training loop and compares its greedy policy with the PD
//! law and with no torque on the task's test starts.
//!
//! Run it with `cargo run --release -p task-pendulum --example balance [episodes]`.

use cl_compare::cl_agent;
use cl_core::LearnerConfig;
use learning_task::{Case, LearningTask, Run, SetName};
use task_pendulum::{Balance, PERIODS, Pd, Pendulum};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let episodes: u64 = std::env::args().nth(1).map_or(Ok(5000), |a| a.parse())?;
    let task = Balance::new(Pendulum::standard())?;
    let seeds = bench_base::rng::run_seeds(2005, 0);
    let agent = cl_agent(&task, &LearnerConfig::recommended(), seeds)?;
    let mut run = Run::new(&task, agent, seeds.reference_seed)?;
    while run.done() < episodes * PERIODS {
        run.iterate()?;
    }
    let cases: Vec<Case> = (0..task.cases(SetName::Test))
        .map(|i| Case::Held(SetName::Test, i))
        .collect();
    let mean = |scores: Vec<f64>| scores.iter().sum::<f64>() / scores.len() as f64;
    let cl = mean(
        run.evaluate(&cases)?
            .iter()
            .map(|e| task.score(e))
            .collect(),
    );
    let pd = mean(task.baseline(SetName::Test)?);
    let mut zero = Pd { kp: 0.0, kd: 0.0 };
    let none = mean(
        cases
            .iter()
            .map(|&c| Ok(task.evaluate(c, &mut zero)?.mean_square_angle))
            .collect::<Result<_, bench_base::error::BenchError>>()?,
    );
    println!(
        "{} rules after {episodes} episodes of {PERIODS} periods",
        run.agent().learner().rules_total()
    );
    println!("mean θ² on the test starts, rad²: CL {cl:.4}, PD {pd:.4}, no torque {none:.4}");
    Ok(())
}
