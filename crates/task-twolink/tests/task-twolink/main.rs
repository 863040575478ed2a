//! The two-link tracking task through the harness's public API: its references and seeds, its fixed
//! controllers against each other and against doing nothing, and the CL learner and a user's tabular Q agent
//! trained through the one training loop, stopped, resumed from checkpoint files exactly.

mod table_q;

use arm_task::rng::run_seeds;
use cl_compare::{LearnerRun, MemoryKind, checkpoints, cl_agent, drive};
use cl_core::LearnerConfig;
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::Values;
use cl_experiment::run_file::{self, ResumableTask, read_checkpoint, write_checkpoint};
use control_traits::{Controller, End};
use learning_task::{Case, LearningTask, Run, SetName, TaskAgent};
use plant_twolink::TwoLinkParams;
use table_q::table_q;
use task_twolink::BenchError;
use task_twolink::{
    EPISODE_PERIODS, Fixed, TwoLinkObservation, TwoLinkTask, reference_acceleration,
};

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// No torque at all: the arm falls.
struct HoldNothing;

impl Controller<TwoLinkObservation> for HoldNothing {
    type Action = [f64; 2];
    type Error = BenchError;
    fn act(&mut self, _: &TwoLinkObservation) -> Result<[f64; 2], BenchError> {
        Ok([0.0, 0.0])
    }
}

#[test]
fn the_references_are_seeded_smooth_and_their_accelerations_are_the_derivative_of_their_velocities()
{
    let (a, b) = (
        TwoLinkTask::standard().unwrap(),
        TwoLinkTask::standard().unwrap(),
    );
    let ts = a.plant().period();
    for set in [SetName::Tuning, SetName::Test] {
        assert_eq!(a.set(set), b.set(set));
        assert!(a.cases(set) > 0);
    }
    assert_eq!((a.cases(SetName::Tuning), a.cases(SetName::Test)), (4, 10));
    let tuning = a.set(SetName::Tuning);
    assert!(a.set(SetName::Test).iter().all(|c| !tuning.contains(c)));
    let case = a.case(Case::Fixed);
    let r = &case.references[1];
    let h = 1e-5;
    for k in 0..case.steps(ts) {
        let t = k as f64 * ts + 0.003;
        let fd = (r.at(t + h).omega - r.at(t - h).omega) / (2.0 * h);
        let acc = reference_acceleration(r, t);
        assert!(
            (fd - acc).abs() < 1e-4 * (1.0 + acc.abs()),
            "t = {t}: {acc} against {fd}"
        );
    }
    let at = case.at(0.0);
    assert_eq!((at.q, at.qd), ([0.0, 0.0], [0.0, 0.0]));
    // Training: the same seed gives the same periods; the time limit cuts each episode; resets start on the references.
    let drive = |seed: u64| {
        let mut e = a.start(seed);
        let mut trace = Vec::new();
        for k in 0..2 * EPISODE_PERIODS {
            let p = a.step(&mut e, (k % 25) as usize).unwrap();
            trace.push((
                p.reward.to_bits(),
                e.state.q.map(f64::to_bits),
                e.values.map(f64::to_bits),
            ));
            assert_eq!(
                p.end == End::TimeLimit,
                (k + 1) % EPISODE_PERIODS == 0,
                "period {k}"
            );
            if p.end != End::Continues {
                a.reset(&mut e);
                assert_eq!(
                    (e.values[0], e.values[4], e.state.qd),
                    (0.0, 0.0, [0.0, 0.0])
                );
            }
        }
        trace
    };
    assert_eq!(drive(5), drive(5));
    assert_ne!(drive(5), drive(6));
    assert_eq!(
        (a.torques(24), a.torques(0), a.torques(12)),
        ([24.0, 6.0], [-24.0, -6.0], [0.0, 0.0])
    );
    let mut weak = TwoLinkParams::standard();
    weak.links[1].torque_limit = 5.0;
    let err = TwoLinkTask::new(TwoLinkTask::plant_of(weak).unwrap(), 3, [1, 1])
        .err()
        .unwrap();
    assert!(err.to_string().contains("torque_limit"), "{err}");
    assert_eq!(a.problem().num_actions(), 25);
}

#[test]
fn computed_torque_beats_the_tuned_joint_pids_which_beat_ziegler_nichols_and_doing_nothing() {
    let task = TwoLinkTask::quick().unwrap();
    let tuned = task.tuned().unwrap();
    assert!(
        tuned.objective[1] <= tuned.objective[0],
        "the search never ends worse than its start"
    );
    assert!(tuned.plant_steps > 0 && tuned.ultimate.iter().all(|u| u.ku > 0.0 && u.tu > 0.0));
    let score = |f: Fixed| task.fixed_mse(f, SetName::Tuning).unwrap();
    let (zn, pid, ctc) = (
        score(Fixed::ZnPid),
        score(Fixed::TunedPid),
        score(Fixed::ComputedTorque),
    );
    assert_eq!(task.baseline(SetName::Tuning).unwrap(), pid);
    let none = task.set_mse(SetName::Tuning, |_| Ok(HoldNothing)).unwrap();
    for i in 0..none.len() {
        assert!(
            ctc[i] < 0.1 * pid[i],
            "case {i}: computed torque {} against the PIDs {}",
            ctc[i],
            pid[i]
        );
        assert!(
            pid[i] < zn[i] && zn[i] < none[i],
            "case {i}: {} < {} < {}",
            pid[i],
            zn[i],
            none[i]
        );
    }
    assert_eq!(
        task.fixed_mse(Fixed::ComputedTorque, SetName::Test)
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
        .prefix(&format!("task-twolink-{name}-"))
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
fn cl_and_a_users_q_agent_train_and_resume_exactly_on_the_two_link_arm() {
    let task = TwoLinkTask::quick().unwrap();
    let mut params = TwoLinkParams::standard();
    params.links[1].mass = 1.5;
    let other = TwoLinkTask::new(TwoLinkTask::plant_of(params).unwrap(), 3, [2, 3]).unwrap();
    let seeds = run_seeds(2005, 0);
    let n = 30 * EPISODE_PERIODS;
    let cl = cl_agent(&task, &LearnerConfig::recommended(), seeds).unwrap();
    let cl = resumes_exactly(
        &task,
        &other,
        || cl.clone(),
        &[1, 999, 1000, 12_345],
        n,
        "cl",
    );
    let q = || Values(table_q(3, &table_q::TWOLINK, 25));
    let q = resumes_exactly(&task, &other, q, &[777, 20_000], n, "q");
    // The budget (5 simulated minutes) is far too small to track: the scores are only finite and within the
    // wrapped errors' bound, 2 π² (`docs/experiments.md` has longer runs).
    let bound = 2.0 * std::f64::consts::PI.powi(2);
    for s in [cl, q] {
        assert!(s.is_finite() && s > 0.0 && s <= bound, "{s}");
    }
    let mut saved = task.save_episode(&task.start(3));
    saved.q[0] = f64::NAN;
    let err = task.restore_episode(saved).unwrap_err().to_string();
    assert!(err.contains("episode"), "{err}");
}

#[test]
fn the_comparison_scores_cl_and_q_at_their_checkpoints() {
    let task = TwoLinkTask::quick().unwrap();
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
    let q = Values(table_q(seeds.learner_seed, &table_q::TWOLINK, 25));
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
