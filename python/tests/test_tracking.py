"""The tracking environments: Gymnasium's checker, determinism by seed, identity with the Rust tasks' evaluation and
training loops, and the fixed controllers' scores."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import cl_control
from cl_control import ArmVariableLoad, TwoLinkTracking

ENVS = {"armload": ArmVariableLoad, "twolink": TwoLinkTracking}


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("env_id", ["cl_control/ArmVariableLoad-v0", "cl_control/TwoLinkTracking-v0"])
def test_passes_gymnasiums_checker(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)


def test_spaces_are_the_tasks():
    a = ArmVariableLoad()
    assert a.action_space == gym.spaces.Discrete(17)
    assert a.inputs == [-48.0 + 6.0 * k for k in range(17)]
    np.testing.assert_array_equal(a.observation_space.high, [np.pi / 2, 5.0, 0.0025])
    assert (a.periods, a.training_periods, a.period) == (400, 400, 0.05)
    assert a.sets == {"tuning": 4, "test": 10} and ArmVariableLoad("quick").sets == {"tuning": 2, "test": 3}
    t = TwoLinkTracking()
    assert t.action_space == gym.spaces.Discrete(25)
    assert (t.inputs[0], t.inputs[12], t.inputs[24], t.inputs[8]) == ((-24.0, -6.0), (0.0, 0.0), (24.0, 6.0), (-8.0, 1.5))
    np.testing.assert_array_equal(t.observation_space.low, [-np.pi, -5.0, -0.05, -np.pi, -5.0, -0.05])
    assert (t.periods, t.period) == (1000, 0.01)
    assert cl_control.tracking_sets("armload", "quick") == {"tuning": 2, "test": 3}


def rollout(env, actions, **reset):
    obs, info = env.reset(**reset)
    out = [(obs, 0.0, False, False, info)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        assert env.observation_space.contains(obs)
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return out


@pytest.mark.parametrize("name", ENVS)
def test_same_seed_same_trajectory_and_different_seeds_differ(name):
    env = ENVS[name]()
    actions = np.random.default_rng(0).integers(0, env.action_space.n, size=300)
    a = rollout(ENVS[name](), actions, seed=5)
    b = rollout(ENVS[name](), actions, seed=5)
    c = rollout(ENVS[name](), actions, seed=6)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert np.array_equal(x[0], y[0]) and x[1] == y[1] and x[2:4] == y[2:4]
        assert np.array_equal(x[4]["state"], y[4]["state"])
    # The references (and for the arm the loads) differ: the arm starts at rest on the reference either way.
    assert any(not np.array_equal(x[0], y[0]) for x, y in zip(a, c))


@pytest.mark.parametrize("name", ENVS)
def test_unseeded_resets_are_the_training_runs_next_episodes_and_cases_do_not_draw(name):
    e1, e2 = ENVS[name](), ENVS[name]()
    _, first = e1.reset(seed=9)
    e2.reset(seed=9)
    e2.reset(options={"start": "test", "index": 3})
    e2.step(0)
    _, i1 = e1.reset()
    _, i2 = e2.reset()
    assert i1["start"] == i2["start"] == "next" and e2.periods == e2.training_periods
    r1, r2 = rollout(e1, [1] * 50), rollout(e2, [1] * 50)
    assert all(np.array_equal(x[4]["state"], y[4]["state"]) and x[1] == y[1] for x, y in zip(r1, r2))
    _, again = e1.reset(options={"start": 9})
    assert np.array_equal(again["state"], first["state"]) and again["start"] == 9


CASES = [
    ("armload", ("tuning", 1), "quick"),
    ("armload", "fixed", "quick"),
    ("armload", ("test", 9), "standard"),
    ("twolink", ("test", 2), "quick"),
    ("twolink", "fixed", "quick"),
    ("twolink", ("tuning", 3), "standard"),
]


@pytest.mark.parametrize("name,case,variant", CASES)
def test_case_episode_is_the_rust_evaluation_of_the_same_actions(name, case, variant):
    """An episode on a case visits the states and position errors the Rust task's evaluation loop sees for the same
    actions, bit for bit, lasts the evaluation's periods, and the mean of its squared errors is the task's score."""
    env = ENVS[name](variant)
    start = {"start": case} if isinstance(case, str) else {"start": case[0], "index": case[1]}
    env.reset(options=start)
    steps = env.periods
    # A policy that holds each random action for a while, so that the arm moves far from rest.
    rng = np.random.default_rng(7)
    actions = list(np.repeat(rng.integers(0, env.action_space.n, size=steps // 10 + 1), 10)[:steps])
    out = rollout(env, actions, options=start)
    rust = cl_control.tracking_replay(name, actions, case, variant=variant)
    assert len(out) - 1 == steps == len(rust.states)
    assert [info["state"].tolist() for *_, info in out[:-1]] == rust.states
    assert [info["position_errors"].tolist() for *_, info in out[:-1]] == rust.position_errors
    assert out[-1][3] and not any(tr for *_, tr, _ in out[:-1]) and not any(t for _, _, t, _, _ in out)
    score = np.mean([info["squared_error"] for *_, info in out[1:]])
    assert score == pytest.approx(rust.score, rel=1e-12)
    assert max(abs(e) for *_, info in out for e in info["position_errors"]) > 0.1
    with pytest.raises(cl_control.SimulationError, match="call reset"):
        env.step(0)


@pytest.mark.parametrize("name", ENVS)
def test_episodes_from_a_seed_are_the_rust_training_loops(name):
    """Stepping the environment from ``reset(seed=s)``, with a ``reset()`` after each end, gives the rewards, ends,
    observations and states of the harness's training loop (``learning_task::Run``) of seed ``s`` playing the same
    actions."""
    env = ENVS[name]()
    n = env.action_space.n
    rng = np.random.default_rng(11)
    actions = list(np.repeat(rng.integers(0, n, size=env.training_periods // 4 + 1), 10)[: 2 * env.training_periods + 150])
    (rust_obs, rust_state), rust = cl_control._native.tracking_training(name, 21, [int(a) for a in actions])
    obs, info = env.reset(seed=21)
    assert obs.tolist() == rust_obs and info["state"].tolist() == rust_state
    ends = 0
    for a, (reward, terminal, time_limit, r_obs, r_state) in zip(actions, rust):
        obs, r, terminated, truncated, info = env.step(a)
        assert (r, terminated, truncated) == (reward, terminal, time_limit)
        if terminated or truncated:
            ends += 1
            obs, info = env.reset()
        assert obs.tolist() == r_obs and info["state"].tolist() == r_state
    assert ends == 2


@pytest.mark.parametrize("name", ENVS)
def test_reward_and_observation_are_the_errors(name):
    env = ENVS[name]()
    obs, info = env.reset(seed=4)
    low, high = env.observation_space.low, env.observation_space.high
    rng = np.random.default_rng(2)
    for a in rng.integers(0, env.action_space.n, size=200):
        obs, reward, _, _, info = env.step(a)
        e = info["position_errors"]
        assert reward == -np.sum(np.abs(e)) if name == "twolink" else reward == -abs(e[0])
        np.testing.assert_array_equal(obs[::3], np.clip(e, low[::3], high[::3]))
        assert info["squared_error"] == pytest.approx(float(np.sum(e * e)), rel=1e-15)


def test_the_load_steps_once_in_each_training_episode_within_its_range():
    env = ArmVariableLoad()
    for seed in (1, 2):
        out = rollout(env, [8] * 400, seed=seed)
        masses = [info["state"][2] for *_, info in out[:-1]]
        changes = [k for k in range(1, len(masses)) if masses[k] != masses[k - 1]]
        assert len(out) == 401 and out[-1][3]
        assert all(2.0 <= m <= 30.0 for m in masses) and len(changes) <= 1
        assert not changes or 100 <= changes[0] <= 300
    out = rollout(env, [8] * 2000, options={"start": "fixed"})
    masses = [info["state"][2] for *_, info in out]
    assert masses[0] == 10.0 and masses[-1] == 30.0 and len(out) - 1 == 1350


@pytest.mark.parametrize("name", ENVS)
def test_fixed_controllers_scores_are_the_rust_tasks_and_order_as_the_task_says(name):
    fixed = cl_control.tracking_controllers(name)
    assert fixed.baseline in fixed.names and fixed.reference in fixed.names
    scores = {f: cl_control.tracking_fixed(name, f, "tuning", "quick") for f in fixed.names}
    assert cl_control.tracking_baseline(name, "tuning", "quick") == scores[fixed.baseline]
    sets = cl_control.tracking_sets(name, "quick")
    idle = [cl_control.tracking_replay(name, [], ("tuning", j), "quick").score for j in range(sets["tuning"])]
    assert all(len(s) == sets["tuning"] for s in scores.values())
    assert all(r < b < i for r, b, i in zip(scores[fixed.reference], scores[fixed.baseline], idle))
    assert len(cl_control.tracking_fixed(name, fixed.reference, "test", "quick")) == sets["test"]


def test_bad_arguments_are_clear_errors():
    env = TwoLinkTracking("quick")
    with pytest.raises(cl_control.SimulationError, match="call reset"):
        env.step(0)
    with pytest.raises(ValueError, match="options\\['start'\\] = 'bogus' is invalid"):
        env.reset(options={"start": "bogus"})
    with pytest.raises(ValueError, match="options\\['index'\\] = 3 is out of range for the test set: must be an int in 0..=2 \\(3 cases\\)"):
        env.reset(options={"start": "test", "index": 3})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"load": 3})
    env.reset(seed=1)
    with pytest.raises(cl_control.SimulationError, match="action = 25 is out of range: must be an int in 0..=24"):
        env.step(25)
    with pytest.raises(TypeError, match="a float is not rounded"):
        env.step(1.0)
    with pytest.raises(ValueError, match="variant 'fast' is invalid"):
        ArmVariableLoad("fast")
    core = cl_control._native.ArmLoadCore()
    with pytest.raises(cl_control.ConfigError, match="needs a seed first"):
        core.reset(None)
    with pytest.raises(cl_control.ConfigError, match="start index = 4 is out of range: must be an int in 0..=3 for the tuning set"):
        core.reset(("tuning", 4))
    with pytest.raises(cl_control.ConfigError, match="variant \"fast\" is invalid"):
        cl_control._native.TwoLinkCore("fast")
    with pytest.raises(cl_control.ConfigError, match="task 'acrobot' is invalid"):
        cl_control.tracking_controllers("acrobot")
    with pytest.raises(cl_control.ConfigError, match="controller.*\"pid\".*one of \\[\"pid-zn\", \"pid-tuned\", \"computed-torque\"\\]"):
        cl_control.tracking_fixed("twolink", "pid", "tuning", "quick")
    with pytest.raises(cl_control.ConfigError, match="set \"train\" is invalid"):
        cl_control.tracking_fixed("twolink", "pid-zn", "train", "quick")
    with pytest.raises(cl_control.ConfigError, match="actions holds 413 actions: an evaluation of this case lasts 412 periods"):
        cl_control.tracking_replay("armload", [0] * 413, "fixed", "quick")
    with pytest.raises(cl_control.ConfigError, match="action = 17 is out of range"):
        cl_control.tracking_replay("armload", [17], "fixed", "quick")
    with pytest.raises(cl_control.ConfigError, match="an evaluation runs on"):
        cl_control.tracking_replay("twolink", [0], 3, "quick")
    with pytest.raises(cl_control.ConfigError, match="task \"acrobot\" is invalid"):
        cl_control._native.tracking_replay("acrobot", [0], "fixed")
    with pytest.raises(cl_control.ConfigError, match=f"seed = {2**64} is out of range"):
        cl_control._native.tracking_training("twolink", 2**64, [])
    with pytest.raises(TypeError, match="action = 1.5 is invalid"):
        cl_control._native.tracking_training("armload", 0, [1, 1.5])
    (obs, state), rows = cl_control._native.tracking_training("armload", 2**64 - 1, [])
    assert len(obs) == 3 and len(state) == 3 and rows == []
