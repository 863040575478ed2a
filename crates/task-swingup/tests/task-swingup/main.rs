//! The pendulum swing-up through the harness's public API: its determinism by seed, its classical baseline against
//! doing nothing, and the CL learner and a user's tabular Q agent trained through the one training loop, stopped,
//! resumed from checkpoint files exactly and scored by the comparison's `drive`.

mod table_q;

use std::f64::consts::PI;

use bench_base::error::BenchError;
use bench_base::rng::run_seeds;
use cl_compare::{LearnerRun, MemoryKind, checkpoints, cl_agent, drive};
use cl_core::LearnerConfig;
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::Values;
use cl_experiment::run_file::{self, ResumableTask, read_checkpoint, write_checkpoint};
use control_traits::{Controller, End};
use learning_task::{Case, LearningTask, Run, SetName, TaskAgent};
use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole};
use plant_pendulum::{PendulumParams, PendulumState, SampledPendulum, wrap_angle};
use table_q::table_q;
use task_swingup::pendulum::{PERIODS, START_ANGLE, START_SPEED};
use task_swingup::{CartPoleSwingUpTask, NoForce, cartpole};
use task_swingup::{NoTorque, PendulumSwingUpTask};

/// Training episodes of the pendulum's resume test (200 periods each).
const EPISODES: u64 = 400;

fn held(set: SetName, task: &PendulumSwingUpTask) -> Vec<Case> {
    (0..task.cases(set)).map(|i| Case::Held(set, i)).collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn scores<C, CE>(task: &PendulumSwingUpTask, set: SetName, mut make: impl FnMut() -> C) -> Vec<f64>
where
    C: Controller<PendulumState, Action = f64, Error = CE>,
    BenchError: From<CE>,
{
    held(set, task)
        .into_iter()
        .map(|c| task.score(&task.evaluate(c, &mut make()).unwrap()))
        .collect()
}

#[test]
fn the_task_is_determined_by_its_seeds() {
    let (a, b) = (
        PendulumSwingUpTask::standard().unwrap(),
        PendulumSwingUpTask::standard().unwrap(),
    );
    for set in [SetName::Tuning, SetName::Test] {
        assert!(a.cases(set) > 0);
        for c in held(set, &a) {
            let s = a.case_start(c);
            assert_eq!(s, b.case_start(c), "{c:?}: the same start in every build");
            assert!((s.theta - PI).abs() <= START_ANGLE && s.omega.abs() <= START_SPEED);
        }
    }
    let tuning: Vec<_> = held(SetName::Tuning, &a)
        .into_iter()
        .map(|c| a.case_start(c))
        .collect();
    assert!(
        held(SetName::Test, &a)
            .iter()
            .all(|&c| !tuning.contains(&a.case_start(c)))
    );
    assert_eq!(a.case_start(Case::Fixed), PendulumState::hanging());
    // Training: the same seed gives the same episodes, period for period; another seed other starts.
    let drive = |seed: u64| {
        let mut e = a.start(seed);
        let mut trace = Vec::new();
        for k in 0..3 * PERIODS {
            let p = a.step(&mut e, (k % 5) as usize).unwrap();
            trace.push((
                p.reward.to_bits(),
                e.state.theta.to_bits(),
                e.values.map(f64::to_bits),
            ));
            assert_eq!(
                p.end == End::TimeLimit,
                (k + 1) % PERIODS == 0,
                "period {k}"
            );
            if p.end != End::Continues {
                a.reset(&mut e);
                let s = e.state;
                assert!((s.theta - PI).abs() <= START_ANGLE && s.omega.abs() <= START_SPEED);
            }
        }
        trace
    };
    assert_eq!(drive(5), drive(5));
    assert_ne!(a.start(5).state, a.start(6).state);
}

#[test]
fn the_classical_baseline_swings_up_where_doing_nothing_or_pushing_hard_does_not() {
    let task = PendulumSwingUpTask::standard().unwrap();
    let limit = task.plant().pendulum().params().torque_limit;
    assert!(limit < task.plant().pendulum().params().gravity_torque());
    for set in [SetName::Tuning, SetName::Test] {
        let classical = task.baseline(set).unwrap();
        assert_eq!(classical, scores(&task, set, || task.classical()));
        let none = scores(&task, set, || NoTorque);
        for (i, (c, n)) in classical.iter().zip(&none).enumerate() {
            assert!(
                c < &(0.35 * n),
                "{set:?} {i}: swing-up {c} against no torque {n}"
            );
        }
        for c in held(set, &task) {
            let e = task.evaluate(c, &mut task.classical()).unwrap();
            assert!(
                e.upright > 0.4,
                "{c:?}: upright for {} of the episode",
                e.upright
            );
        }
    }
    // The full torque held one way never lifts the rod to the top: a swing-up is needed.
    struct Push(f64);
    impl Controller<PendulumState> for Push {
        type Action = f64;
        type Error = BenchError;
        fn act(&mut self, _: &PendulumState) -> Result<f64, BenchError> {
            Ok(self.0)
        }
    }
    for u in [limit, -limit] {
        let e = task.evaluate(Case::Fixed, &mut Push(u)).unwrap();
        assert_eq!(e.upright, 0.0, "pushing {u} N·m");
    }
    // A plant whose actuator beats gravity is not a swing-up task.
    let strong = SampledPendulum::standard(PendulumParams {
        torque_limit: 6.0,
        ..PendulumParams::gymnasium()
    })
    .unwrap();
    let err = PendulumSwingUpTask::new(strong).err().unwrap().to_string();
    assert!(err.contains("torque_limit"), "{err}");
}

/// `agent` trained uninterrupted for `iterations` periods, and the same run stopped at each of `stops`, written,
/// read back and continued: both end in the same saved state and the same greedy policy; a checkpoint is refused
/// by `other`, a task of another plant. Returns the mean score on the tuning starts.
fn resumes_exactly<T, A>(
    task: &T,
    other: &T,
    agent: impl Fn() -> A,
    stops: &[u64],
    iterations: u64,
    name: &str,
) -> f64
where
    T: ResumableTask<EvalError = BenchError>,
    T::Evaluation: PartialEq + std::fmt::Debug,
    T::Error: std::fmt::Debug,
    A: TaskAgent + Resumable<T>,
    BenchError: From<A::PolicyError>,
    A::Error: std::fmt::Debug,
{
    let mut whole = Run::new(task, agent(), 9).unwrap();
    while whole.done() < iterations {
        whole.iterate().unwrap();
    }
    let dir_guard = tempfile::Builder::new()
        .prefix(&format!("task-swingup-{name}-"))
        .tempdir()
        .unwrap();
    let dir = dir_guard.path().join("scratch");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.checkpoint.json");
    let mut run = Run::new(task, agent(), 9).unwrap();
    for &stop in stops.iter().chain([&iterations]) {
        while run.done() < stop {
            run.iterate().unwrap();
        }
        if stop < iterations {
            write_checkpoint(&run, &path).unwrap();
            run = read_checkpoint(task, &path).unwrap();
        }
    }
    assert_eq!(
        run_file::save(&run),
        run_file::save(&whole),
        "{name}: the resumed run is the uninterrupted one"
    );
    let cases: Vec<Case> = (0..task.cases(SetName::Tuning))
        .map(|i| Case::Held(SetName::Tuning, i))
        .collect();
    let (a, b) = (
        run.evaluate(&cases).unwrap(),
        whole.evaluate(&cases).unwrap(),
    );
    assert_eq!(a, b, "{name}: the same greedy policy");
    assert_ne!(other.identity(), task.identity());
    let err = read_checkpoint::<T, A>(other, &path)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("`task`"), "{name}: {err}");
    mean(&a.iter().map(|e| task.score(e)).collect::<Vec<_>>())
}

