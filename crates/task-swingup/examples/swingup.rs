//! Trains the CL learner and a tabular Q agent on the pendulum swing-up through the one training loop and sets
//! their greedy policies' mean cost per period on the tuning starts beside the energy swing-up with an LQR and
//! beside no torque. Only the tuning starts are scored: the test starts are for a comparison's report.
//!
//! Run it with `cargo run --release -p task-swingup --example swingup [episodes] [gamma]` (CL's γ, default the
//! recommended configuration's).

#[allow(dead_code)]
#[path = "../tests/task-swingup/table_q.rs"]
mod table_q;

use cl_core::LearnerConfig;
use cl_experiment::agents::Values;
use cl_experiment::compare::cl_agent;
use learning_task::{Case, LearningTask, Run, SetName, TaskAgent};
use task_swingup::pendulum::PERIODS;
use task_swingup::{NoTorque, PendulumSwingUpTask};

type Error = Box<dyn std::error::Error>;

fn trained<A>(task: &PendulumSwingUpTask, agent: A, episodes: u64) -> Result<Vec<f64>, Error>
where
    A: TaskAgent,
    arm_task::error::BenchError: From<A::PolicyError>,
    A::Error: std::error::Error + Send + Sync + 'static,
{
    let mut run = Run::new(task, agent, 11)?;
    while run.done() < episodes * PERIODS {
        run.iterate()?;
    }
    let cases: Vec<Case> = (0..task.cases(SetName::Tuning))
        .map(|i| Case::Held(SetName::Tuning, i))
        .collect();
    Ok(run
        .evaluate(&cases)?
        .iter()
        .map(|e| task.score(e))
        .collect())
}

fn main() -> Result<(), Error> {
    let mut args = std::env::args().skip(1);
    let episodes: u64 = args.next().map_or(Ok(1000), |a| a.parse())?;
    let mut config = LearnerConfig::recommended();
    if let Some(gamma) = args.next() {
        config.target.gamma = gamma.parse()?;
    }
    let task = PendulumSwingUpTask::standard()?;
    let seeds = arm_task::rng::run_seeds(2005, 0);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let classical = task.baseline(SetName::Tuning)?;
    let none: Vec<f64> = (0..task.cases(SetName::Tuning))
        .map(|i| {
            Ok(task
                .evaluate(Case::Held(SetName::Tuning, i), &mut NoTorque)?
                .mean_cost)
        })
        .collect::<Result<_, arm_task::error::BenchError>>()?;
    let cl = trained(&task, cl_agent(&task, &config, seeds)?, episodes)?;
    let q = trained(
        &task,
        Values(table_q::TableQ::new(seeds.learner_seed)),
        episodes,
    )?;
    println!(
        "mean cost per period on the {} tuning starts after {episodes} episodes of {PERIODS} periods:",
        classical.len()
    );
    for (name, v) in [
        ("swing-up + LQR", &classical),
        ("CL", &cl),
        ("tabular Q", &q),
        ("no torque", &none),
    ] {
        let each: Vec<String> = v.iter().map(|c| format!("{c:.3}")).collect();
        println!("  {name:<15} {:.3}  ({})", mean(v), each.join(", "));
    }
    Ok(())
}
