"""A fuzz target over the Python API: generated arguments (extreme and non-finite numbers, wrong types, ragged and
empty sequences, mutated rule files) for the learner, the environment, the PID and the statistics.

Each call must return a valid result or raise the package's own error or a ``ValueError``/``TypeError`` naming what
is wrong: never a Rust panic across the boundary, never another exception. The cases are drawn by Hypothesis, from
``PROPTEST_RNG_SEED`` when it is set (as CI sets it, so a run is repeatable); ``PROPTEST_CASES`` sets the number of
cases per test (the long run, ``docs/reliability.md``)."""

import json
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

import cl_control
from cl_control import ArmTracking, Learner, arm_problem, stats

PanicException = type("NoPanic", (BaseException,), {})
try:  # the class PyO3 raises for a Rust panic
    from pyo3_runtime import PanicException  # type: ignore  # noqa: F811
except ImportError:
    pass

CASES = int(os.environ.get("PROPTEST_CASES", "0")) or None
SEED = os.environ.get("PROPTEST_RNG_SEED")


def fuzz(default):
    """Hypothesis settings of a target: ``default`` cases (or ``PROPTEST_CASES``), seeded from ``PROPTEST_RNG_SEED``."""

    def wrap(test):
        test = settings(
            max_examples=CASES or default,
            deadline=None,
            database=None,
            suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        )(test)
        return seed(int(SEED))(test) if SEED else test

    return wrap


def refused_or_valid(call):
    """Runs ``call``: its result, or ``None`` when it is refused with one of the package's errors."""
    try:
        return call()
    except (ValueError, TypeError) as e:  # ClError is a ValueError
        assert str(e), f"an error without a message: {e!r}"
        return None
    except PanicException as e:  # pragma: no cover - the failure this test exists for
        pytest.fail(f"a Rust panic crossed into Python: {e!r}")


floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324, 1e-300, math.nan, math.inf, -math.inf]),
    st.floats(-10, 10),
)
ints = st.one_of(
    st.sampled_from([0, 1, -1, 2**31, 2**63 - 1, 2**63, 2**64, -(2**63), 10**9, 10**30]),
    st.integers(-5, 50),
)
anything = st.one_of(floats, ints, st.none(), st.text(max_size=5), st.booleans(), st.lists(ints, max_size=3))


@fuzz(40)
@given(
    detectors=st.lists(
        st.tuples(st.text(max_size=4), st.one_of(ints, st.integers(1, 8)), floats, floats), min_size=0, max_size=3
    ),
    actions=st.lists(st.text(max_size=3), max_size=4),
    config=st.one_of(st.sampled_from(list(cl_control.CONFIG_NAMES) + ["none", ""]), anything),
    overrides=st.one_of(
        st.none(),
        st.dictionaries(st.sampled_from(["epsilon", "target.gamma", "capacity", "no.such", "replay"]), anything, max_size=2),
    ),
    learner_seed=ints,
)
def test_generated_learners_are_built_or_refused(detectors, actions, config, overrides, learner_seed):
    learner = refused_or_valid(
        lambda: Learner(detectors, actions, config=config, overrides=overrides, seed=learner_seed)
    )
    if learner is not None:
        assert learner.rules_total() >= 0
        values = [0.5 * (d[2] + d[3]) if math.isfinite(d[2] + d[3]) else 0.0 for d in detectors]
        action = refused_or_valid(lambda: learner.select(values))
        assert action is None or 0 <= action < len(actions)


@fuzz(40)
@given(
    values=st.lists(floats, max_size=6),
    next_values=st.lists(floats, max_size=6),
    action=st.one_of(ints, anything),
    reward=st.one_of(floats, anything),
)
def test_generated_steps_are_learned_or_refused(values, next_values, action, reward):
    learner = Learner(**arm_problem(), seed=1)
    before = learner.to_json()
    refused_or_valid(lambda: learner.greedy(values))
    refused_or_valid(lambda: learner.select(values))
    learned = refused_or_valid(lambda: learner.learn(values, action, reward, next_values) or True)
    if learned is None:
        # A refused step leaves the learner as it was (select draws nothing from a refusal either).
        assert json.loads(learner.to_json())["rules"] == json.loads(before)["rules"]


