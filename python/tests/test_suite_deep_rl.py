"""The suite's deep-RL benchmark scores a policy as the Rust suite scores its rows (no PyTorch needed)."""

import importlib.util
import json
import pathlib

import gymnasium as gym
import pytest

import cl_control

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "python" / "benchmarks" / "suite_deep_rl.py"


def script():
    spec = importlib.util.spec_from_file_location("suite_deep_rl", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def zero_input(env_id: str) -> int:
    """The action of no input (no voltage, torque or force) of a task's environment."""
    env = gym.make(env_id).unwrapped
    inputs = env.voltages if hasattr(env, "voltages") else env.inputs
    zero = [i for i, u in enumerate(inputs) if all(x == 0.0 for x in (u if isinstance(u, tuple) else (u,)))]
    assert len(zero) == 1, inputs
    return zero[0]


def test_every_task_of_the_suite_is_trained():
    assert set(script().TASKS) == {t.name for t in cl_control.suite_plan().tasks}


@pytest.mark.parametrize("task", [t.name for t in cl_control.suite_plan().tasks])
def test_no_input_scores_as_the_suites_row_of_it(task):
    """The policy of no input, scored by the benchmark on every test and tuning case, gives the committed full
    suite's row of no input on the task (its simple baseline or a classical row), to rounding."""
    bench = script()
    suite = json.loads((ROOT / "docs" / "results" / "suite" / "full" / "suite.json").read_text())
    result = next(t for t in suite["tasks"] if t["name"] == task)
    rows = [result["simple"], result["reference"], *result["classical"]]
    row = next(r for r in rows if r["name"] in ("no-voltage", "no-torque", "no-force"))
    action = zero_input(bench.TASKS[task].env)
    policy = lambda batch: [action] * len(batch)  # noqa: E731
    test = bench.scores(task, policy, "test")
    assert test == pytest.approx(row["test"], rel=1e-12)
    tuning = bench.scores(task, policy, "tuning")
    assert sum(tuning) / len(tuning) == pytest.approx(row["mean_tuning"], rel=1e-12)


def test_the_arm_takes_the_arm_comparisons_settings():
    bench = script()
    for method in ("dqn", "ppo"):
        name, used, dropped = bench.zoo_set("arm", method)
        assert name == bench.ARM_SET and not dropped
        assert bench.algorithm_arguments(used) == bench.ARM_SETTINGS[method]
        assert used["episode_steps"] == bench.ARM_EPISODE
