//! Screens candidates of the PID-correcting learner on the TUNING references only (no test reference is read).
//!
//! `cargo run --release -p arm-task --example residual_screen -- [RUNS] [ITERATIONS] [CANDIDATE…]`
//!
//! Tunes the PID on the tuning set (Nelder–Mead from the ZN gains, unlimited and within 50 000 plant steps of the
//! objective), then trains RUNS runs (master seed 1, not the comparison's) of each candidate for ITERATIONS
//! iterations, evaluated at five checkpoints; prints, per checkpoint, the mean over runs × tuning references of the
//! MSE ratio to the tuned PID, and the share of run–reference pairs below the PID.

use std::f64::consts::PI;

use cl_core::LearnerConfig;
use ctrl_pid::{AntiWindup, ParallelGains, TuneOptions};
use rayon::prelude::*;

use arm_task::config::{DetectorSpec, Signal, TaskConfig};
use arm_task::feedforward::Feedforward;
use arm_task::pid_baseline;
use arm_task::reference::SetName;
use arm_task::residual::{ResidualSpec, ResidualTask};
use arm_task::rng::run_seeds;
use arm_task::task::Task;
use arm_task::tuned_pid::{PidSetup, tune_within};

/// One candidate: a name, its task and its learner.
struct Candidate {
    name: &'static str,
    spec: ResidualSpec,
    learner: LearnerConfig,
}

fn detector(name: &str, signal: Signal, features: u16, bound: f64) -> DetectorSpec {
    DetectorSpec {
        name: name.into(),
        signal,
        features,
        min: -bound,
        max: bound,
    }
}

/// The task with extra detectors (`"fine"`: the sample-efficient task's finer position detector; `"w_r"`, `"a_r"`:
/// the reference's velocity and acceleration in 12 features; `"theta"`: the arm's angle in 12 features).
fn with(extra: &[&str]) -> TaskConfig {
    let mut task = if extra.contains(&"fine") {
        TaskConfig::sample_efficient()
    } else {
        TaskConfig::paper()
    };
    if extra.contains(&"only") {
        task.detectors.clear();
        task.exclusive.clear();
    }
    for e in extra {
        match *e {
            "A_r" => task
                .detectors
                .push(detector("a_r", Signal::ReferenceAcceleration, 22, 100.0)),
            "A_r60" => {
                task.detectors
                    .push(detector("a_r", Signal::ReferenceAcceleration, 22, 60.0))
            }
            "e" => task
                .detectors
                .push(detector("e_theta", Signal::PositionError, 12, 0.2)),
            "w_r" => task
                .detectors
                .push(detector("w_r", Signal::ReferenceVelocity, 12, 10.0)),
            "a_r" => task
                .detectors
                .push(detector("a_r", Signal::ReferenceAcceleration, 12, 100.0)),
            "theta" => task
                .detectors
                .push(detector("theta", Signal::Angle, 12, PI)),
            _ => {}
        }
    }
    task
}

