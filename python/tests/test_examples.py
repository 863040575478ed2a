"""The Stable-Baselines3 example, when Stable-Baselines3 is installed (CI has no PyTorch: skipped there)."""

import importlib.util
import pathlib

import pytest

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "sb3_compare.py"


def example():
    spec = importlib.util.spec_from_file_location("sb3_compare", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("algorithm", ["dqn", "ppo"])
def test_training_takes_exactly_the_steps_asked(algorithm):
    pytest.importorskip("stable_baselines3")
    torch = pytest.importorskip("torch")
    torch.set_num_threads(1)
    # PPO's rollouts are 2 048 steps: learn(total_timesteps=300) alone would take 2 048.
    assert example().fit_sb3(algorithm, 300, seed=0).num_timesteps == 300
