"""The ArmTracking environment: Gymnasium's checker, determinism, and identity with the Rust task."""

import json
import pathlib

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import cl_control
from cl_control import ArmTracking

REPORT = pathlib.Path(__file__).resolve().parents[2] / "docs" / "results" / "quick" / "report.json"


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("env_id", ["cl_control/ArmTracking-v0", "cl_control/ArmTrackingContinuous-v0"])
def test_passes_gymnasiums_checker(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)


def test_spaces_are_the_papers():
    env = ArmTracking()
    assert env.action_space == gym.spaces.Discrete(17)
    assert env.voltages[0] == -48.0 and env.voltages[8] == 0.0 and env.voltages[16] == 48.0
    np.testing.assert_allclose(env.observation_space.high, [np.pi / 2, 5.0, 0.0025])
    np.testing.assert_allclose(env.observation_space.low, [-np.pi / 2, -5.0, -0.0025])
    cont = ArmTracking(continuous=True)
    assert cont.action_space.shape == (1,)
    assert cont.action_space.low[0] == -1.0 and cont.action_space.high[0] == 1.0


def rollout(env, actions, **reset):
    obs, info = env.reset(**reset)
    out = [(obs, 0.0, info)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        assert not terminated
        out.append((obs, reward, info))
    return out


def test_same_seed_same_trajectory_and_different_seeds_differ():
    actions = np.random.default_rng(0).integers(0, 17, size=200)
    a = rollout(ArmTracking(), actions, seed=5)
    b = rollout(ArmTracking(), actions, seed=5)
    c = rollout(ArmTracking(), actions, seed=6)
    for (oa, ra, _), (ob, rb, _) in zip(a, b):
        assert np.array_equal(oa, ob) and ra == rb
    assert any(not np.array_equal(oa, oc) for (oa, _, _), (oc, _, _) in zip(a, c))


def test_unseeded_resets_follow_the_first_seed():
    e1, e2 = ArmTracking(), ArmTracking()
    e1.reset(seed=9)
    e2.reset(seed=9)
    _, i1 = e1.reset()
    _, i2 = e2.reset()
    assert i1["reference"] == i2["reference"] != 9


def test_episode_is_truncated_at_its_length_then_needs_reset():
    env = ArmTracking(steps=5)
    env.reset(seed=1)
    flags = [env.step(8)[3] for _ in range(5)]
    assert flags == [False, False, False, False, True]
    with pytest.raises(cl_control.SimulationError, match="call reset"):
        env.step(8)
    assert ArmTracking().steps == 1350


def test_reward_is_minus_the_absolute_position_error():
    env = ArmTracking()
    env.reset(seed=2)
    for a in [0, 16, 3, 12] * 20:
        obs, reward, _, _, info = env.step(a)
        assert reward == -abs(info["position_error"])
        assert env.observation_space.contains(obs)


@pytest.mark.parametrize("reference", [11, None])
def test_trajectory_is_the_rust_tasks(reference):
    """The environment's trajectory equals the one the Rust task's evaluation loop gives for the same voltages."""
    steps = 300 if reference is not None else ArmTracking().steps
    env = ArmTracking(steps=steps)
    actions = np.random.default_rng(42).integers(0, 17, size=steps)
    options = {"reference": "figure2" if reference is None else reference}
    out = rollout(env, actions, options=options)
    volts = [env.voltages[a] for a in actions]
    rust = cl_control.replay(volts, reference=reference)
    assert len(rust.trace) == steps + 1
    for (obs, reward, info), (time, _ref, theta, error, _volt) in zip(out[1:], rust.trace[1:]):
        assert info["position_error"] == error and info["theta"] == theta and info["time"] == pytest.approx(time)
        assert reward == -abs(error)
    mse = np.mean([info["position_error"] ** 2 for _, _, info in out[1:]])
    assert mse == pytest.approx(rust.mse, rel=1e-12)


def test_seeded_reference_is_the_default_reset_of_that_seed():
    actions = [8, 16, 0, 4] * 25
    a = rollout(ArmTracking(), actions, seed=17)
    b = rollout(ArmTracking(), actions, options={"reference": 17})
    assert all(np.array_equal(x[0], y[0]) for x, y in zip(a, b))


def test_continuous_voltages_match_the_discrete_ones():
    actions = [0, 16, 8, 3, 12] * 10
    d = rollout(ArmTracking(), actions, seed=4)
    c = rollout(ArmTracking(continuous=True), [np.array([(6.0 * a - 48.0) / 48.0], np.float32) for a in actions], seed=4)
    assert all(np.array_equal(x[0], y[0]) for x, y in zip(d, c))


def test_bad_options_and_actions_are_clear_errors():
    env = ArmTracking()
    with pytest.raises(ValueError, match="options\\['reference'\\] = 'bogus' is invalid"):
        env.reset(options={"reference": "bogus"})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"seed": 3})
    env.reset(seed=1)
    with pytest.raises(cl_control.SimulationError, match="action = 17 is out of range"):
        env.step(17)
    cont = ArmTracking(continuous=True)
    cont.reset(seed=1)
    with pytest.raises(cl_control.SimulationError, match="diverged"):
        cont.step(np.array([np.nan], np.float32))
    with pytest.raises(cl_control.ConfigError, match="steps = 0 is out of range: must be an int in 1..=1000000"):
        ArmTracking(steps=0)


