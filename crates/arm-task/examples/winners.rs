//! Which rules decide a saved rule set's greedy evaluation, step by step, on one reference of a held-out set.
//!
//! For every control period of the evaluation it prints one CSV row: the time, the three tracking errors, the
//! active feature of every detector, the greedy action, and that action's winner (the competing rule of the highest
//! order, the lowest dispersion breaking ties, as `selection.winner = "most_specific"` chooses it): its detector
//! combination, order, samples and q; then how many active rules of order ≥ 2 the situation has (every action) and
//! how many of them compete (at least `selection.min_samples` samples), the highest order of any action's competing
//! rules; last, the greedy action's rules of order ≥ 2 there (combination:samples).
//! It is the instrument of the tail diagnosis in `docs/experiments.md` ("Rule economy, third round").
//!
//! Run it with
//! `cargo run --release -p arm-task --example winners -- RULES {tuning|test} J [CONFIG.toml] > trace.csv`,
//! RULES a rule set saved by `cl-bench train` (`runs/<name>-<k>.rules.json`), J the reference's index in the set.

use std::error::Error;

use arm_task::config::BenchConfig;
use arm_task::error::BenchError;
use arm_task::observe::Errors;
use arm_task::reference::SetName;
use arm_task::task::Task;
use cl_core::{Learner, ProblemError};
use control_traits::Controller;

/// One stored rule, flattened for the per-step search.
struct Flat {
    /// (detector, feature) of every condition.
    conditions: Vec<(usize, u16)>,
    detectors: String,
    order: u32,
    action: usize,
    n: u32,
    q: f64,
    e2: f64,
}

/// The learner's greedy policy, printing what decided each step.
struct Traced<'a> {
    task: &'a Task,
    learner: &'a Learner,
    rules: &'a [Flat],
    min: u32,
    values: Vec<f64>,
    k: usize,
}

impl Controller<Errors> for Traced<'_> {
    type Action = f64;
    type Error = ProblemError;

    fn act(&mut self, e: &Errors) -> Result<f64, ProblemError> {
        let s = self.task.control().situation(e, &mut self.values)?;
        let f = s.features();
        let a = self.learner.greedy_clamped(&s);
        let active = || {
            self.rules
                .iter()
                .filter(|r| r.conditions.iter().all(|&(d, x)| f[d] == x))
        };
        let winner = active()
            .filter(|r| r.action == a && r.n >= self.min)
            .min_by(|x, y| {
                y.order
                    .cmp(&x.order)
                    .then(x.e2.partial_cmp(&y.e2).unwrap_or(std::cmp::Ordering::Equal))
            });
        let specific = active().filter(|r| r.order >= 2).count();
        // The highest order of any action's competing rules here.
        let top = active()
            .filter(|r| r.n >= self.min)
            .map(|r| r.order)
            .max()
            .unwrap_or(0);
        let competing = active().filter(|r| r.order >= 2 && r.n >= self.min).count();
        let (wd, wo, wn, wq) = winner.map_or(("none".to_string(), 0, 0, f64::NAN), |r| {
            (r.detectors.clone(), r.order, r.n, r.q)
        });
        // The greedy action's rules of order ≥ 2 in this situation: combination and samples.
        let views: Vec<String> = active()
            .filter(|r| r.action == a && r.order >= 2)
            .map(|r| format!("{}:{}", r.detectors, r.n))
            .collect();
        let feats: Vec<String> = f.iter().map(u16::to_string).collect();
        println!(
            "{:.2},{:.5},{:.4},{:.6},{},{},{},{},{},{:.4},{},{},{},{}",
            self.k as f64 * self.task.config().control_period,
            e.position,
            e.velocity,
            e.integral,
            feats.join(";"),
            a,
            wd,
            wo,
            wn,
            wq,
            specific,
            competing,
            top,
            views.join(" ")
        );
        self.k += 1;
        Ok(self.task.voltages()[a])
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        return Err("usage: winners RULES {tuning|test} J [CONFIG.toml]".into());
    }
    let cfg = match args.get(3) {
        Some(p) => BenchConfig::from_toml(&std::fs::read_to_string(p)?)?,
        None => BenchConfig::paper(),
    };
    let task = Task::new(cfg.task)?;
    let learner = Learner::from_json(&std::fs::read_to_string(&args[0])?)?;
    let set = match args[1].as_str() {
        "tuning" => SetName::Tuning,
        "test" => SetName::Test,
        other => return Err(format!("unknown set {other}").into()),
    };
    let j: usize = args[2].parse()?;
    let reference = task.set(set).get(j).ok_or("no such reference")?;
    let rules: Vec<Flat> = learner
        .rules()
        .map(|r| Flat {
            conditions: r
                .conditions
                .iter()
                .map(|c| (c.detector, c.feature))
                .collect(),
            detectors: r.detectors.clone(),
            order: r.order,
            action: r.action,
            n: r.estimate.n(),
            q: r.estimate.q(),
            e2: r.estimate.e2(),
        })
        .collect();
    println!("t,e,edot,eint,features,action,winner,order,n,q,specific,competing,top,views");
    let mut c = Traced {
        task: &task,
        learner: &learner,
        rules: &rules,
        min: learner.config().selection.min_samples,
        values: vec![0.0; task.problem().detectors().len()],
        k: 0,
    };
    let ev = task
        .evaluate_on(reference, &mut c)
        .map_err(|e: BenchError| e.to_string())?;
    eprintln!("MSE {:.4e} over {} steps", ev.mse, c.k);
    Ok(())
}