def rule_file():
    learner = Learner([("x", 2, 0.0, 1.0), ("y", 3, 0.0, 1.0)], ["a", "b"], seed=3)
    for t in range(300):
        v = [(t % 2) * 0.5 + 0.25, (t % 3) / 3.0]
        a = learner.select(v)
        learner.learn(v, a, float(a == t % 2), v)
    return learner.to_json()


RULES = rule_file()


@fuzz(60)
@given(edits=st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255), st.integers(0, 2)), min_size=1, max_size=5))
def test_mutated_rule_files_load_or_are_refused(edits):
    data = bytearray(RULES.encode())
    for at, byte, kind in edits:
        if not data:
            break
        i = at % len(data)
        if kind == 0:
            data[i] = byte
        elif kind == 1:
            del data[i:]
        else:
            del data[i : i + byte]
    text = data.decode("utf-8", "replace")
    learner = refused_or_valid(lambda: Learner.from_json(text))
    if learner is not None:
        Learner.from_json(learner.to_json())


@fuzz(40)
@given(
    steps=st.one_of(st.none(), ints),
    env_seed=st.one_of(st.none(), ints),
    reference=st.one_of(st.sampled_from(["random", "figure2", "test", "tuning", "other"]), anything),
    index=st.one_of(st.none(), ints, anything),
    actions=st.lists(st.one_of(ints, floats, anything, st.just(np.array([])), st.just(np.array([2, 3]))), max_size=4),
    continuous=st.booleans(),
)
def test_generated_episodes_run_or_are_refused(steps, env_seed, reference, index, actions, continuous):
    env = refused_or_valid(lambda: ArmTracking(continuous=continuous, steps=steps))
    if env is None:
        return
    options = {"reference": reference} if index is None else {"reference": reference, "index": index}
    started = refused_or_valid(lambda: env.reset(seed=env_seed, options=options))
    if started is None:
        return
    for action in actions:
        out = refused_or_valid(lambda: env.step(action))
        if out is not None:
            obs, reward, terminated, truncated, info = out
            assert np.all(np.isfinite(obs)) and math.isfinite(reward), (action, obs, reward)


matrices = st.one_of(
    st.lists(st.lists(floats, min_size=0, max_size=4), min_size=0, max_size=4),
    st.lists(st.lists(st.floats(0.01, 10), min_size=3, max_size=3), min_size=1, max_size=4),
    anything,
)


@fuzz(40)
@given(
    scores=matrices,
    baseline=st.one_of(st.none(), st.lists(floats, max_size=4)),
    statistic=st.one_of(st.sampled_from(list(stats.STATISTICS) + ["other"]), anything),
    threshold=st.one_of(st.none(), floats),
    stats_seed=ints,
    resamples=st.one_of(st.integers(1, 50), ints),
    confidence=floats,
    taus=st.one_of(st.none(), st.lists(floats, max_size=4)),
)
def test_generated_statistics_are_computed_or_refused(
    scores, baseline, statistic, threshold, stats_seed, resamples, confidence, taus
):
    common = {"seed": stats_seed, "resamples": resamples, "confidence": confidence}
    for call in (
        lambda: stats.summary(scores, baseline, **common),
        lambda: stats.estimate(scores, statistic, baseline, threshold=threshold, **common),
        lambda: stats.profile(scores, baseline, taus=taus, **common),
        lambda: stats.curve([scores, scores], baseline, statistic, threshold=threshold, **common),
    ):
        out = refused_or_valid(call)
        assert out is None or isinstance(out, dict)


@fuzz(30)
@given(
    gains=st.tuples(floats, floats, floats),
    volts=st.lists(floats, max_size=5),
    steps=st.one_of(st.none(), st.integers(1, 50), ints),
    reference=st.one_of(st.none(), st.sampled_from(["figure2", "test", "tuning"]), anything),
)
def test_generated_pid_and_replays_run_or_are_refused(gains, volts, steps, reference):
    refused_or_valid(lambda: cl_control.evaluate_pid(*gains, steps=steps if steps is not None else 20))
    refused_or_valid(lambda: cl_control.replay(volts, steps))
    refused_or_valid(lambda: cl_control.evaluate_pid(*gains, reference, steps=20))


@pytest.mark.parametrize("features", [-1, 65536, 2**64])
def test_a_detector_with_features_out_of_range_is_refused_naming_it(features):
    # Found by test_generated_learners_are_built_or_refused: an OverflowError of the conversion, naming nothing.
    with pytest.raises(cl_control.ConfigError, match=rf"detectors\[1\] features = {features} is out of range: must be an int in 0..=65535"):
        Learner([("x", 2, 0.0, 1.0), ("y", features, 0.0, 1.0)], ["a", "b"])


