//! The variable-load arm through the harness's public API: its plant against the fixed-load arm, its seeds, its
//! fixed controllers against each other and against doing nothing, and the CL learner and a user's tabular Q
//! agent trained through the one training loop, stopped, resumed from checkpoint files exactly.

mod table_q;

use arm_task::config::TaskConfig;
use arm_task::rng::run_seeds;
use cl_compare::{LearnerRun, MemoryKind, checkpoints, cl_agent, drive};
use cl_core::LearnerConfig;
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::Values;
use cl_experiment::run_file::{self, ResumableTask, read_checkpoint, write_checkpoint};
use control_traits::{Controller, End, Plant};
use learning_task::{Case, LearningTask, Run, SetName, TaskAgent};
use plant_dcmotor::{Arm, ArmParams, ArmState, SampledArm};
use table_q::table_q;
use task_armload::BenchError;
use task_armload::{
    ArmLoadTask, EPISODE_PERIODS, Fixed, LOAD_MAX, LOAD_MIN, LoadObservation, LoadSchedule,
    LoadedState,
};

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// No voltage at all.
struct Zero;

impl Controller<LoadObservation> for Zero {
    type Action = f64;
    type Error = BenchError;
    fn act(&mut self, _: &LoadObservation) -> Result<f64, BenchError> {
        Ok(0.0)
    }
}

#[test]
fn the_load_is_equation_5s_mass_and_its_step_switches_the_arm_at_its_period() {
    let task = ArmLoadTask::quick().unwrap();
    let plant = task.plant();
    let sampled = |mass: f64| {
        let arm = Arm::new(ArmParams {
            mass,
            ..ArmParams::paper()
        })
        .unwrap();
        SampledArm::new(arm, 0.05, 0.001).unwrap()
    };
    let (light, heavy) = (sampled(3.0), sampled(25.0));
    let load = LoadSchedule {
        before: 3.0,
        after: 25.0,
        at: 7,
    };
    let mut s = LoadedState::at_rest(0.2, load);
    let mut reference = ArmState::at_rest(0.2);
    for k in 0..20u64 {
        let volt = 15.0 * (k as f64 * 0.7).sin();
        plant.step(&mut s, volt).unwrap();
        let arm = if k < 7 { &light } else { &heavy };
        arm.step(&mut reference, volt).unwrap();
        assert_eq!(
            s.arm, reference,
            "period {k}: bit for bit the arm of that period's mass"
        );
        assert_eq!(s.periods, k + 1);
    }
    // At rest at the horizontal, the holding voltage m l g R / (n k_M) of the period's mass holds the arm exactly.
    for mass in [LOAD_MIN, LOAD_MAX] {
        let hold = plant.arm(mass).unwrap().holding_voltage(0.0);
        let mut s = LoadedState::at_rest(0.0, LoadSchedule::constant(mass));
        plant.step(&mut s, hold).unwrap();
        assert_eq!(s.arm, ArmState::at_rest(0.0), "{mass} kg");
    }
    let mut bad = LoadedState::at_rest(0.0, LoadSchedule::constant(-1.0));
    assert!(
        plant
            .step(&mut bad, 0.0)
            .unwrap_err()
            .to_string()
            .contains("mass")
    );
    assert_eq!(bad.periods, 0, "a refused step leaves the clock");
}

#[test]
fn the_cases_and_the_training_loads_are_determined_by_their_seeds_and_held_out() {
    let (a, b) = (
        ArmLoadTask::standard().unwrap(),
        ArmLoadTask::standard().unwrap(),
    );
    let ts = a.arm_task().config().control_period;
    for set in [SetName::Tuning, SetName::Test] {
        assert_eq!(a.set(set), b.set(set));
        assert_eq!(a.cases(set), a.arm_task().set(set).len());
        for c in a.set(set) {
            let n = c.reference.steps(ts) as u64;
            let l = c.load;
            assert!(
                (LOAD_MIN..LOAD_MAX).contains(&l.before) && (LOAD_MIN..LOAD_MAX).contains(&l.after)
            );
            assert!(l.at >= n / 4 && l.at <= 3 * n / 4, "{l:?} over {n}");
        }
    }
    let loads = |set| a.set(set).iter().map(|c| c.load.before).collect::<Vec<_>>();
    let tuning = loads(SetName::Tuning);
    assert!(
        loads(SetName::Test).iter().all(|m| !tuning.contains(m)),
        "test loads are held out"
    );
    let fixed = a.case(Case::Fixed);
    assert_eq!((fixed.load.before, fixed.load.after), (10.0, LOAD_MAX));
    // Training: the same seed gives the same periods; each episode ends at the time limit with new loads.
    let drive = |seed: u64| {
        let mut e = a.start(seed);
        let mut trace = Vec::new();
        let mut schedules = vec![e.state.load];
        for k in 0..3 * EPISODE_PERIODS {
            let p = a.step(&mut e, (k % 17) as usize).unwrap();
            trace.push((
                p.reward.to_bits(),
                e.state.arm.theta.to_bits(),
                e.values.clone(),
            ));
            assert_eq!(
                p.end == End::TimeLimit,
                (k + 1) % EPISODE_PERIODS == 0,
                "period {k}"
            );
            if p.end != End::Continues {
                a.reset(&mut e);
                assert_eq!((e.state.periods, e.state.arm.omega), (0, 0.0));
                schedules.push(e.state.load);
            }
        }
        assert!(schedules.windows(2).all(|w| w[0] != w[1]));
        assert!(
            schedules
                .iter()
                .all(|l| l.at >= EPISODE_PERIODS / 4 && l.at <= 3 * EPISODE_PERIODS / 4)
        );
        trace
    };
    assert_eq!(drive(5), drive(5));
    assert_ne!(a.start(5).state.load, a.start(6).state.load);
    let err = ArmLoadTask::new(TaskConfig::paper(), [5.0, 1.0])
        .err()
        .unwrap();
    assert!(err.to_string().contains("range"), "{err}");
}

