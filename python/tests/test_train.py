"""Training and evaluation inside Rust: `Learner.train` is the harness's training loop, `Learner.evaluate` and
`Learner.evaluate_set` its evaluation loop with the greedy policy."""

import json
import pathlib

import pytest

import cl_control
from cl_control import Learner, arm_problem, arm_values
from cl_control import _native

REPORT = pathlib.Path(__file__).resolve().parents[2] / "docs" / "results" / "quick" / "report.json"


def arm_learner(config="recommended", seed=5):
    return Learner(**arm_problem(), config=config, seed=seed)


@pytest.mark.parametrize("config", ["recommended", "paper"])
def test_train_is_the_harness_training_loop(config):
    learner = arm_learner(config, seed=5)
    done, total, mean_reward = learner.train(1500, reference_seed=7)
    assert (done, total) == (1500, 1500) and mean_reward < 0.0
    harness, seconds = _native._harness_run(config, 1500, 5, 7)
    assert learner.to_json() == harness and seconds > 0.0


def test_successive_calls_continue_the_episode():
    whole = arm_learner()
    whole.train(1200, reference_seed=3)
    parts = arm_learner()
    assert parts.train(500, reference_seed=3)[:2] == (500, 500)
    assert parts.train(700, reference_seed=3)[:2] == (700, 1200)
    assert parts.to_json() == whole.to_json()


def test_another_reference_seed_starts_a_new_episode():
    a = arm_learner()
    a.train(300, reference_seed=1)
    assert a.train(300, reference_seed=2)[1] == 300
    b = arm_learner()
    b.train(300, reference_seed=1)
    b.train(300, reference_seed=1)
    assert a.to_json() != b.to_json()


def test_train_improves_on_the_untrained_learner_and_continues_after_load(tmp_path):
    learner = arm_learner()
    untrained = learner.evaluate().mse
    learner.train(20_000, reference_seed=0)
    assert learner.evaluate().mse < untrained
    learner.save(tmp_path / "rules.json")
    loaded = Learner.load(tmp_path / "rules.json", seed=9)
    assert loaded.evaluate().mse == learner.evaluate().mse
    assert loaded.train(100)[1] == 100


def test_evaluate_is_the_environments_greedy_episode():
    learner = arm_learner()
    learner.train(3000)
    env = cl_control.ArmTracking()
    obs, _ = env.reset(options={"reference": "test", "index": 2})
    errors = []
    for _ in range(env.steps):
        obs, _, _, truncated, info = env.step(learner.greedy(arm_values(obs)))
        errors.append(info["position_error"])
    result = learner.evaluate("test", index=2)
    assert result.mse == pytest.approx(sum(e * e for e in errors) / len(errors), rel=1e-12)
    assert [row[3] for row in result.trace[1:]] == errors


def test_evaluate_set_is_each_reference_evaluated():
    learner = arm_learner()
    learner.train(2000)
    count = cl_control.REFERENCE_SETS["tuning"][1]
    assert learner.evaluate_set("tuning") == [learner.evaluate("tuning", index=j).mse for j in range(count)]
    with pytest.raises(cl_control.ConfigError, match='reference set "train" is invalid'):
        learner.evaluate_set("train")


def test_a_learner_of_another_problem_is_refused():
    other = Learner([("x", 2, 0.0, 1.0)], ["a", "b"])
    with pytest.raises(cl_control.ProblemError, match="arm_problem"):
        other.train(10)
    with pytest.raises(cl_control.ProblemError, match="arm_problem"):
        other.evaluate()
    with pytest.raises(cl_control.ProblemError, match="arm_problem"):
        other.evaluate_set("test")


def test_train_arguments_are_bounded():
    learner = arm_learner()
    with pytest.raises(cl_control.ConfigError, match="iterations = -1 is out of range: must be an int in 0..=1000000000"):
        learner.train(-1)
    with pytest.raises(cl_control.ConfigError, match="iterations = 10000000000 is out of range"):
        learner.train(10**10)
    with pytest.raises(TypeError, match="iterations = 3.7 is invalid"):
        learner.train(3.7)
    with pytest.raises(cl_control.ConfigError, match="reference_seed = -2 is out of range"):
        learner.train(1, reference_seed=-2)
    assert learner.train(0) == (0, 0, 0.0)
    assert json.loads(learner.to_json())["rules"]
