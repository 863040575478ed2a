"""The Learner: a known-answer problem, persistence, determinism and the errors."""

import json

import pytest

import cl_control
from cl_control import Learner


def two_detector_learner(seed=42, config="recommended", **kw):
    return Learner([("x", 2, 0.0, 1.0), ("noise", 3, 0.0, 1.0)], ["low", "high"], config=config, seed=seed, **kw)


def train(learner, steps=2000):
    """Only `x` matters: action 1 pays in the upper half of x, action 0 in the lower half."""
    for t in range(steps):
        x = (t % 2) * 0.5 + 0.25
        values = [x, (t % 3) / 3.0]
        a = learner.select(values)
        learner.learn(values, a, 1.0 if (a == 1) == (x > 0.5) else 0.0, values)
    return learner


@pytest.mark.parametrize("config", ["paper", "recommended", "compact", "sample_efficient"])
def test_known_answer_problem(config):
    learner = train(two_detector_learner(config=config))
    assert learner.greedy([0.75, 0.5]) == 1
    assert learner.greedy([0.25, 0.5]) == 0
    assert learner.counters()["steps"] == 2000


def test_census_and_rules():
    learner = train(two_detector_learner())
    census = learner.census()
    rules = learner.rules()
    assert census["total"] == learner.rules_total() == len(rules)
    assert census["by_order"][1] == (2 + 3) * 2
    assert sum(census["by_detectors"].values()) == census["total"]
    best = max((r for r in rules if r["conditions"] == [("x", 1)] and r["action"] == 1), key=lambda r: r["n"])
    assert best["action_label"] == "high" and best["q"] > 0.5 and best["order"] == 1


def test_same_seed_same_learner():
    assert train(two_detector_learner(seed=3)).to_json() == train(two_detector_learner(seed=3)).to_json()


def test_save_load_round_trip(tmp_path):
    learner = train(two_detector_learner())
    path = tmp_path / "rules.json"
    learner.save(path)
    loaded = Learner.load(path, seed=7)
    assert loaded.to_json() == learner.to_json()
    assert json.loads(path.read_text())["format"] == "cl-core/rules"
    learner.seed(7)
    train(learner, 300)
    train(loaded, 300)
    assert loaded.to_json() == learner.to_json()


def test_overrides_apply():
    learner = two_detector_learner(
        overrides={"target": {"gamma": 0.5}, "selection": {"exploration": 0.0}}
    )
    config = learner.config()
    assert config["target"]["gamma"] == 0.5 and config["selection"]["exploration"] == 0.0
    # A section's other fields keep the named configuration's values.
    assert config["selection"]["min_samples"] == cl_control.Learner(
        [("x", 2, 0.0, 1.0)], ["a"]
    ).config()["selection"]["min_samples"]


def test_errors_carry_the_rust_messages():
    with pytest.raises(cl_control.ConfigError, match='unknown learner configuration "fast": must be one of paper, recommended, compact'):
        two_detector_learner(config="fast")
    with pytest.raises(cl_control.ConfigError, match="`target.gamma` = 1.5"):
        two_detector_learner(overrides={"target": {"gamma": 1.5}})
    with pytest.raises(cl_control.ConfigError, match="unknown field `gama`"):
        two_detector_learner(overrides={"target": {"gama": 0.5}})
    with pytest.raises(cl_control.ProblemError):
        Learner([("x", 2, 0.0, 1.0), ("x", 2, 0.0, 1.0)], ["a"])
    with pytest.raises(cl_control.ProblemError, match="exclusive pair names `y`, which is not a detector"):
        Learner([("x", 2, 0.0, 1.0)], ["a"], exclusive=[("x", "y")])
    with pytest.raises(cl_control.ProblemError, match="features"):
        Learner([("x", 0, 0.0, 1.0)], ["a"])
    learner = two_detector_learner()
    with pytest.raises(cl_control.LearnError, match="action index 5 is out of range: the problem has 2 actions"):
        learner.learn([0.1, 0.1], 5, 0.0, [0.1, 0.1])
    with pytest.raises(cl_control.LearnError, match="reward must be finite"):
        learner.learn([0.1, 0.1], 0, float("nan"), [0.1, 0.1])
    with pytest.raises(cl_control.ProblemError):
        learner.greedy([float("inf"), 0.1])
    with pytest.raises(cl_control.PersistError, match="rule file is not valid"):
        Learner.from_json(learner.to_json()[:-40])
    assert issubclass(cl_control.PersistError, cl_control.ClError)
    assert issubclass(cl_control.ClError, ValueError)


def test_learner_on_the_arm_problem():
    learner = Learner(**cl_control.arm_problem(), seed=1)
    env = cl_control.ArmTracking(steps=200)
    obs, _ = env.reset(seed=1)
    for _ in range(200):
        values = cl_control.arm_values(obs)
        a = learner.select(values)
        obs, reward, _, truncated, _ = env.step(a)
        learner.learn(values, a, reward, cl_control.arm_values(obs))
    assert truncated and learner.counters()["steps"] == 200


def test_rules_table_holds_the_rules_as_columns():
    learner = train(two_detector_learner())
    rules = learner.rules()
    table = learner.rules_table()
    assert set(table) == {
        "order", "action", "action_label", "detectors", "q", "e2", "n", "habituation", "feature.x", "feature.noise"
    }
    assert all(len(column) == len(rules) for column in table.values())
    for i, rule in enumerate(rules):
        for key in ("order", "action", "action_label", "detectors", "q", "e2", "n"):
            assert table[key][i] == rule[key], (i, key)
        features = dict(rule["conditions"])
        assert table["feature.x"][i] == features.get("x", -1)
        assert table["feature.noise"][i] == features.get("noise", -1)
    # Order-1 rules on `x` have no condition on `noise`; order-2 rules have both.
    assert {table["feature.noise"][i] for i in range(len(rules)) if table["detectors"][i] == "x"} == {-1}


def test_rules_table_as_a_structured_array():
    np = pytest.importorskip("numpy")
    learner = train(two_detector_learner())
    columns = learner.rules_table()
    table = learner.rules_table(structured=True)
    assert isinstance(table, np.ndarray) and table.shape == (learner.rules_total(),)
    assert list(table.dtype.names) == list(columns)
    for name, column in columns.items():
        assert table[name].tolist() == column, name
    best = table[(table["feature.x"] == 1) & (table["action"] == 1) & (table["order"] == 1)]
    assert best["q"].max() > 0.5
    assert table["q"].dtype == np.float64 and table["feature.x"].dtype == np.int32


def test_rules_table_of_a_fresh_learner():
    learner = Learner([("x", 2, 0.0, 1.0)], ["a", "b"])
    table = learner.rules_table()
    assert table["order"] == [1] * 4 and table["feature.x"] == [0, 0, 1, 1] and table["action_label"] == ["a", "b"] * 2
    assert table["n"] == [0] * 4
    assert learner.rules_table(structured=True)["detectors"].tolist() == ["x"] * 4