def test_zn_pid_matches_the_committed_report():
    gains = cl_control.tune_pid()
    result = cl_control.evaluate_pid(gains.kp, gains.ti, gains.td)
    pid = json.loads(REPORT.read_text())["pid"]
    assert (gains.ku, gains.kp, gains.ti, gains.td) == (pid["ku"], pid["kp"], pid["ti"], pid["td"])
    assert result.mse == pid["mse"] and result.mean_reward == pid["mean_reward"]


def test_pid_on_a_seeded_reference_is_the_pid_through_the_environment():
    """The PID evaluated on a seeded reference sees the trajectory the environment gives for its voltages."""
    gains = cl_control.tune_pid()
    result = cl_control.evaluate_pid(gains.kp, gains.ti, gains.td, reference=3, steps=200)
    volts = [row[4] for row in result.trace[:-1]]
    env = ArmTracking(steps=200, continuous=True)
    out = rollout(env, [np.array([v / 48.0]) for v in volts], options={"reference": 3})
    # The action is the voltage's fraction of 48 V: 48 * (v / 48) may differ from v in its last bit.
    errors = [info["position_error"] for _, _, info in out[1:]]
    assert errors == pytest.approx([row[3] for row in result.trace[1:]], rel=1e-9, abs=1e-12)


def test_seeded_reference_is_the_rust_training_stream_of_that_seed():
    steps = 2000
    rust = cl_control.replay([0.0] * steps, reference=23)
    stream = cl_control._native.training_stream(23, steps)
    assert [row[1] for row in rust.trace] == stream


TEST_COUNT = cl_control.REFERENCE_SETS["test"][1]


def test_reference_sets_are_the_reports():
    task = json.loads(REPORT.read_text())["task"]["reference_sets"]
    assert cl_control.REFERENCE_SETS == {name: (q["first"], q["count"]) for name, q in task.items()}


@pytest.mark.parametrize("index", [0, TEST_COUNT - 1])
def test_test_reference_episode_is_the_rust_replay_on_it(index):
    """A test-reference episode lasts that reference and is bit-identical to the Rust loop's replay on it."""
    env = ArmTracking()
    _, info = env.reset(options={"reference": "test", "index": index})
    assert (info["reference"], info["index"]) == ("test", index)
    steps = env.steps
    pid = cl_control.evaluate_pid(1.0, 1.0, 0.0, "test", index=index)
    assert steps == len(pid.trace) - 1
    actions = np.random.default_rng(index).integers(0, 17, size=steps)
    out = rollout(env, actions, options={"reference": "test", "index": index})
    assert out[-1][2]["time"] == pytest.approx(pid.trace[-1][0])
    rust = cl_control.replay([env.voltages[a] for a in actions], "test", index=index)
    assert [info["position_error"] for _, _, info in out[1:]] == [row[3] for row in rust.trace[1:]]
    assert [info["theta"] for _, _, info in out[1:]] == [row[2] for row in rust.trace[1:]]


def test_held_out_references_differ_from_each_other_and_from_figure2():
    firsts = [cl_control.replay([0.0] * 40, name, index=0).trace for name in ("tuning", "test")]
    firsts.append(cl_control.replay([0.0] * 40, "test", index=1).trace)
    firsts.append(cl_control.replay([0.0] * 40).trace)
    refs = [tuple(row[1] for row in t) for t in firsts]
    assert len(set(refs)) == len(refs)


@pytest.mark.parametrize("name", ["test", "tuning"])
def test_zn_pid_on_the_held_out_sets_matches_the_committed_report(name):
    gains = cl_control.tune_pid()
    report = json.loads(REPORT.read_text())
    (pid_mse,) = [s["pid_mse"] for s in report["learners"][0]["sets"] if s["set"] == name]
    count = cl_control.REFERENCE_SETS[name][1]
    assert [cl_control.evaluate_pid(gains.kp, gains.ti, gains.td, name, index=j).mse for j in range(count)] == pid_mse


def test_bad_held_out_index_is_refused_with_its_range():
    env = ArmTracking()
    last = TEST_COUNT - 1
    for bad in [TEST_COUNT, -1, 1.5]:
        with pytest.raises(ValueError, match=f"options\\['index'\\] = .* must be an int in 0..={last}"):
            env.reset(options={"reference": "test", "index": bad})
    with pytest.raises(ValueError, match="options\\['index'\\] = 2 is only valid with"):
        env.reset(options={"reference": "figure2", "index": 2})
    with pytest.raises(ValueError, match="index = 4 is out of range for the tuning set: must be an int in 0..=3"):
        cl_control.evaluate_pid(1.0, 1.0, 0.0, "tuning", index=4)
    with pytest.raises(ValueError, match=f"index = {TEST_COUNT} is out of range"):
        cl_control.replay([0.0], "test", index=TEST_COUNT)
    with pytest.raises(cl_control.ConfigError, match=f"must be in 0..={last}"):
        cl_control._native.replay([0.0], ("test", TEST_COUNT))
    with pytest.raises(cl_control.ConfigError, match="reference set \"bogus\" is invalid"):
        cl_control._native.evaluate_pid(1.0, 1.0, 0.0, ("bogus", 0))
