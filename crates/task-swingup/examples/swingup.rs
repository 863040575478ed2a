//! Trains the CL learner and a tabular Q agent on a swing-up task through the one training loop and sets their
//! greedy policies' mean cost per period on the tuning starts beside the classical controller (energy swing-up
//! with an LQR) and beside doing nothing. Only the tuning starts are scored: the test starts are for a comparison's
//! report.
//!
//! Run it with `cargo run --release -p task-swingup --example swingup [pendulum|cartpole] [episodes] [gamma]`
//! (CL's γ; the recommended configuration's by default).

#[allow(dead_code)]
#[path = "../tests/task-swingup/table_q.rs"]
mod table_q;

use bench_base::error::BenchError;
use cl_compare::cl_agent;
use cl_core::LearnerConfig;
use cl_experiment::agents::Values;
use cl_experiment::binned_q::Bin;
use control_traits::Controller;
use learning_task::{Case, LearningTask, Run, SetName, TaskAgent};
use table_q::table_q;
use task_swingup::{
    CartPoleSwingUpTask, NoForce, NoTorque, PendulumSwingUpTask, cartpole, pendulum,
};

type Error = Box<dyn std::error::Error>;

/// The mean scores on the tuning starts of `agent` trained for `iterations` periods.
fn trained<T, A>(task: &T, agent: A, iterations: u64) -> Result<Vec<f64>, Error>
where
    T: LearningTask<EvalError = BenchError>,
    A: TaskAgent,
    BenchError: From<A::PolicyError>,
    A::Error: std::error::Error + Send + Sync + 'static,
{
    let mut run = Run::new(task, agent, 11)?;
    while run.done() < iterations {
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

/// Prints the four rows for `task`.
fn report<T, C>(
    task: &T,
    none: C,
    bins: &[Bin],
    episodes: u64,
    periods: u64,
    config: &LearnerConfig,
) -> Result<(), Error>
where
    T: LearningTask<EvalError = BenchError>,
    C: Controller<T::Observation, Action = T::Input, Error = BenchError> + Clone,
{
    let seeds = bench_base::rng::run_seeds(2005, 0);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let classical = task.baseline(SetName::Tuning)?;
    let nothing: Vec<f64> = (0..task.cases(SetName::Tuning))
        .map(|i| Ok(task.score(&task.evaluate(Case::Held(SetName::Tuning, i), &mut none.clone())?)))
        .collect::<Result<_, BenchError>>()?;
    let actions = task.problem().actions().len();
    let cl = trained(task, cl_agent(task, config, seeds)?, episodes * periods)?;
    let q = trained(
        task,
        Values(table_q(seeds.learner_seed, bins, actions)),
        episodes * periods,
    )?;
    println!(
        "mean cost per period on the {} tuning starts after {episodes} episodes of {periods} periods (CL's γ {}):",
        classical.len(),
        config.target.gamma
    );
    for (name, v) in [
        ("swing-up + LQR", &classical),
        ("CL", &cl),
        ("tabular Q", &q),
        ("nothing", &nothing),
    ] {
        let each: Vec<String> = v.iter().map(|c| format!("{c:.3}")).collect();
        println!("  {name:<15} {:.3}  ({})", mean(v), each.join(", "));
    }
    Ok(())
}

fn main() -> Result<(), Error> {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_else(|| "pendulum".into());
    let episodes: u64 = args.next().map_or(Ok(1000), |a| a.parse())?;
    let mut config = LearnerConfig::recommended();
    if let Some(gamma) = args.next() {
        config.target.gamma = gamma.parse()?;
    }
    match which.as_str() {
        "pendulum" => {
            let task = PendulumSwingUpTask::standard()?;
            report(
                &task,
                NoTorque,
                &table_q::PENDULUM,
                episodes,
                pendulum::PERIODS,
                &config,
            )
        }
        "cartpole" => {
            let task = CartPoleSwingUpTask::standard()?;
            report(
                &task,
                NoForce,
                &table_q::CARTPOLE,
                episodes,
                cartpole::PERIODS,
                &config,
            )
        }
        other => Err(format!("unknown task `{other}`: pendulum or cartpole").into()),
    }
}