#[test]
fn cl_and_a_users_q_agent_train_resume_exactly_and_learn_to_swing() {
    let task = PendulumSwingUpTask::standard().unwrap();
    let seeds = run_seeds(2005, 0);
    let mut config = LearnerConfig::recommended();
    config.target.gamma = 0.9;
    let other = SampledPendulum::standard(PendulumParams {
        damping: 0.01,
        ..PendulumParams::gymnasium()
    })
    .unwrap();
    let other = PendulumSwingUpTask::new(other).unwrap();
    let n = EPISODES * PERIODS;
    let cl = cl_agent(&task, &config, seeds).unwrap();
    let cl = resumes_exactly(&task, &other, || cl.clone(), &[1, 12_345, 50_001], n, "cl");
    let q = || Values(table_q(3, &table_q::PENDULUM, 5));
    let q = resumes_exactly(&task, &other, q, &[777, 60_000], n, "q");
    let none = mean(&scores(&task, SetName::Tuning, || NoTorque));
    let classical = mean(&task.baseline(SetName::Tuning).unwrap());
    assert!(
        cl < 0.9 * none && q < 0.9 * none,
        "both learn to swing: CL {cl}, Q {q}, no torque {none}"
    );
    assert!(
        classical < cl && classical < q,
        "neither beats the swing-up and LQR this soon: {classical}"
    );
}

