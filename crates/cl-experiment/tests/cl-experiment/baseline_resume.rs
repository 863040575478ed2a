//! A learning baseline's run resumes exactly from its checkpoint file: Q-learning and SARSA(λ) stopped, written,
//! read back and continued end in the state (table or weights and traces, generator, stream, arm) and give the
//! evaluation of the uninterrupted run; a corrupt or foreign checkpoint is refused naming what is wrong.

use arm_task::config::TaskConfig;
use arm_task::task::Task;
use bench_base::error::BenchError;
use cl_core::LearnerConfig;
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::Values;
use cl_experiment::baseline_agents::{QAgent, QTuning, SarsaAgent, SarsaTuning, Shared};
use cl_experiment::run_file::{self, read_checkpoint, write_checkpoint};
use control_traits::Agent;
use learning_task::{Case, Run};

const ITERATIONS: u64 = 1_500;
const REFERENCE_SEED: u64 = 11;

fn q_agent(task: &Task) -> QAgent {
    let config = QAgent::config(Shared::of(&LearnerConfig::recommended()), QTuning::CHOSEN);
    QAgent::new(task.config(), config, 5).unwrap()
}

fn sarsa_agent(task: &Task) -> SarsaAgent {
    let shared = Shared::of(&LearnerConfig::recommended());
    let (config, inputs) = SarsaAgent::config(task.config(), shared, SarsaTuning::CHOSEN).unwrap();
    SarsaAgent::new(config, inputs, usize::from(task.config().actions), 5).unwrap()
}

/// The run of `agent` uninterrupted, and stopped at each of `stops`, written, read back and continued.
fn whole_and_sliced<A>(task: &Task, agent: impl Fn(&Task) -> A, stops: &[u64], name: &str)
where
    A: Agent<[f64], Action = usize, Error = BenchError> + Resumable<Task>,
{
    let mut whole = Run::new(task, Values(agent(task)), REFERENCE_SEED).unwrap();
    for _ in 0..ITERATIONS {
        whole.iterate().unwrap();
    }
    let dir_guard = tempfile::Builder::new()
        .prefix(&format!("cl-baseline-resume-{name}-"))
        .tempdir()
        .unwrap();
    let dir = dir_guard.path().join("scratch");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.checkpoint.json");
    let mut run = Run::new(task, Values(agent(task)), REFERENCE_SEED).unwrap();
    for &stop in stops.iter().chain([&ITERATIONS]) {
        while run.done() < stop {
            run.iterate().unwrap();
        }
        if stop < ITERATIONS {
            write_checkpoint(&run, &path).unwrap();
            run = read_checkpoint(task, &path).unwrap();
        }
    }
    assert_eq!(
        run_file::save(&run),
        run_file::save(&whole),
        "{name}: the resumed run's state is the uninterrupted one's"
    );
    let (a, b) = (
        run.evaluate(&[Case::Fixed]).unwrap().remove(0),
        whole.evaluate(&[Case::Fixed]).unwrap().remove(0),
    );
    assert_eq!(
        a.mse.to_bits(),
        b.mse.to_bits(),
        "{name}: the same greedy policy"
    );
    // A flipped byte breaks the seal; a checkpoint of another task is refused naming the task.
    let text = std::fs::read_to_string(&path).unwrap();
    let flipped = text.replacen("\"done\":", "\"done\" :", 1);
    std::fs::write(&path, flipped).unwrap();
    let err = read_checkpoint::<Task, Values<A>>(task, &path)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("run.checkpoint.json"), "{name}: {err}");
    std::fs::write(&path, text).unwrap();
    let mut other = TaskConfig::paper();
    other.control_period = 0.04;
    let other = Task::new(other).unwrap();
    let err = read_checkpoint::<Task, Values<A>>(&other, &path)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("`task`"), "{name}: {err}");
}

#[test]
fn q_learning_resumes_exactly_from_its_checkpoint() {
    let task = Task::new(TaskConfig::paper()).unwrap();
    whole_and_sliced(&task, q_agent, &[1, 700], "q");
}

#[test]
fn sarsa_resumes_exactly_from_its_checkpoint() {
    let task = Task::new(TaskConfig::paper()).unwrap();
    whole_and_sliced(&task, sarsa_agent, &[333, 1_000], "sarsa");
}
