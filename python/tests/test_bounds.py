"""Every argument from Python is bounded before it reaches Rust: out of range or of the wrong type, it is refused
with the argument's name and range, never converted with a wrap or a rounding, and nothing panics."""

import pathlib
import subprocess
import sys

import numpy as np
import pytest

import cl_control
from cl_control import ArmTracking, Learner, arm_problem, stats
from cl_control import _native

PYTHON = pathlib.Path(__file__).resolve().parents[1]
PanicException = type("NoPanic", (BaseException,), {})
try:  # the class PyO3 raises for a Rust panic
    from pyo3_runtime import PanicException  # type: ignore  # noqa: F811
except ImportError:
    pass

U64 = 2**64 - 1


@pytest.mark.parametrize("steps", [10**9, 5 * 10**8, 2**63, 2**64, -1, 0])
def test_training_stream_bounds_its_length(steps):
    with pytest.raises(cl_control.ConfigError, match=f"steps = {steps} is out of range: must be an int in 1..=1000000"):
        _native.training_stream(0, steps)


def test_training_stream_bounds_its_seed():
    with pytest.raises(cl_control.ConfigError, match=f"seed = -1 is out of range: must be an int in 0..={U64}"):
        _native.training_stream(-1, 10)
    with pytest.raises(TypeError, match="seed = 'x' is invalid"):
        _native.training_stream("x", 10)
    assert len(_native.training_stream(U64, 10)) == 11


def test_negative_and_huge_integers_name_the_argument_and_range():
    env = ArmTracking()
    env.reset(seed=1)
    with pytest.raises(cl_control.SimulationError, match="action = -1 is out of range: must be an int in 0..=16"):
        env.step(-1)
    with pytest.raises(cl_control.SimulationError, match="action = 17 is out of range"):
        env.step(np.int64(17))
    with pytest.raises(cl_control.ConfigError, match="steps = -5 is out of range: must be an int in 1..=1000000"):
        ArmTracking(steps=-5)
    with pytest.raises(cl_control.ConfigError, match=f"seed = -1 is out of range: must be an int in 0..={U64}"):
        Learner(**arm_problem(), seed=-1)
    with pytest.raises(cl_control.ConfigError, match=f"seed = {2**70} is out of range: must be an int in 0..={U64}"):
        env.reset(seed=2**70)
    with pytest.raises(cl_control.ConfigError, match="seed = -3 is out of range"):
        Learner(**arm_problem()).seed(-3)
    with pytest.raises(cl_control.ConfigError, match="steps = 2000000 is out of range"):
        cl_control.evaluate_pid(1.0, 1.0, 0.0, steps=2 * 10**6)
    with pytest.raises(cl_control.StatsError, match="seed = -1 is out of range"):
        stats.summary([[1.0]], seed=-1)
    with pytest.raises(cl_control.StatsError, match="resamples = 1000000000 is out of range: must be an int in 1..=1000000"):
        stats.summary([[1.0]], resamples=10**9)
    with pytest.raises(cl_control.StatsError, match="resamples = 2000000 is out of range"):
        _native.stats_summary([[1.0]], None, 0, 2 * 10**6, 0.95)


def test_float_actions_are_refused_not_rounded():
    env = ArmTracking()
    env.reset(seed=1)
    for action in (3.7, 3.0, np.float32(2.0), np.array([3.5]), True):
        with pytest.raises(TypeError, match="action = .* is invalid: must be an int in 0..=16"):
            env.step(action)


def test_a_one_element_integer_array_is_an_action():
    a, b = ArmTracking(), ArmTracking()
    a.reset(seed=2)
    b.reset(seed=2)
    for k in (3, 16, 0):
        obs_a, reward_a, *_ = a.step(k)
        obs_b, reward_b, *_ = b.step(np.array([k]))
        assert np.array_equal(obs_a, obs_b) and reward_a == reward_b


def test_a_set_reference_without_its_index_says_the_index_is_missing():
    env = ArmTracking()
    with pytest.raises(ValueError, match=r"options\['index'\] is missing: options\['reference'\] = 'test' needs an index"):
        env.reset(options={"reference": "test"})
    with pytest.raises(ValueError, match="index is missing"):
        cl_control.evaluate_pid(1.0, 1.0, 0.0, "tuning")


