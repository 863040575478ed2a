//! The pendulum, a user's task, through the harness's public API: the CL learner and a user's tabular Q-learning
//! agent train on it through the one training loop, stop, resume from a checkpoint file exactly, and are scored
//! against the task's baseline on its test starts by the comparison's `drive`.

use bench_base::error::BenchError;
use bench_base::rng::{BenchRng, run_seeds};
use cl_compare::{LearnerRun, Memory, MemoryKind, checkpoints, cl_agent, drive};
use cl_core::LearnerConfig;
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::{AgentMemory, Values};
use cl_experiment::run_file::{self, read_checkpoint, write_checkpoint};
use control_traits::{Agent, Controller, End, Transition};
use learning_task::{Case, LearningTask, Run, SetName, TaskAgent};
use rand::SeedableRng;
use rl_baselines::{LearningRate, QLearning, QLearningConfig, QLearningState, Successor};
use serde::{Deserialize, Serialize};
use task_pendulum::{Balance, Pd, Pendulum};

mod protocol;
mod sweep;

/// Episodes of training (100 periods each).
const EPISODES: u64 = 3_000;

/// A user's agent: tabular Q-learning over the 15 × 15 bins of the pendulum's two detectors.
#[derive(Clone, Debug)]
pub(crate) struct TableQ {
    q: QLearning,
    rng: BenchRng,
}

impl TableQ {
    pub(crate) fn new(seed: u64) -> Self {
        let config = QLearningConfig {
            discount: 0.9,
            epsilon: 0.1,
            rate: LearningRate::Constant(0.3),
            initial_value: 0.0,
        };
        Self {
            q: QLearning::new(15 * 15, 7, config).unwrap(),
            rng: BenchRng::seed_from_u64(seed),
        }
    }

    fn state(values: &[f64]) -> usize {
        let bin = |v: f64, lo: f64, hi: f64| {
            (((v - lo) / (hi - lo) * 15.0).floor() as i64).clamp(0, 14) as usize
        };
        bin(values[0], -0.6, 0.6) * 15 + bin(values[1], -3.0, 3.0)
    }
}

impl Controller<[f64]> for TableQ {
    type Action = usize;
    type Error = BenchError;
    fn act(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.greedy(Self::state(values))?)
    }
}

impl Agent<[f64]> for TableQ {
    fn explore(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.select(Self::state(values), &mut self.rng)?)
    }
    fn learn(&mut self, t: Transition<'_, [f64], usize>) -> Result<(), BenchError> {
        let next = match t.end {
            End::Terminal => Successor::Terminal,
            End::Continues | End::TimeLimit => Successor::Continue(Self::state(t.next)),
        };
        self.q
            .learn(Self::state(t.observation), t.action, t.reward, next)?;
        Ok(())
    }
}

/// The saved state of a [`TableQ`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct TableQState {
    q: QLearningState,
    rng: BenchRng,
}

impl Resumable<Balance> for TableQ {
    type State = TableQState;
    fn save(&self) -> TableQState {
        TableQState {
            q: self.q.state(),
            rng: self.rng.clone(),
        }
    }
    fn restore(_: &Balance, state: TableQState) -> Result<Self, BenchError> {
        Ok(Self {
            q: QLearning::from_state(state.q)?,
            rng: state.rng,
        })
    }
}

impl AgentMemory for TableQ {
    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Cells,
            count: self.q.cells() as u64,
            bytes: self.q.memory_bytes() as u64,
        }
    }
}