#[test]
fn the_comparison_scores_any_agent_on_the_swing_up_at_its_checkpoints() {
    let task = PendulumSwingUpTask::standard().unwrap();
    let at = checkpoints(40_000, 4);
    let seeds = run_seeds(7, 1);
    let cl = cl_agent(&task, &LearnerConfig::recommended(), seeds).unwrap();
    let cl: LearnerRun<_> = drive(
        Run::new(&task, cl, seeds.reference_seed).unwrap(),
        ("cl", 1),
        &at,
        SetName::Test,
    )
    .unwrap();
    let q = Values(table_q(seeds.learner_seed, &table_q::PENDULUM, 5));
    let q = drive(
        Run::new(&task, q, seeds.reference_seed).unwrap(),
        ("q", 1),
        &at,
        SetName::Test,
    )
    .unwrap();
    let classical = task.baseline(SetName::Test).unwrap();
    for run in [&cl, &q] {
        assert_eq!(run.scores.curve.len(), 4);
        assert!(run.scores.curve.iter().all(|c| c.len() == classical.len()));
        assert_eq!(run.scores.tuning.len(), task.cases(SetName::Tuning));
        assert_eq!(run.test_mse(), run.scores.curve[3].as_slice());
    }
    assert_eq!(q.scores.memory.kind, MemoryKind::Cells);
    assert!(cl.scores.memory.count > 0 && q.scores.memory.count > 0);
    let ratio: Vec<f64> = cl
        .test_mse()
        .iter()
        .zip(&classical)
        .map(|(m, p)| m / p)
        .collect();
    assert!(ratio.iter().all(|r| r.is_finite() && *r > 0.0), "{ratio:?}");
    // The detectors see the wrapped angle, the velocity and the energy of what the controller sees.
    let mut out = [0.0; 3];
    let s = PendulumState::new(3.0 * PI, 0.0);
    task.detector_values(&s, &mut out);
    assert!((out[0] - wrap_angle(3.0 * PI)).abs() < 1e-12 && out[1] == 0.0);
    assert!(
        (out[2] + task.plant().pendulum().upright_energy()).abs() < 1e-9,
        "hanging at rest: {out:?}"
    );
}

#[test]
fn the_cart_pole_swing_up_is_seeded_ends_at_the_track_limit_and_its_baseline_swings_up() {
    let (task, again) = (
        CartPoleSwingUpTask::standard().unwrap(),
        CartPoleSwingUpTask::standard().unwrap(),
    );
    for set in [SetName::Tuning, SetName::Test] {
        let starts: Vec<CartPoleState> = (0..task.cases(set))
            .map(|i| task.case_start(Case::Held(set, i)))
            .collect();
        assert!(!starts.is_empty());
        for (i, s) in starts.iter().enumerate() {
            assert_eq!(*s, again.case_start(Case::Held(set, i)));
            assert!(
                (s.theta - PI).abs() <= 0.5
                    && s.x.abs() <= 0.5
                    && s.omega.abs() <= 0.5
                    && s.v == 0.0
            );
        }
        let classical = task.baseline(set).unwrap();
        for (i, c) in classical.iter().enumerate() {
            let case = Case::Held(set, i);
            let none = task.score(&task.evaluate(case, &mut NoForce).unwrap());
            let e = task.evaluate(case, &mut task.classical()).unwrap();
            assert_eq!(e.mean_cost, *c);
            assert!(
                e.mean_cost < 0.5 * none,
                "{case:?}: swing-up {} against no force {none}",
                e.mean_cost
            );
            assert!(e.upright > 0.3, "{case:?}: upright for {}", e.upright);
        }
    }
    let mut a = task.start(4);
    let b = task.start(4);
    assert_eq!(a, b);
    assert_ne!(a.state, task.start(5).state);
    // The full force one way runs the cart off the track: a terminal period that pays for the rest of the episode.
    let mut k = 0;
    let period = loop {
        let p = task.step(&mut a, 4).unwrap();
        k += 1;
        if p.end != End::Continues {
            break p;
        }
    };
    assert_eq!(period.end, End::Terminal, "after {k} periods");
    assert!(a.state.x > cartpole::TRACK_LIMIT && k < cartpole::PERIODS);
    assert!(period.reward < -cartpole::CRASH_COST * (cartpole::PERIODS - k) as f64);
}

#[test]
fn cl_and_a_users_q_agent_train_and_resume_exactly_on_the_cart_pole() {
    let task = CartPoleSwingUpTask::standard().unwrap();
    let other = CartPoleSwingUpTask::new(
        SampledCartPole::standard(CartPoleParams {
            pole_mass: 0.2,
            ..CartPoleParams::gymnasium()
        })
        .unwrap(),
    )
    .unwrap();
    let seeds = run_seeds(2005, 1);
    let n = 100 * cartpole::PERIODS;
    let cl = cl_agent(&task, &LearnerConfig::recommended(), seeds).unwrap();
    let cl = resumes_exactly(&task, &other, || cl.clone(), &[3, 20_001], n, "cartpole-cl");
    let q = || Values(table_q(5, &table_q::CARTPOLE, 5));
    let q = resumes_exactly(&task, &other, q, &[31_337], n, "cartpole-q");
    // The budget is far too small to swing it up: the scores are only finite and bounded by the crash cost.
    for s in [cl, q] {
        assert!(
            s.is_finite() && s > 0.0 && s <= cartpole::CRASH_COST + 1.0,
            "{s}"
        );
    }
}
