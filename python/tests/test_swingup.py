"""The swing-up environments: Gymnasium's checker, determinism by seed, and identity with the Rust tasks."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import cl_control
from cl_control import CartPoleSwingUp, PendulumSwingUp

ENVS = {"pendulum": PendulumSwingUp, "cartpole": CartPoleSwingUp}


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("env_id", ["cl_control/PendulumSwingUp-v0", "cl_control/CartPoleSwingUp-v0"])
def test_passes_gymnasiums_checker(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)


def test_spaces_are_the_tasks():
    p = PendulumSwingUp()
    assert p.action_space == gym.spaces.Discrete(5)
    assert p.inputs == [-2.0, -1.0, 0.0, 1.0, 2.0]
    np.testing.assert_array_equal(p.observation_space.high, [1.0, 1.0, 16.0])
    assert (p.periods, p.period) == (200, 0.05)
    c = CartPoleSwingUp()
    assert c.action_space == gym.spaces.Discrete(5)
    assert c.inputs == [-10.0, -5.0, 0.0, 5.0, 10.0]
    np.testing.assert_array_equal(c.observation_space.low, [-4.8, -12.0, -1.0, -1.0, -30.0])
    assert (c.periods, c.period) == (500, 0.02)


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
    actions = np.random.default_rng(0).integers(0, 5, size=150)
    a = rollout(ENVS[name](), actions, seed=5)
    b = rollout(ENVS[name](), actions, seed=5)
    c = rollout(ENVS[name](), actions, seed=6)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert np.array_equal(x[0], y[0]) and x[1] == y[1] and x[2:4] == y[2:4]
    assert not np.array_equal(a[0][0], c[0][0])


@pytest.mark.parametrize("name", ENVS)
def test_unseeded_resets_are_the_training_runs_next_starts_and_held_starts_do_not_draw(name):
    e1, e2 = ENVS[name](), ENVS[name]()
    first, _ = e1.reset(seed=9)
    e2.reset(seed=9)
    e2.reset(options={"start": "test", "index": 3})
    o1, i1 = e1.reset()
    o2, i2 = e2.reset()
    assert np.array_equal(o1, o2) and i1["start"] == "next" and not np.array_equal(o1, first)
    again, info = e1.reset(options={"start": 9})
    assert np.array_equal(again, first) and info["start"] == 9


@pytest.mark.parametrize("name", ENVS)
def test_held_out_episode_is_the_rust_evaluation_of_the_same_actions(name):
    """An episode from a held-out start visits the states the Rust task's evaluation loop sees for the same actions,
    and its return is -periods times the task's mean cost (the score the baseline is compared with)."""
    env = ENVS[name]()
    actions = list(np.random.default_rng(7).integers(0, 5, size=env.periods))
    out = rollout(env, actions, options={"start": "tuning", "index": 2})
    rust = cl_control.swingup_replay(name, actions, ("tuning", 2))
    states = [info["state"].tolist() for *_, info in out]
    assert states[: len(rust.states)] == rust.states
    assert len(out) - 1 == len(rust.states)
    ret = sum(r for _, r, *_ in out)
    assert -ret / env.periods == pytest.approx(rust.mean_cost, rel=1e-12)
    assert out[-1][3] == (len(out) - 1 == env.periods and not out[-1][2])


@pytest.mark.parametrize("name", ENVS)
def test_episodes_from_a_seed_are_the_rust_training_loops(name):
    """Stepping the environment from ``reset(seed=s)``, with a ``reset()`` after each end, gives the rewards, ends and
    states of the harness's training loop (``learning_task::Run``) of seed ``s`` playing the same actions."""
    rng = np.random.default_rng(11)
    actions = [4] * 150 + [2] * 600 + list(rng.integers(0, 5, size=400))
    rust_first, rust = cl_control._native.swingup_training(name, 21, actions)
    env = ENVS[name]()
    obs, info = env.reset(seed=21)
    assert info["state"].tolist() == rust_first
    ends = {"terminated": 0, "truncated": 0}
    for a, (reward, terminal, time_limit, state) in zip(actions, rust):
        obs, r, terminated, truncated, info = env.step(a)
        assert (r, terminated, truncated) == (reward, terminal, time_limit)
        if terminated or truncated:
            ends["terminated" if terminated else "truncated"] += 1
            obs, info = env.reset()
        assert info["state"].tolist() == state
        assert env.observation_space.contains(obs)
    assert ends["truncated"] >= 1 and (name == "pendulum" or ends["terminated"] >= 1), ends


def test_pendulum_is_truncated_at_200_periods_then_needs_reset():
    env = PendulumSwingUp()
    out = rollout(env, [2] * 300, seed=1)
    assert len(out) == 201 and out[-1][3] and not any(t for _, _, t, _, _ in out)
    assert all(not tr for *_, tr, _ in out[:-1])
    with pytest.raises(cl_control.SimulationError, match="call reset"):
        env.step(2)