/// `agent` trained uninterrupted, and the same run stopped at each of `stops`, written, read back and continued:
/// both end in the same saved state and the same greedy policy.
fn resumes_exactly<A>(task: &Balance, agent: impl Fn() -> A, stops: &[u64], name: &str) -> f64
where
    A: TaskAgent + Resumable<Balance>,
    BenchError: From<A::PolicyError>,
    A::Error: std::fmt::Debug,
{
    let iterations = EPISODES * task_pendulum::PERIODS;
    let mut whole = Run::new(task, agent(), 9).unwrap();
    while whole.done() < iterations {
        whole.iterate().unwrap();
    }
    let dir_guard = tempfile::Builder::new()
        .prefix(&format!("task-pendulum-{name}-"))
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
    let cases: Vec<Case> = (0..task.cases(SetName::Test))
        .map(|i| Case::Held(SetName::Test, i))
        .collect();
    let (a, b) = (
        run.evaluate(&cases).unwrap(),
        whole.evaluate(&cases).unwrap(),
    );
    assert_eq!(a, b, "{name}: the same greedy policy");
    // A checkpoint of another pendulum is refused, naming the task.
    let other = Balance::new(Pendulum {
        damping: 0.2,
        ..Pendulum::standard()
    })
    .unwrap();
    let err = read_checkpoint::<Balance, A>(&other, &path)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("`task`"), "{name}: {err}");
    a.iter().map(|e| task.score(e)).sum::<f64>() / a.len() as f64
}

#[test]
fn the_cl_learner_and_a_users_agent_resume_exactly_and_learn_to_balance() {
    let task = Balance::new(Pendulum::standard()).unwrap();
    let seeds = run_seeds(2005, 0);
    let config = LearnerConfig::recommended();
    let cl = resumes_exactly(
        &task,
        || cl_agent(&task, &config, seeds).unwrap(),
        &[1, 12_345, 150_000],
        "cl",
    );
    let q = resumes_exactly(&task, || Values(TableQ::new(3)), &[777, 200_000], "q");
    let pd = task.baseline(SetName::Test).unwrap();
    let pd = pd.iter().sum::<f64>() / pd.len() as f64;
    let mut zero = Pd { kp: 0.0, kd: 0.0 };
    let fall = task
        .evaluate(Case::Fixed, &mut zero)
        .unwrap()
        .mean_square_angle;
    assert!(fall > 1.0, "without torque the pendulum falls: {fall}");
    assert!(
        cl < fall / 100.0 && q < fall / 100.0,
        "both learn to balance: CL {cl}, Q {q}, falling {fall}"
    );
    assert!(cl < 3.0 * pd, "CL comes near the PD law: {cl} against {pd}");
}

#[test]
fn the_comparison_scores_any_agent_on_the_users_task_at_its_checkpoints() {
    let task = Balance::new(Pendulum::standard()).unwrap();
    let at = checkpoints(50_000, 5);
    let seeds = run_seeds(7, 1);
    let cl = cl_agent(&task, &LearnerConfig::recommended(), seeds).unwrap();
    let cl: LearnerRun<_> = drive(
        Run::new(&task, cl, seeds.reference_seed).unwrap(),
        ("cl", 1),
        &at,
        SetName::Test,
    )
    .unwrap();
    let q = Values(TableQ::new(seeds.learner_seed));
    let q = drive(
        Run::new(&task, q, seeds.reference_seed).unwrap(),
        ("q", 1),
        &at,
        SetName::Test,
    )
    .unwrap();
    let pd = task.baseline(SetName::Test).unwrap();
    for run in [&cl, &q] {
        assert_eq!(run.scores.curve.len(), 5);
        assert!(run.scores.curve.iter().all(|c| c.len() == pd.len()));
        assert_eq!(run.scores.tuning.len(), task.cases(SetName::Tuning));
        assert_eq!(run.test_mse(), run.scores.curve[4].as_slice());
    }
    assert_eq!(q.scores.memory.kind, MemoryKind::Cells);
    assert!(cl.scores.memory.count > 0 && q.scores.memory.count > 0);
    // The ratio to the task's baseline on each test start, as the comparison computes it.
    let ratio: Vec<f64> = cl.test_mse().iter().zip(&pd).map(|(m, p)| m / p).collect();
    assert!(ratio.iter().all(|r| r.is_finite() && *r > 0.0), "{ratio:?}");
}