fn candidates(pid: PidSetup, pid_steps: u64, pid50: (PidSetup, u64)) -> Vec<Candidate> {
    let spec = |offsets: &[f64], extra: &[&str]| ResidualSpec {
        task: with(extra),
        pid,
        offsets: ResidualSpec::symmetric_offsets(offsets),
        pid_steps,
        feedforward: Feedforward::NONE,
        scale: Default::default(),
    };
    let small = [0.25, 0.5, 1.0, 2.0];
    let wide = [1.0, 2.0, 4.0, 8.0, 16.0];
    let r = LearnerConfig::recommended;
    let c = |name, spec, learner| Candidate {
        name,
        spec,
        learner,
    };
    let eps = |e: f64| {
        let mut l = r();
        l.selection.exploration = e;
        l
    };
    let lb = |k: f64, same: bool| {
        let mut l = r();
        l.evaluation.lower_bound = k;
        l.evaluation.same_order = same;
        l
    };
    let on50 = |offsets: &[f64]| ResidualSpec {
        task: TaskConfig::paper(),
        pid: pid50.0,
        offsets: ResidualSpec::symmetric_offsets(offsets),
        pid_steps: pid50.1,
        feedforward: Feedforward::NONE,
        scale: Default::default(),
    };
    let mut out = vec![
        c("±{0.25..2} k2", spec(&small, &[]), lb(2.0, false)),
        c("±{0.25..2} k4", spec(&small, &[]), lb(4.0, false)),
        c("±{0.25..2} same-order", spec(&small, &[]), lb(1.0, true)),
        c("±{1,4} k4", spec(&[1.0, 4.0], &[]), lb(4.0, false)),
        c("±{0.25..2} a_r k4", spec(&small, &["a_r"]), lb(4.0, false)),
        c("PID50k ±{0.25..2}", on50(&small), r()),
        c("PID50k ±{1,4}", on50(&[1.0, 4.0]), r()),
        c("PID50k ±{1,4} k4", on50(&[1.0, 4.0]), lb(4.0, false)),
        c("±{1,4}", spec(&[1.0, 4.0], &[]), r()),
        c("±{0.5,1,2,4,8}", spec(&[0.5, 1.0, 2.0, 4.0, 8.0], &[]), r()),
        c(
            "±{1,2,4,8,16,32}",
            spec(&[1.0, 2.0, 4.0, 8.0, 16.0, 32.0], &[]),
            r(),
        ),
        c("±{0.25,0.5,1,2}", spec(&small, &[]), r()),
        c("±{0.25..2} fine", spec(&small, &["fine"]), r()),
        c("±{0.25..2} w_r", spec(&small, &["w_r"]), r()),
        c("±{0.25..2} a_r", spec(&small, &["a_r"]), r()),
        c("±{0.25..2} w_r a_r", spec(&small, &["w_r", "a_r"]), r()),
        c("±{0.25..2} theta", spec(&small, &["theta"]), r()),
        c("±{1..16} w_r a_r", spec(&wide, &["w_r", "a_r"]), r()),
        c(
            "±{1,4,16} w_r a_r",
            spec(&[1.0, 4.0, 16.0], &["w_r", "a_r"]),
            r(),
        ),
        c(
            "±{0.25..2} fine w_r a_r",
            spec(&small, &["fine", "w_r", "a_r"]),
            r(),
        ),
        c("±{0.25..2} ε0.2", spec(&small, &[]), eps(0.2)),
        c("±{0.25..2} ε0.1", spec(&small, &[]), eps(0.1)),
        c(
            "±{0.25..2} sample-efficient",
            spec(&small, &[]),
            LearnerConfig::sample_efficient(),
        ),
    ];
    out.extend(feedforward_candidates(pid, pid_steps));
    out
}

