//! The memoised greedy evaluation is exactly the unmemoised one: every trace row and MSE, on the Figure 2
//! reference and on every held-out reference, with one memo shared across the references in turn.

use arm_task::config::TaskConfig;
use arm_task::control::Greedy;
use arm_task::reference::SetName;
use arm_task::rng::run_seeds;
use arm_task::task::{Evaluation, Task};
use arm_task::training::TrainingRun;
use cl_core::{GreedyMemo, Learner, LearnerConfig};

/// Every reference of the task: the Figure 2 reference, then the tuning and the test sets.
fn references(task: &Task) -> Vec<&arm_task::reference::Reference> {
    std::iter::once(task.reference())
        .chain(task.set(SetName::Tuning))
        .chain(task.set(SetName::Test))
        .collect()
}

/// Each reference evaluated with a policy that keeps no action (every query asks the learner).
fn unmemoised(task: &Task, learner: &Learner) -> Vec<Evaluation> {
    references(task)
        .into_iter()
        .map(|r| {
            let memo = GreedyMemo::with_capacity(learner, 0);
            task.evaluate_on(r, &mut Greedy::with_memo(task.control(), memo))
                .unwrap()
        })
        .collect()
}

#[test]
fn one_memo_over_every_reference_gives_the_unmemoised_evaluations_bit_for_bit() {
    let task = Task::new(TaskConfig::paper()).unwrap();
    for (config, iterations) in [
        (LearnerConfig::recommended(), 4_000),
        (LearnerConfig::paper(), 2_000),
        (LearnerConfig::compact(), 3_000),
    ] {
        let mut run = TrainingRun::new(&task, &config, run_seeds(2005, 1)).unwrap();
        for _ in 0..iterations {
            run.iterate().unwrap();
        }
        let learner = run.learner();
        let expected = unmemoised(&task, learner);
        let mut greedy = Greedy::new(task.control(), learner);
        let shared: Vec<Evaluation> = references(&task)
            .into_iter()
            .map(|r| task.evaluate_on(r, &mut greedy).unwrap())
            .collect();
        assert_eq!(shared.len(), 15);
        for (k, (a, b)) in shared.iter().zip(&expected).enumerate() {
            assert_eq!(a, b, "reference {k} after {iterations} iterations");
            assert_eq!(a.mse.to_bits(), b.mse.to_bits(), "reference {k}");
        }
        let memo = greedy.memo();
        let queries = shared.iter().map(|e| e.trace.len() as u64 - 1).sum::<u64>();
        assert_eq!(memo.hits() + memo.misses(), queries);
        assert_eq!(memo.misses(), memo.len() as u64);
        assert!(
            memo.hits() > memo.misses(),
            "the references share situations: {} hits, {} misses",
            memo.hits(),
            memo.misses()
        );
        // A small memo that fills up still answers exactly.
        let small = GreedyMemo::with_capacity(learner, 50);
        let mut greedy = Greedy::with_memo(task.control(), small);
        for (r, b) in references(&task).into_iter().zip(&expected) {
            assert_eq!(&task.evaluate_on(r, &mut greedy).unwrap(), b);
        }
        assert_eq!(greedy.memo().len(), 50);
    }
}