def test_load_says_why_it_failed(tmp_path):
    missing = tmp_path / "none.json"
    with pytest.raises(cl_control.PersistError, match="none.json: No such file or directory"):
        Learner.load(missing)
    corrupt = tmp_path / "corrupt.json"
    corrupt.write_text('{"format": "cl-core/rules", "version": 2')
    with pytest.raises(cl_control.PersistError, match="corrupt.json: rule file is not valid: .*EOF"):
        Learner.load(corrupt)


def test_save_into_a_missing_directory_is_an_error(tmp_path):
    learner = Learner(**arm_problem())
    target = tmp_path / "no" / "such" / "rules.json"
    with pytest.raises(cl_control.PersistError, match="the directory .*such does not exist"):
        learner.save(target)
    assert not (tmp_path / "no").exists()
    learner.save(tmp_path / "rules.json")
    assert (tmp_path / "rules.json").exists()


EXTREMES = [-1, 2**63, 2**64, 10**9, 5 * 10**8, 10**30, 3.7, "x", None]


def calls(x):
    learner = Learner(**arm_problem())
    env = ArmTracking()
    yield lambda: _native.training_stream(x, 10)
    yield lambda: _native.training_stream(0, x)
    yield lambda: ArmTracking(steps=x)
    yield lambda: env.reset(seed=x)
    yield lambda: env.reset(options={"reference": x})
    yield lambda: env.reset(options={"reference": "test", "index": x})
    yield lambda: (env.reset(seed=0), env.step(x))
    yield lambda: Learner(**arm_problem(), seed=x)
    yield lambda: learner.train(x if not isinstance(x, int) or x > 10**9 or x < 0 else 1)
    yield lambda: learner.train(1, reference_seed=x)
    yield lambda: learner.evaluate(x, steps=10)
    yield lambda: learner.evaluate(steps=x)
    yield lambda: learner.evaluate("test", index=x, steps=10)
    yield lambda: cl_control.replay([0.0] * 10, x)
    yield lambda: cl_control.evaluate_pid(1.0, 1.0, 0.0, steps=x)
    yield lambda: _native.replay([0.0], ("test", x), 10)
    yield lambda: _native.evaluate_pid(1.0, 1.0, 0.0, x, 10)
    yield lambda: stats.summary([[1.0, 2.0]], seed=x)
    yield lambda: stats.summary([[1.0, 2.0]], resamples=x)
    balance = cl_control.PendulumBalance()
    yield lambda: balance.reset(seed=x)
    yield lambda: balance.reset(options={"start": "test", "index": x})
    yield lambda: (balance.reset(seed=0), balance.step(x))
    yield lambda: cl_control.balance_replay([x], "fixed")
    yield lambda: _native.balance_replay([0], ("test", x))
    yield lambda: _native.balance_training(x, [0])
    yield lambda: _native.balance_training(0, [x])


@pytest.mark.parametrize("x", EXTREMES, ids=repr)
def test_no_extreme_argument_panics(x):
    for call in calls(x):
        try:
            call()
        except (ValueError, TypeError, cl_control.ClError):
            pass
        except PanicException as e:  # pragma: no cover - the failure this test exists for
            pytest.fail(f"a Rust panic crossed into Python: {e!r}")


@pytest.mark.parametrize("script", ["examples/sb3_compare.py", "benchmarks/deep_rl.py"])
def test_scripts_without_torch_say_how_to_install_it(script):
    code = (
        "import sys, runpy; sys.modules['torch'] = None; sys.modules['stable_baselines3'] = None; "
        f"sys.argv = ['{script}']; runpy.run_path({str(PYTHON / script)!r}, run_name='__main__')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode != 0
    assert "pip install torch --index-url https://download.pytorch.org/whl/cpu" in out.stderr
    assert "--skip-sb3" in out.stderr


def test_the_suite_benchmark_without_torch_says_how_to_install_it():
    script = "benchmarks/suite_deep_rl.py"
    code = (
        "import sys, runpy; sys.modules['torch'] = None; sys.modules['stable_baselines3'] = None; "
        f"sys.argv = ['{script}']; runpy.run_path({str(PYTHON / script)!r}, run_name='__main__')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode != 0
    assert "pip install torch" in out.stderr and "stable-baselines3" in out.stderr.lower()
