"""The balance environment: Gymnasium's checker, determinism by seed, identity with the Rust task's evaluation and
training loops; and the suite's plan as the Rust suite has it."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import cl_control
from cl_control import PendulumBalance


@pytest.mark.filterwarnings("error")
def test_passes_gymnasiums_checker():
    env = gym.make("cl_control/PendulumBalance-v0")
    check_env(env.unwrapped, skip_render_check=True)


def test_spaces_are_the_tasks():
    env = PendulumBalance()
    assert env.action_space == gym.spaces.Discrete(7)
    assert env.inputs == [-5.0, -3.0, -1.0, 0.0, 1.0, 3.0, 5.0]
    np.testing.assert_array_equal(env.observation_space.high, [np.pi, 30.0])
    np.testing.assert_array_equal(env.observation_space.low, [-np.pi, -30.0])
    assert (env.periods, env.period) == (100, 0.05)
    assert cl_control.balance_sets() == {"tuning": 4, "test": 10}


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


def wrap(theta):
    return (theta + np.pi) % (2 * np.pi) - np.pi


def test_same_seed_same_trajectory_and_different_seeds_differ():
    actions = np.random.default_rng(0).integers(0, 7, size=80)
    a = rollout(PendulumBalance(), actions, seed=5)
    b = rollout(PendulumBalance(), actions, seed=5)
    c = rollout(PendulumBalance(), actions, seed=6)
    assert len(a) == len(b) == 81
    for x, y in zip(a, b):
        assert np.array_equal(x[0], y[0]) and x[1] == y[1] and x[2:4] == y[2:4]
    assert not np.array_equal(a[0][0], c[0][0])


def test_unseeded_resets_are_the_training_runs_next_starts_and_held_starts_do_not_draw():
    e1, e2 = PendulumBalance(), PendulumBalance()
    first, _ = e1.reset(seed=9)
    e2.reset(seed=9)
    e2.reset(options={"start": "test", "index": 3})
    o1, i1 = e1.reset()
    o2, i2 = e2.reset()
    assert np.array_equal(o1, o2) and i1["start"] == "next" and not np.array_equal(o1, first)
    again, info = e1.reset(options={"start": 9})
    assert np.array_equal(again, first) and info["start"] == 9


@pytest.mark.parametrize("case", [("tuning", 2), ("test", 0), ("test", 9)])
def test_held_out_episode_is_the_rust_evaluation_of_the_same_actions(case):
    """An episode from a held-out start visits the states the Rust task's evaluation loop sees for the same actions,
    and the mean of its wrapped θ² after each step is the task's score, bit for bit."""
    env = PendulumBalance()
    actions = list(np.random.default_rng(7).integers(0, 7, size=env.periods))
    out = rollout(env, actions, options={"start": case[0], "index": case[1]})
    rust = cl_control.balance_replay(actions, case)
    states = [info["state"].tolist() for *_, info in out]
    assert states[: len(rust.states)] == rust.states
    assert len(out) - 1 == len(rust.states) == env.periods
    assert out[-1][3] and not any(t for _, _, t, _, _ in out)
    after = [wrap(info["state"][0]) ** 2 for *_, info in out[1:]]
    assert np.mean(after) == pytest.approx(rust.mean_square_angle, rel=1e-12)
    rewards = [r for _, r, *_ in out[1:]]
    np.testing.assert_allclose(rewards, [-abs(wrap(info["state"][0])) for *_, info in out[1:]], rtol=1e-12, atol=1e-15)


def test_episodes_from_a_seed_are_the_rust_training_loops():
    """Stepping the environment from ``reset(seed=s)``, with a ``reset()`` after each end, gives the rewards, ends and
    states of the harness's training loop (``learning_task::Run``) of seed ``s`` playing the same actions."""
    rng = np.random.default_rng(11)
    actions = [6] * 40 + [3] * 200 + list(rng.integers(0, 7, size=150))
    rust_first, rust = cl_control._native.balance_training(21, actions)
    env = PendulumBalance()
    obs, info = env.reset(seed=21)
    assert info["state"].tolist() == rust_first
    ends = 0
    for a, (reward, terminal, time_limit, state) in zip(actions, rust):
        obs, r, terminated, truncated, info = env.step(a)
        assert (r, terminated, truncated) == (reward, terminal, time_limit)
        if truncated:
            ends += 1
            obs, info = env.reset()
        assert info["state"].tolist() == state
        assert env.observation_space.contains(obs)
    assert ends == 3


def test_observation_is_the_detectors_signals_and_the_velocity_is_clipped():
    env = PendulumBalance()
    out = rollout(env, [6] * 100, options={"start": "fixed"})
    for obs, *_, info in out:
        theta, omega = info["state"]
        assert obs[0] == wrap(theta) or abs(obs[0] - wrap(theta)) < 1e-12
        assert obs[1] == np.clip(omega, -30.0, 30.0)
    with pytest.raises(cl_control.SimulationError, match="call reset"):
        env.step(3)


def test_pd_baseline_beats_doing_nothing_on_the_tuning_starts():
    base = cl_control.balance_baseline("tuning")
    idle = [cl_control.balance_replay([], ("tuning", j)).mean_square_angle for j in range(4)]
    assert len(base) == 4 and all(b < i for b, i in zip(base, idle))


def test_bad_starts_and_actions_are_clear_errors():
    env = PendulumBalance()
    with pytest.raises(ValueError, match="out of range for the test set"):
        env.reset(options={"start": "test", "index": 10})
    env.reset(seed=1)
    with pytest.raises(cl_control.SimulationError, match="7 actions"):
        env.step(7)
    with pytest.raises(TypeError, match="not rounded"):
        env.step(1.0)
    with pytest.raises(cl_control.ConfigError, match="101 actions"):
        cl_control.balance_replay([3] * 101, "fixed")


def test_suite_plan_is_the_rust_suites():
    full, quick = cl_control.suite_plan(), cl_control.suite_plan(quick=True)
    names = [t.name for t in full.tasks]
    assert names == [t.name for t in quick.tasks]
    assert {"pendulum-swingup", "cartpole-swingup", "pendulum-balance", "arm-load", "two-link"} <= set(names)
    assert full.seeds == [2028, 2029, 2030, 2031, 2032] and quick.seeds == [2028, 2029]
    for f, q in zip(full.tasks, quick.tasks):
        assert f.iterations > q.iterations > 0
        assert len(f.checkpoints) == 4 and f.checkpoints[-1] == f.iterations
        assert f.checkpoints == sorted(f.checkpoints)
