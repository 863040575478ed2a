//! First measurements on the TUNING cases only: CL and tabular Q trained for a budget, scored at checkpoints.
//!
//! `cargo run --release -p task-twolink --example twolink_learn [iterations] [runs] [cl-gamma]`

#[path = "../tests/task-twolink/table_q.rs"]
#[allow(dead_code)]
mod table_q;

use arm_task::rng::run_seeds;
use cl_compare::{checkpoints, cl_agent, drive};
use cl_core::LearnerConfig;
use cl_experiment::agents::Values;
use learning_task::{Run, SetName};
use table_q::table_q;
use task_twolink::{Fixed, TwoLinkTask};

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let iterations: u64 = args.next().map_or(Ok(200_000), |a| a.parse())?;
    let runs: usize = args.next().map_or(Ok(2), |a| a.parse())?;
    let mut config = LearnerConfig::recommended();
    if let Some(g) = args.next() {
        config.target.gamma = g.parse()?;
    }
    let task = TwoLinkTask::standard()?;
    for fixed in Fixed::ALL {
        let m = mean(&task.fixed_mse(fixed, SetName::Tuning)?);
        println!("{:<16} tuning mean {m:.3e}", fixed.name());
    }
    let at = checkpoints(iterations, 4);
    for r in 0..runs {
        let seeds = run_seeds(2005, r);
        let cl = cl_agent(&task, &config, seeds)?;
        let cl = drive(
            Run::new(&task, cl, seeds.reference_seed)?,
            ("cl", r),
            &at,
            SetName::Tuning,
        )?;
        let q = Values(table_q(seeds.learner_seed, &table_q::TWOLINK, 25));
        let q = drive(
            Run::new(&task, q, seeds.reference_seed)?,
            ("q", r),
            &at,
            SetName::Tuning,
        )?;
        for (name, run) in [("cl", &cl), ("q", &q)] {
            let curve: Vec<String> = run
                .scores
                .curve
                .iter()
                .map(|c| format!("{:.3e}", mean(c)))
                .collect();
            println!(
                "{name} run {r}: tuning mean at {at:?}: [{}]; {} {:?}, {:.0} s",
                curve.join(", "),
                run.scores.memory.count,
                run.scores.memory.kind,
                run.seconds
            );
        }
    }
    Ok(())
}
