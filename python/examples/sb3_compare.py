"""DQN and PPO (Stable-Baselines3) against CL and the Ziegler–Nichols PID on the arm tracking task.

Each learner trains for the paper's 50 000 iterations (control periods) on seeded references of the training
distribution, then is evaluated greedily on the fixed evaluation reference (``options={"reference": "figure2"}``),
whose MSE of the position error is the figure of the paper's comparison, and on each test reference of the Rust
report (``options={"reference": "test", "index": j}``), whose mean MSE is the report's headline figure. CL is trained through the same
environment with ``cl_control.Learner``. DQN and PPO use Stable-Baselines3's defaults and stop after exactly
``--steps`` environment steps: PPO's last rollout (of 2 048 steps) is then cut short and not trained on.
``python/benchmarks/deep_rl.py`` is the comparison over several seeds with tuned settings and the report's statistics.
Not run in CI (it needs Stable-Baselines3 and PyTorch).

Reproduce (from the repository's root; PyTorch from its CPU-only index, see ``docs/python.md``)::

    python3 -m venv target/sb3-venv
    target/sb3-venv/bin/pip install torch --index-url https://download.pytorch.org/whl/cpu
    target/sb3-venv/bin/pip install "./python[examples]"
    target/sb3-venv/bin/python python/examples/sb3_compare.py --steps 50000 --seed 0
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import cl_control


def episode_mse(policy, options: dict) -> float:
    """The MSE of e_theta over the reference of ``options`` under ``policy(observation) -> action``."""
    env = cl_control.ArmTracking()
    obs, _ = env.reset(options=options)
    errors = []
    truncated = False
    while not truncated:
        obs, _, _, truncated, info = env.step(policy(obs))
        errors.append(info["position_error"] ** 2)
    return float(np.mean(errors))


def evaluate(policy) -> tuple[float, float]:
    """The MSE on the evaluation reference and the mean MSE over the test references."""
    count = cl_control.REFERENCE_SETS["test"][1]
    test = [episode_mse(policy, {"reference": "test", "index": j}) for j in range(count)]
    return episode_mse(policy, {"reference": "figure2"}), float(np.mean(test))


def train_cl(steps: int, seed: int) -> tuple[float, float]:
    """CL with the recommended configuration, trained through the environment; its greedy MSE."""
    learner = cl_control.Learner(**cl_control.arm_problem(), config="recommended", seed=seed)
    env = cl_control.ArmTracking()
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        values = cl_control.arm_values(obs)
        action = learner.select(values)
        obs, reward, _, truncated, _ = env.step(action)
        learner.learn(values, action, reward, cl_control.arm_values(obs))
        if truncated:
            obs, _ = env.reset()
    return evaluate(lambda o: learner.greedy(cl_control.arm_values(o)))


def train_sb3(algorithm: str, steps: int, seed: int) -> tuple[float, float]:
    """DQN or PPO with Stable-Baselines3's defaults, trained on ``ArmTracking-v0``; its deterministic MSE."""
    model = fit_sb3(algorithm, steps, seed)
    return evaluate(lambda o: int(model.predict(o, deterministic=True)[0]))


def fit_sb3(algorithm: str, steps: int, seed: int):
    """DQN or PPO with Stable-Baselines3's defaults, trained on ``ArmTracking-v0`` for exactly ``steps`` steps."""
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.callbacks import BaseCallback

    class StopAt(BaseCallback):
        """Ends training after exactly ``steps`` environment steps."""

        def _on_step(self) -> bool:
            return self.num_timesteps < steps

    env = gym.make("cl_control/ArmTracking-v0")
    model = {"dqn": DQN, "ppo": PPO}[algorithm]("MlpPolicy", env, seed=seed, verbose=0, device="cpu")
    model.learn(total_timesteps=steps, callback=StopAt())
    if model.num_timesteps != steps:
        raise RuntimeError(f"{algorithm} took {model.num_timesteps} environment steps, not {steps}")
    return model


def require_sb3():
    """PyTorch (returned) and Stable-Baselines3, or an exit saying how to install them."""
    try:
        import stable_baselines3  # noqa: F401
        import torch
    except ImportError as e:
        raise SystemExit(
            f"{e.name or 'torch'} is not installed: DQN and PPO need PyTorch and Stable-Baselines3.\n"
            "  pip install torch --index-url https://download.pytorch.org/whl/cpu\n"
            '  pip install "./python[examples]"\n'
            "or run with --skip-sb3 to compare CL and the PID only."
        ) from None
    return torch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=50_000, help="training iterations per learner")
    parser.add_argument("--seed", type=int, default=0, help="seed of the references and the learners")
    parser.add_argument("--skip-sb3", action="store_true", help="only CL and the PID")
    parser.add_argument("--threads", type=int, default=1, help="PyTorch CPU threads")
    args = parser.parse_args()
    if not args.skip_sb3:
        torch = require_sb3()
        torch.set_num_threads(args.threads)

    gains = cl_control.tune_pid()
    count = cl_control.REFERENCE_SETS["test"][1]
    pid_test = [cl_control.evaluate_pid(gains.kp, gains.ti, gains.td, "test", index=j).mse for j in range(count)]
    results = {"ZN PID": (cl_control.evaluate_pid(gains.kp, gains.ti, gains.td).mse, float(np.mean(pid_test)))}
    results["CL (recommended)"] = train_cl(args.steps, args.seed)
    if not args.skip_sb3:
        results["DQN (SB3 defaults)"] = train_sb3("dqn", args.steps, args.seed)
        results["PPO (SB3 defaults)"] = train_sb3("ppo", args.steps, args.seed)
    print(f"MSE of e_theta (rad^2) after {args.steps} iterations (seed {args.seed}):")
    print(f"  {'':20s} {'Figure 2':>10s} {'test mean':>10s}")
    for name, (figure2, test) in results.items():
        print(f"  {name:20s} {figure2:10.6f} {test:10.6f}")


if __name__ == "__main__":
    main()
