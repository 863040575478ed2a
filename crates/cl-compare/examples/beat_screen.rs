//! Screens learners that correct the tuned PID on the TUNING references only (no test reference is read): CL with a
//! schedule of exploration and of the learning rate, tabular Q-learning on the correctors' detectors, and offsets
//! scaled by the reference's acceleration or by the corrected controller's voltage.
//!
//! `cargo run --release -p cl-compare --example beat_screen -- [RUNS] [ITERATIONS] [CANDIDATE…]`
//!
//! Trains RUNS runs (master seed 1, not the comparison's; from run `FIRST_RUN`, 0 by default) of each candidate whose name contains one of the
//! CANDIDATE strings (all without any) for ITERATIONS iterations, evaluated on the tuning references at five
//! checkpoints. Each cell: the mean over runs × references of the MSE ratio to the tuned PID; the mean ratio to the
//! controller the candidate corrects (its own base) with a 95 % interval over the runs (± t · s/√runs of the runs'
//! means); the share of run–reference pairs below that controller.

use cl_core::{ExplorationRamp, LearnerConfig, RateFloor, Schedule};
use ctrl_pid::AntiWindup;
use learning_task::SetName;
use rayon::prelude::*;

use arm_task::config::{DetectorSpec, Signal, TaskConfig};
use arm_task::feedforward::Feedforward;
use arm_task::residual::{OffsetScale, ResidualSpec, ResidualTask, TUNED_GAINS, TUNED_STEPS};
use arm_task::rng::run_seeds;
use arm_task::task::Task;
use arm_task::tuned_pid::{PidSetup, set_mse};
use cl_compare::{checkpoints, cl_agent, drive};
use cl_experiment::agents::Values;
use cl_experiment::baseline_agents::{QAgent, QTuning, Shared};

/// How a candidate learns.
enum Agent {
    Cl(Box<LearnerConfig>),
    Q,
}