def test_pendulum_reward_is_gymnasiums_cost_at_the_state_the_torque_is_applied():
    env = PendulumSwingUp()
    obs, info = env.reset(seed=3)
    state = info["state"]
    for a in [0, 4, 1, 3, 2] * 8:
        obs, reward, _, _, info = env.step(a)
        th = (state[0] + np.pi) % (2 * np.pi) - np.pi
        u = env.inputs[a]
        assert reward == pytest.approx(-(th**2 + 0.1 * state[1] ** 2 + 0.001 * u**2), rel=1e-12, abs=1e-15)
        np.testing.assert_allclose(obs, [np.cos(info["state"][0]), np.sin(info["state"][0]), info["state"][1]])
        state = info["state"]


def test_cartpole_leaving_the_track_terminates_with_the_crash_cost():
    env = CartPoleSwingUp()
    out = rollout(env, [4] * 500, options={"start": "fixed"})
    *_, (obs, reward, terminated, truncated, info) = out
    k = len(out) - 1
    assert terminated and not truncated and abs(info["state"][0]) > 2.4 and k < 500
    assert reward < -(np.pi**2 + 1.0) * (500 - k) + 1e-9
    rust = cl_control.swingup_replay("cartpole", [4] * 500, "fixed")
    assert -sum(r for _, r, *_ in out) / 500 == pytest.approx(rust.mean_cost, rel=1e-12)
    with pytest.raises(cl_control.SimulationError, match="call reset"):
        env.step(2)


@pytest.mark.parametrize("name", ENVS)
def test_baseline_scores_are_the_rust_tasks_and_beat_doing_nothing(name):
    sets = cl_control.swingup_sets(name)
    assert sets == {"tuning": 5, "test": 10}
    base = cl_control.swingup_baseline(name, "tuning")
    idle = [cl_control.swingup_replay(name, [], ("tuning", j)).mean_cost for j in range(sets["tuning"])]
    assert len(base) == 5 and all(b < i for b, i in zip(base, idle))
    assert len(cl_control.swingup_baseline(name, "test")) == 10


def test_bad_arguments_are_clear_errors():
    env = PendulumSwingUp()
    with pytest.raises(cl_control.SimulationError, match="call reset"):
        env.step(0)
    with pytest.raises(ValueError, match="options\\['start'\\] = 'bogus' is invalid"):
        env.reset(options={"start": "bogus"})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"seed": 3})
    with pytest.raises(ValueError, match="options\\['index'\\] = 10 is out of range for the test set: must be an int in 0..=9"):
        env.reset(options={"start": "test", "index": 10})
    with pytest.raises(ValueError, match="options\\['index'\\] = 1 is only valid with a start set"):
        env.reset(options={"start": "fixed", "index": 1})
    env.reset(seed=1)
    with pytest.raises(cl_control.SimulationError, match="action = 5 is out of range: must be an int in 0..=4"):
        env.step(5)
    with pytest.raises(TypeError, match="a float is not rounded"):
        env.step(1.0)
    core = cl_control._native.CartPoleCore()
    with pytest.raises(cl_control.ConfigError, match="needs a seed first"):
        core.reset(None)
    with pytest.raises(cl_control.ConfigError, match="start index = 5 is out of range: must be an int in 0..=4 for the tuning set"):
        core.reset(("tuning", 5))
    with pytest.raises(cl_control.ConfigError, match="start seed = -1 is out of range"):
        core.reset(-1)
    with pytest.raises(cl_control.ConfigError, match="task \"acrobot\" is invalid"):
        cl_control.swingup_baseline("acrobot", "test")
    with pytest.raises(cl_control.ConfigError, match="set \"train\" is invalid"):
        cl_control.swingup_baseline("pendulum", "train")
    with pytest.raises(cl_control.ConfigError, match="actions holds 201 actions"):
        cl_control.swingup_replay("pendulum", [0] * 201, "fixed")
    with pytest.raises(cl_control.ConfigError, match="action = 9 is out of range"):
        cl_control.swingup_replay("pendulum", [9], "fixed")
    with pytest.raises(cl_control.ConfigError, match="an evaluation runs on"):
        cl_control.swingup_replay("pendulum", [0], 3)
    with pytest.raises(cl_control.ConfigError, match=f"seed = {2**64} is out of range: must be an int in 0..={2**64 - 1}"):
        cl_control._native.swingup_training("pendulum", 2**64, [])
    with pytest.raises(TypeError, match="action = 1.5 is invalid"):
        cl_control._native.swingup_training("cartpole", 0, [1, 1.5])
    first, rows = cl_control._native.swingup_training("cartpole", 2**64 - 1, [])
    assert len(first) == 4 and rows == []