@pytest.mark.parametrize("action", [-1, 2, 2**64])
def test_an_action_out_of_range_is_refused_by_learn_naming_it(action):
    # Found by test_generated_steps_are_learned_or_refused: `-1` was an OverflowError of the conversion.
    learner = Learner([("x", 2, 0.0, 1.0)], ["a", "b"])
    with pytest.raises(cl_control.LearnError, match=f"action index {action} is out of range: the problem has 2 actions"):
        learner.learn([0.2], action, 1.0, [0.7])


@pytest.mark.parametrize("action", [np.array([]), np.array([0.1, 0.2]), [], "x"])
def test_a_continuous_action_that_is_not_one_number_is_refused(action):
    # Found by test_generated_episodes_run_or_are_refused: an empty array was an IndexError, and of two numbers the
    # first was applied silently.
    env = ArmTracking(continuous=True)
    env.reset(seed=1)
    with pytest.raises((ValueError, TypeError), match="action = .* is invalid: must be one number"):
        env.step(action)


@fuzz(40)
@given(
    task=st.sampled_from(["pendulum", "cartpole"]),
    env_seed=st.one_of(st.none(), ints),
    start=st.one_of(st.sampled_from(["random", "fixed", "test", "tuning", "other"]), ints, anything),
    index=st.one_of(st.none(), ints, anything),
    actions=st.lists(st.one_of(ints, floats, anything, st.just(np.array([])), st.just(np.array([2, 3]))), max_size=4),
    replayed=st.one_of(st.lists(st.one_of(ints, anything), max_size=4), anything),
)
def test_generated_swingup_episodes_run_or_are_refused(task, env_seed, start, index, actions, replayed):
    env = cl_control.PendulumSwingUp() if task == "pendulum" else cl_control.CartPoleSwingUp()
    options = {"start": start} if index is None else {"start": start, "index": index}
    if refused_or_valid(lambda: env.reset(seed=env_seed, options=options)) is not None:
        for action in actions:
            out = refused_or_valid(lambda: env.step(action))
            if out is not None:
                obs, reward, terminated, truncated, info = out
                assert env.observation_space.contains(obs) and math.isfinite(reward), (action, obs, reward)
    refused_or_valid(lambda: cl_control.swingup_replay(task, replayed, (start, index) if index is not None else start))


@fuzz(40)
@given(
    task=st.sampled_from(["armload", "twolink"]),
    variant=st.one_of(st.sampled_from(["standard", "quick"]), anything),
    env_seed=st.one_of(st.none(), ints),
    start=st.one_of(st.sampled_from(["random", "fixed", "test", "tuning", "other"]), ints, anything),
    index=st.one_of(st.none(), ints, anything),
    actions=st.lists(st.one_of(ints, floats, anything, st.just(np.array([])), st.just(np.array([2, 3]))), max_size=4),
    replayed=st.one_of(st.lists(st.one_of(ints, anything), max_size=4), anything),
    controller=st.one_of(st.text(max_size=8), anything),
)
def test_generated_tracking_episodes_run_or_are_refused(task, variant, env_seed, start, index, actions, replayed, controller):
    make = cl_control.ArmVariableLoad if task == "armload" else cl_control.TwoLinkTracking
    env = refused_or_valid(lambda: make(variant))
    options = {"start": start} if index is None else {"start": start, "index": index}
    if env is not None and refused_or_valid(lambda: env.reset(seed=env_seed, options=options)) is not None:
        for action in actions:
            out = refused_or_valid(lambda: env.step(action))
            if out is not None:
                obs, reward, terminated, truncated, info = out
                assert env.observation_space.contains(obs) and math.isfinite(reward), (action, obs, reward)
    case = (start, index) if index is not None else start
    refused_or_valid(lambda: cl_control.tracking_replay(task, replayed, case, variant))
    refused_or_valid(lambda: cl_control._native.tracking_training(task, env_seed, replayed, variant))
    if controller not in cl_control.tracking_controllers(task).names:  # a valid one would tune, which is not fuzzing
        refused_or_valid(lambda: cl_control.tracking_fixed(task, controller, start, variant))