#[test]
fn the_fixed_controllers_order_as_designed_and_all_beat_doing_nothing() {
    let task = ArmLoadTask::quick().unwrap();
    let tuned = task.tuned().unwrap();
    assert!(
        tuned.range_plant_steps
            >= tuned.range_search.evaluations * task.cases_periods(SetName::Tuning)
                - task.cases_periods(SetName::Tuning)
    );
    let score = |f: Fixed| task.fixed_mse(f, SetName::Tuning).unwrap();
    let (zn, nominal, range, rhc) = (
        score(Fixed::ZnPid),
        score(Fixed::NominalPid),
        score(Fixed::RangePid),
        score(Fixed::Rhc),
    );
    assert_eq!(task.baseline(SetName::Tuning).unwrap(), nominal);
    assert!(
        mean(&range) <= mean(&nominal),
        "the range search starts at the nominal gains"
    );
    let none = task.set_mse(SetName::Tuning, |_| Ok(Zero)).unwrap();
    for i in 0..none.len() {
        assert!(
            rhc[i] < nominal[i] && rhc[i] < range[i],
            "case {i}: the bound {} against {} and {}",
            rhc[i],
            nominal[i],
            range[i]
        );
        for (name, s) in [("zn", &zn), ("nominal", &nominal), ("range", &range)] {
            assert!(
                s[i] < none[i],
                "case {i}: {name} {} against no voltage {}",
                s[i],
                none[i]
            );
        }
    }
    // The test set is scored too (only reported).
    assert_eq!(
        task.fixed_mse(Fixed::RangePid, SetName::Test)
            .unwrap()
            .len(),
        task.cases(SetName::Test)
    );
}

/// `agent` trained uninterrupted for `iterations` periods and the same run stopped at `stops`, written, read
/// back and continued: the same saved state and greedy policy; `other`'s identity refuses the checkpoint.
/// Returns the mean tuning score.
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
        .prefix(&format!("task-armload-{name}-"))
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
fn cl_and_a_users_q_agent_train_across_loads_and_resume_exactly() {
    let task = ArmLoadTask::quick().unwrap();
    let other = ArmLoadTask::new(task.arm_task().config().clone(), [LOAD_MIN, 20.0]).unwrap();
    let seeds = run_seeds(2005, 0);
    let n = 60 * EPISODE_PERIODS;
    let cl = cl_agent(&task, &LearnerConfig::recommended(), seeds).unwrap();
    let cl = resumes_exactly(
        &task,
        &other,
        || cl.clone(),
        &[1, 399, 400, 12_345],
        n,
        "cl",
    );
    let q = || Values(table_q(3, &table_q::ARM, 17));
    let q = resumes_exactly(&task, &other, q, &[777, 8_000], n, "q");
    let none = mean(&task.set_mse(SetName::Tuning, |_| Ok(Zero)).unwrap());
    assert!(
        cl < none && q < none,
        "both learn to hold the arm up: CL {cl}, Q {q}, no voltage {none}"
    );
    let mut saved = task.save_episode(&task.start(3));
    saved.state.load.after = 100.0;
    let err = task.restore_episode(saved).unwrap_err().to_string();
    assert!(err.contains("episode"), "{err}");
}

#[test]
fn the_comparison_scores_cl_and_q_at_their_checkpoints() {
    let task = ArmLoadTask::quick().unwrap();
    let at = checkpoints(8_000, 2);
    let seeds = run_seeds(7, 1);
    let cl = cl_agent(&task, &LearnerConfig::recommended(), seeds).unwrap();
    let cl: LearnerRun<_> = drive(
        Run::new(&task, cl, seeds.reference_seed).unwrap(),
        ("cl", 1),
        &at,
        SetName::Test,
    )
    .unwrap();
    let q = Values(table_q(seeds.learner_seed, &table_q::ARM, 17));
    let q = drive(
        Run::new(&task, q, seeds.reference_seed).unwrap(),
        ("q", 1),
        &at,
        SetName::Test,
    )
    .unwrap();
    let baseline = task.baseline(SetName::Test).unwrap();
    for run in [&cl, &q] {
        assert_eq!(run.scores.curve.len(), 2);
        assert!(run.scores.curve.iter().all(|c| c.len() == baseline.len()));
        assert_eq!(run.scores.tuning.len(), task.cases(SetName::Tuning));
        assert!(run.test_mse().iter().all(|m| m.is_finite() && *m > 0.0));
    }
    assert_eq!(q.scores.memory.kind, MemoryKind::Cells);
    assert!(cl.scores.memory.count > 0 && q.scores.memory.count > 0);
}