struct Candidate {
    name: String,
    spec: ResidualSpec,
    agent: Agent,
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

/// The correctors' task ([`TaskConfig::sample_efficient`]) with the extra detectors named (`"a_r"`, `"w_r"`: the
/// reference's acceleration ±100 rad/s² and velocity ±10 rad/s in 12 features; `"only"`: the acceleration in 22
/// features alone).
fn task(extra: &[&str]) -> TaskConfig {
    let mut t = TaskConfig::sample_efficient();
    if extra.contains(&"only") {
        t.detectors.clear();
        t.exclusive.clear();
        t.detectors
            .push(detector("a_r", Signal::ReferenceAcceleration, 22, 100.0));
    }
    for e in extra {
        match *e {
            "a_r" => t
                .detectors
                .push(detector("a_r", Signal::ReferenceAcceleration, 12, 100.0)),
            "w_r" => t
                .detectors
                .push(detector("w_r", Signal::ReferenceVelocity, 12, 10.0)),
            _ => {}
        }
    }
    t
}

fn spec(ff: bool, offsets: &[f64], extra: &[&str], scale: OffsetScale) -> ResidualSpec {
    ResidualSpec {
        task: task(extra),
        pid: PidSetup {
            gains: TUNED_GAINS,
            anti_windup: AntiWindup::None,
        },
        feedforward: if ff {
            Feedforward::TUNED
        } else {
            Feedforward::NONE
        },
        offsets: ResidualSpec::symmetric_offsets(offsets),
        pid_steps: TUNED_STEPS,
        scale,
    }
}

fn scheduled(eps_to: Option<(f64, u64)>, floor: Option<(f64, f64, u64)>) -> LearnerConfig {
    let mut l = LearnerConfig::recommended();
    l.schedule = Some(Schedule {
        exploration: eps_to.map(|(to, steps)| ExplorationRamp { to, steps }),
        rate_floor: floor.map(|(from, to, steps)| RateFloor { from, to, steps }),
    });
    l
}

/// A candidate named `name`.
fn c(name: &str, spec: ResidualSpec, agent: Agent) -> Candidate {
    Candidate {
        name: name.into(),
        spec,
        agent,
    }
}

const SMALL: [f64; 4] = [0.25, 0.5, 1.0, 2.0];
const REL: [f64; 4] = [0.02, 0.05, 0.1, 0.2];
const TINY: [f64; 4] = [0.01, 0.02, 0.05, 0.1];

fn candidates(iterations: u64) -> Vec<Candidate> {
    let mut out = schedules(iterations);
    out.extend(tables());
    out.extend(scaled(iterations));
    out
}

/// The feedforward corrector without and with schedules.
fn schedules(n: u64) -> Vec<Candidate> {
    let cl = |l| Agent::Cl(Box::new(l));
    let r = LearnerConfig::recommended;
    let ff = spec(true, &SMALL, &[], OffsetScale::Volts);
    vec![
        c("base PIDFF fine", ff.clone(), cl(r())),
        c(
            "sched eps 0.4>0.05",
            ff.clone(),
            cl(scheduled(Some((0.05, n)), None)),
        ),
        c(
            "sched eps 0.4>0 at 0.8",
            ff.clone(),
            cl(scheduled(Some((0.0, n * 4 / 5)), None)),
        ),
        c(
            "sched floor 0.05>0",
            ff.clone(),
            cl(scheduled(None, Some((0.05, 0.0, n)))),
        ),
        c(
            "sched floor 0.2>0 at 0.5",
            ff.clone(),
            cl(scheduled(None, Some((0.2, 0.0, n / 2)))),
        ),
        c(
            "sched floor 0.01",
            ff.clone(),
            cl(scheduled(None, Some((0.01, 0.01, 1)))),
        ),
        c(
            "sched eps>0.05 floor 0.05>0",
            ff.clone(),
            cl(scheduled(Some((0.05, n)), Some((0.05, 0.0, n)))),
        ),
    ]
}

/// Q-learning on the correctors' detectors, and CL on the largest of them.
fn tables() -> Vec<Candidate> {
    let cl = |l| Agent::Cl(Box::new(l));
    let r = LearnerConfig::recommended;
    let (small, v) = (SMALL, OffsetScale::Volts);
    let ff = spec(true, &small, &[], v);
    vec![
        c("Q PIDFF fine", ff.clone(), Agent::Q),
        c(
            "Q PIDFF fine a_r",
            spec(true, &small, &["a_r"], v),
            Agent::Q,
        ),
        c("Q PID fine a_r", spec(false, &small, &["a_r"], v), Agent::Q),
        c(
            "Q PID fine w_r a_r",
            spec(false, &small, &["w_r", "a_r"], v),
            Agent::Q,
        ),
        c(
            "Q PID a_r only ±{2..32}",
            spec(false, &[2.0, 4.0, 8.0, 16.0, 32.0], &["only"], v),
            Agent::Q,
        ),
        c(
            "CL PID fine w_r a_r",
            spec(false, &small, &["w_r", "a_r"], v),
            cl(r()),
        ),
    ]
}

/// Offsets scaled by α_r or |α_r|.
fn by_acceleration() -> Vec<Candidate> {
    let cl = |l| Agent::Cl(Box::new(l));
    let r = LearnerConfig::recommended;
    let (rel, tiny) = (REL, TINY);
    vec![
        c(
            "scaled α_r PID ±{0.1..1} fine a_r",
            spec(
                false,
                &[0.1, 0.25, 0.5, 1.0],
                &["a_r"],
                OffsetScale::ReferenceAcceleration,
            ),
            cl(r()),
        ),
        c(
            "scaled α_r PIDFF ±{0.05..0.4} fine a_r",
            spec(
                true,
                &[0.05, 0.1, 0.2, 0.4],
                &["a_r"],
                OffsetScale::ReferenceAcceleration,
            ),
            cl(r()),
        ),
        c(
            "scaled α_r PIDFF ±{0.05..0.4} fine",
            spec(
                true,
                &[0.05, 0.1, 0.2, 0.4],
                &[],
                OffsetScale::ReferenceAcceleration,
            ),
            cl(r()),
        ),
        c(
            "scaled |α_r| PIDFF ±{0.05..0.4} fine a_r",
            spec(
                true,
                &[0.05, 0.1, 0.2, 0.4],
                &["a_r"],
                OffsetScale::AccelerationMagnitude,
            ),
            cl(r()),
        ),
        c(
            "scaled α_r PID ±{0.02..0.2} fine a_r",
            spec(false, &rel, &["a_r"], OffsetScale::ReferenceAcceleration),
            cl(r()),
        ),
        c(
            "scaled α_r PIDFF ±{0.01..0.1} fine a_r",
            spec(true, &tiny, &["a_r"], OffsetScale::ReferenceAcceleration),
            cl(r()),
        ),
    ]
}

/// Offsets scaled by the controller's voltage, with and without schedules, and finer volts.
fn scaled(n: u64) -> Vec<Candidate> {
    let cl = |l| Agent::Cl(Box::new(l));
    let r = LearnerConfig::recommended;
    let (u, rel, tiny) = (OffsetScale::BaseOutput, REL, TINY);
    let v = OffsetScale::Volts;
    let mut k4 = r();
    k4.evaluation.lower_bound = 4.0;
    let mut out = vec![
        c(
            "scaled u PIDFF ±{0.02..0.2} fine",
            spec(true, &[0.02, 0.05, 0.1, 0.2], &[], OffsetScale::BaseOutput),
            cl(r()),
        ),
        c(
            "scaled u PIDFF ±{0.01..0.1} fine",
            spec(true, &tiny, &[], u),
            cl(r()),
        ),
        c(
            "scaled u PIDFF ±{0.02..0.2} fine a_r",
            spec(true, &rel, &["a_r"], u),
            cl(r()),
        ),
        c(
            "scaled u PID ±{0.02..0.2} fine",
            spec(false, &rel, &[], u),
            cl(r()),
        ),
        c(
            "scaled u PIDFF ±{0.02..0.2} fine floor 0.05>0",
            spec(true, &rel, &[], u),
            cl(scheduled(None, Some((0.05, 0.0, n)))),
        ),
        c(
            "scaled u PIDFF ±{0.02..0.2} fine eps>0.05",
            spec(true, &rel, &[], u),
            cl(scheduled(Some((0.05, n)), None)),
        ),
        c(
            "scaled u PIDFF ±{0.02..0.2} fine k4",
            spec(true, &rel, &[], u),
            cl(k4),
        ),
        c(
            "finer PIDFF ±{0.05..0.5} fine",
            spec(true, &[0.05, 0.1, 0.25, 0.5], &[], v),
            cl(r()),
        ),
    ];
    out.extend(by_acceleration());
    out
}

/// The tuning-set MSEs of one run of `c` at each of `at`.
fn one_run(
    c: &Candidate,
    rt: &ResidualTask,
    k: usize,
    at: &[u64],
) -> Result<Vec<Vec<f64>>, String> {
    let seeds = run_seeds(1, k);
    let label = (c.name.as_str(), k);
    let e = |e: arm_task::error::BenchError| e.to_string();
    let run = match &c.agent {
        Agent::Cl(config) => {
            let agent = cl_agent(rt, config, seeds).map_err(e)?;
            let run = learning_task::Run::new(rt, agent, seeds.reference_seed)
                .map_err(|x| x.to_string())?;
            drive(run, label, at, SetName::Tuning)
                .map_err(e)?
                .scores
                .curve
        }
        Agent::Q => {
            // The complete situations of the corrector's detectors, one action per offset.
            let mut config = c.spec.task.clone();
            config.actions = u16::try_from(c.spec.offsets.len()).map_err(|x| x.to_string())?;
            let shared = Shared::of(&LearnerConfig::recommended());
            let agent = QAgent::new(
                &config,
                QAgent::config(shared, QTuning::CHOSEN),
                seeds.learner_seed,
            )
            .map_err(e)?;
            let run = learning_task::Run::new(rt, Values(agent), seeds.reference_seed)
                .map_err(|x| x.to_string())?;
            drive(run, label, at, SetName::Tuning)
                .map_err(e)?
                .scores
                .curve
        }
    };
    Ok(run)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: usize = args.first().map_or(Ok(5), |a| a.parse())?;
    let iterations: u64 = args.get(1).map_or(Ok(50_000), |a| a.parse())?;
    let only: Vec<&str> = args.iter().skip(2).map(String::as_str).collect();
    // The runs' indices start here (`FIRST_RUN`, 0 by default): a confirmation trains other runs than the screen.
    let first: usize = std::env::var("FIRST_RUN").map_or(Ok(0), |v| v.parse())?;
    let task = Task::new(TaskConfig::paper())?;
    let pid = PidSetup {
        gains: TUNED_GAINS,
        anti_windup: AntiWindup::None,
    };
    let pid_mse = set_mse(&task, &pid, SetName::Tuning)?;
    let at = checkpoints(iterations, 5);
    println!(
        "{runs} runs (from run {first}) × {iterations} iterations, master seed 1, tuning references\n"
    );
    println!(
        "| candidate | actions | complete table | own / tuned PID | {} |",
        at.iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(" | ")
    );
    println!("|---|---|---|---|{}", "---|".repeat(at.len()));
    for c in candidates(iterations) {
        if !only.is_empty() && !only.iter().any(|o| c.name.contains(o)) {
            continue;
        }
        let rt = ResidualTask::new(&c.spec)?;
        let base = *rt.base();
        let own = rt
            .task()
            .set_mse(SetName::Tuning, || base.controller(rt.task()))?;
        let own_ratio: f64 =
            own.iter().zip(&pid_mse).map(|(o, p)| o / p).sum::<f64>() / own.len() as f64;
        let per_run: Vec<Result<Vec<Vec<f64>>, String>> = (0..runs)
            .into_par_iter()
            .map(|k| one_run(&c, &rt, first + k, &at))
            .collect();
        let ok: Vec<&Vec<Vec<f64>>> = per_run.iter().flatten().collect();
        let cells: Vec<String> = (0..at.len())
            .map(|i| cell(&ok, i, &pid_mse, &own))
            .collect();
        let failed = per_run.iter().filter(|r| r.is_err()).count();
        println!(
            "| {}{} | {} | {} | {:.3} | {} |",
            c.name,
            if failed > 0 {
                format!(
                    " ({failed} failed: {:?})",
                    per_run.iter().find_map(|r| r.as_ref().err())
                )
            } else {
                String::new()
            },
            c.spec.offsets.len(),
            rt.situations_total(),
            own_ratio,
            cells.join(" | ")
        );
    }
    Ok(())
}

/// The cell of checkpoint `i`: ratio to the tuned PID, to the own controller with its interval, share below it.
fn cell(runs: &[&Vec<Vec<f64>>], i: usize, pid: &[f64], own: &[f64]) -> String {
    if runs.is_empty() {
        return "failed".into();
    }
    let (mut to_pid, mut below, mut n) = (0.0, 0usize, 0usize);
    let mut run_means = Vec::new();
    for r in runs {
        let mut m = 0.0;
        for ((x, p), o) in r[i].iter().zip(pid).zip(own) {
            to_pid += x / p;
            m += x / o;
            below += usize::from(x < o);
            n += 1;
        }
        run_means.push(m / r[i].len() as f64);
    }
    let k = run_means.len() as f64;
    let mean = run_means.iter().sum::<f64>() / k;
    let sd =
        (run_means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (k - 1.0).max(1.0)).sqrt();
    // Student's t at 97.5 % for k − 1 degrees of freedom (k ≤ 10 here).
    let t = [12.71, 4.30, 3.18, 2.78, 2.57, 2.45, 2.36, 2.31, 2.26]
        .get(runs.len().saturating_sub(2))
        .copied()
        .unwrap_or(2.0);
    let half = t * sd / k.sqrt();
    format!(
        "{:.3} · {:.3} [{:.3}, {:.3}] ({:.0} %)",
        to_pid / n as f64,
        mean,
        mean - half,
        mean + half,
        100.0 * below as f64 / n as f64
    )
}