/// The candidates with the reference's acceleration: over the PID with its tuned feedforward, and alone.
fn feedforward_candidates(pid: PidSetup, pid_steps: u64) -> Vec<Candidate> {
    let spec = |offsets: &[f64], extra: &[&str], feedforward| ResidualSpec {
        task: with(extra),
        pid,
        offsets: ResidualSpec::symmetric_offsets(offsets),
        pid_steps,
        feedforward,
        scale: Default::default(),
    };
    let onff = |offsets: &[f64], extra: &[&str]| spec(offsets, extra, Feedforward::TUNED);
    let alone = |offsets: &[f64], extra: &[&str]| spec(offsets, extra, Feedforward::NONE);
    let r = LearnerConfig::recommended;
    let mut eps = r();
    eps.selection.exploration = 0.2;
    let c = |name, spec, learner| Candidate {
        name,
        spec,
        learner,
    };
    let small = [0.25, 0.5, 1.0, 2.0];
    let ff = [2.0, 4.0, 8.0, 16.0, 32.0];
    vec![
        c("PIDFF ±{0.25..2} fine", onff(&small, &["fine"]), r()),
        c("PIDFF ±{0.25..2}", onff(&small, &[]), r()),
        c("PIDFF ±{1,4}", onff(&[1.0, 4.0], &[]), r()),
        c(
            "PIDFF ±{0.5..8}",
            onff(&[0.5, 1.0, 2.0, 4.0, 8.0], &[]),
            r(),
        ),
        c("PIDFF ±{0.25..2} a_r", onff(&small, &["a_r"]), r()),
        c("PIDFF ±{0.25..2} ε0.2", onff(&small, &[]), eps.clone()),
        c("ff A_r ±{2..32}", alone(&ff, &["only", "A_r"]), r()),
        c("ff A_r60 ±{2..32}", alone(&ff, &["only", "A_r60"]), r()),
        c(
            "ff A_r w_r ±{2..32}",
            alone(&ff, &["only", "A_r", "w_r"]),
            r(),
        ),
        c("ff A_r e ±{2..32}", alone(&ff, &["only", "A_r", "e"]), r()),
        c(
            "ff A_r ±{1..32}",
            alone(&[1.0, 2.0, 4.0, 8.0, 16.0, 32.0], &["only", "A_r"]),
            r(),
        ),
        c("ff A_r + paper ±{2..32}", alone(&ff, &["A_r"]), r()),
        c(
            "ff A_r ±{2..32} ε0.2",
            alone(&ff, &["only", "A_r"]),
            eps.clone(),
        ),
    ]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: usize = args.first().map_or(Ok(3), |a| a.parse())?;
    let iterations: u64 = args.get(1).map_or(Ok(50_000), |a| a.parse())?;
    let only: Vec<&str> = args.iter().skip(2).map(String::as_str).collect();
    let task = Task::new(TaskConfig::paper())?;
    let zn = pid_baseline::tune(&task, &Default::default())?;
    let start = ParallelGains::from(zn.gains);
    let options = TuneOptions::default();
    for budget in [None, Some(50_000)] {
        let t = tune_within(&task, start, AntiWindup::None, &options, budget)?;
        println!(
            "tuned PID (budget {budget:?}): gains {:?}, tuning mean MSE {:.6e}, objective steps {}, ZN experiment steps {}",
            t.pid.gains,
            t.search.objective,
            t.plant_steps,
            zn.plant_steps(&task)
        );
    }
    let tuned = tune_within(&task, start, AntiWindup::None, &options, None)?;
    let ts = task.config().control_period;
    let set_steps: usize = task.set(SetName::Tuning).iter().map(|r| r.steps(ts)).sum();
    println!("plant steps of one evaluation of the tuning set: {set_steps}");
    let tuned50 = tune_within(&task, start, AntiWindup::None, &options, Some(50_000))?;
    let pid50 = (tuned50.pid, zn.plant_steps(&task) + tuned50.plant_steps);
    let pid_steps = zn.plant_steps(&task) + tuned.plant_steps;
    let pid_mse = tuned.tuning_mse.clone();
    if only.contains(&"debug") {
        return debug_policy(tuned.pid, pid_steps, iterations);
    }
    if only.contains(&"feedforward") {
        return feedforward_grid(&task, tuned.pid, &pid_mse);
    }
    let at: Vec<u64> = (1..=5).map(|k| iterations * k / 5).collect();
    println!(
        "\n{runs} runs, master seed 1, tuning references; ratio to the tuned PID (mean over runs × references), share of pairs below it\n"
    );
    println!(
        "| candidate | actions | complete table | {} |",
        at.iter()
            .map(|a| format!("{a}"))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    println!("|---|---|---|{}", "---|".repeat(at.len()));
    for c in candidates(tuned.pid, pid_steps, pid50) {
        if !only.is_empty() && !only.iter().any(|o| c.name.contains(o)) {
            continue;
        }
        println!("{}", screen_row(&c, runs, &at, &pid_mse)?);
    }
    Ok(())
}

/// One candidate trained `runs` times to each of `at`: its table row.
fn screen_row(
    c: &Candidate,
    runs: usize,
    at: &[u64],
    pid_mse: &[f64],
) -> Result<String, Box<dyn std::error::Error>> {
    let rt = ResidualTask::new(&c.spec)?;
    let base = *rt.base();
    let own_pid = rt
        .task()
        .set_mse(SetName::Tuning, || base.controller(rt.task()))?;
    let own: f64 =
        own_pid.iter().zip(pid_mse).map(|(o, p)| o / p).sum::<f64>() / own_pid.len() as f64;
    let per_run: Vec<Result<Vec<Vec<f64>>, String>> = (0..runs)
        .into_par_iter()
        .map(|k| {
            let mut run = rt
                .run(&c.learner, run_seeds(1, k))
                .map_err(|e| e.to_string())?;
            let refs: Vec<_> = rt.task().set(SetName::Tuning).iter().collect();
            let mut curve = Vec::new();
            for &until in at {
                while run.done() < until {
                    run.iterate().map_err(|e| e.to_string())?;
                }
                let ev = rt
                    .evaluate_all(&refs, run.agent().learner())
                    .map_err(|e| e.to_string())?;
                curve.push(ev.iter().map(|e| e.mse).collect());
            }
            Ok(curve)
        })
        .collect();
    let mut cells = Vec::new();
    for c_idx in 0..at.len() {
        let (mut sum, mut below, mut n) = (0.0, 0, 0);
        for r in per_run.iter().flatten() {
            for (m, p) in r[c_idx].iter().zip(pid_mse) {
                sum += m / p;
                below += usize::from(m < p);
                n += 1;
            }
        }
        cells.push(if n == 0 {
            "failed".to_string()
        } else {
            format!(
                "{:.3} ({:.0} %)",
                sum / n as f64,
                100.0 * below as f64 / n as f64
            )
        });
    }
    let failed = per_run.iter().filter(|r| r.is_err()).count();
    Ok(format!(
        "| {} (own PID {:.3}){} | {} | {} | {} |",
        c.name,
        own,
        if failed > 0 {
            format!(" ({failed} failed)")
        } else {
            String::new()
        },
        c.spec.offsets.len(),
        rt.situations_total(),
        cells.join(" | ")
    ))
}

/// `feedforward` mode: a grid of (K_v, K_a) on the tuning set with the tuned PID's gains fixed.
pub fn feedforward_grid(
    task: &Task,
    pid: PidSetup,
    pid_mse: &[f64],
) -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "\n| K_v (V·s/rad) | K_a (V·s²/rad) | tuning ratio to the tuned PID | pairs below |\n|---|---|---|---|"
    );
    let wide = std::env::var("FEEDFORWARD_WIDE").is_ok();
    let (kvs, kas): (&[f64], &[f64]) = if wide {
        (&[2.0, 3.0, 4.0, 5.0, 6.0], &[0.5, 0.75, 1.0, 1.5, 2.0])
    } else {
        (
            &[0.0, 1.0, 2.0, 4.0, 8.0, 16.0],
            &[0.0, 0.02, 0.05, 0.1, 0.2, 0.5],
        )
    };
    for &kv in kvs {
        for &ka in kas {
            let c = arm_task::feedforward::PidFeedforward {
                pid,
                feedforward: Feedforward {
                    velocity: kv,
                    acceleration: ka,
                },
            };
            let mse = task.set_mse(SetName::Tuning, || c.controller(task))?;
            let ratios: Vec<f64> = mse.iter().zip(pid_mse).map(|(m, p)| m / p).collect();
            println!(
                "| {kv} | {ka} | {:.3} | {} of {} |",
                ratios.iter().sum::<f64>() / ratios.len() as f64,
                ratios.iter().filter(|r| **r < 1.0).count(),
                ratios.len()
            );
        }
    }
    Ok(())
}

/// `debug` mode: the greedy offset of a trained α_r-only learner in each α_r feature.
pub fn debug_policy(
    pid: PidSetup,
    pid_steps: u64,
    iterations: u64,
) -> Result<(), Box<dyn std::error::Error>> {
    let spec = ResidualSpec {
        task: with(&["only", "A_r"]),
        pid,
        offsets: ResidualSpec::symmetric_offsets(&[2.0, 4.0, 8.0, 16.0, 32.0]),
        pid_steps,
        feedforward: Feedforward::NONE,
        scale: Default::default(),
    };
    let rt = ResidualTask::new(&spec)?;
    let mut run = rt.run(&LearnerConfig::recommended(), run_seeds(1, 0))?;
    while run.done() < iterations {
        run.iterate()?;
    }
    let problem = rt.control().problem();
    for k in 0..22 {
        let a = -100.0 + (k as f64 + 0.5) * 200.0 / 22.0;
        let s = problem.situation(&[a])?;
        let g = run.agent().learner().greedy(&s)?;
        println!("a_r {a:7.1}: offset {:+}", spec.offsets[g]);
    }
    Ok(())
}
