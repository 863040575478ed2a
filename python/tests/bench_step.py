"""The cost of training and stepping from Python (not a test: run ``python tests/bench_step.py``).

Measured side by side in one process, so that a loaded machine slows both sides of each ratio alike:

- a training iteration of ``Learner.train`` (the loop in Rust, one call per batch) against the harness's own
  training run (``TrainingRun`` as ``cl-bench train`` runs it, timed inside Rust): target <= 1.5 x;
- one ``ArmTracking.step`` (bare, continuous, through ``gymnasium.make``'s wrappers) and a training iteration
  driven step by step from Python (``select``, ``env.step``, ``learn``), printed for reference, with no target.

Each figure is the median of ``--repeats`` alternating runs. The exit status is 3 when a target is missed (and
anything else but 0 when the script itself fails), so that a caller can tell a slow run from a broken one.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import gymnasium as gym

import cl_control
from cl_control import Learner, arm_problem, arm_values
from cl_control import _native

#: The largest ratio of a ``Learner.train`` iteration to the harness's.
TRAIN_RATIO_TARGET = 1.5


def per_step(env, steps: int) -> float:
    """Seconds per step of one run of `steps` steps (episodes restarted as needed)."""
    env.reset(seed=0)
    start = time.perf_counter()
    for done in range(steps):
        _, _, _, truncated, _ = env.step(done % 17 if not env.unwrapped.continuous else [0.5])
        if truncated:
            env.reset()
    return (time.perf_counter() - start) / steps


def python_loop(iterations: int) -> float:
    """Seconds per training iteration driven from Python: select, one environment step, learn."""
    learner = Learner(**arm_problem(), config="recommended", seed=1)
    env = cl_control.ArmTracking(steps=iterations)
    obs, _ = env.reset(seed=1)
    values = arm_values(obs)
    start = time.perf_counter()
    for _ in range(iterations):
        action = learner.select(values)
        obs, reward, _, _, _ = env.step(action)
        following = arm_values(obs)
        learner.learn(values, action, reward, following)
        values = following
    return (time.perf_counter() - start) / iterations


def train_pair(config: str, iterations: int, seed: int) -> tuple[float, float]:
    """Seconds per iteration of ``Learner.train`` (the whole call, from Python) and of the harness's run."""
    learner = Learner(**arm_problem(), config=config, seed=seed)
    start = time.perf_counter()
    learner.train(iterations, reference_seed=seed)
    ours = (time.perf_counter() - start) / iterations
    _, harness = _native._harness_run(config, iterations, seed, seed)
    return ours, harness


TARGET_MISSED = 3
"""The exit status of a run that missed a target."""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=20_000, help="training iterations per run")
    parser.add_argument("--steps", type=int, default=20_000, help="environment steps per run")
    parser.add_argument("--repeats", type=int, default=5, help="runs per figure (the median is printed)")
    args = parser.parse_args()
    missed = []
    for config in ("recommended", "paper"):
        pairs = [train_pair(config, args.iterations, seed) for seed in range(args.repeats)]
        ours = statistics.median(p[0] for p in pairs)
        harness = statistics.median(p[1] for p in pairs)
        ratio = statistics.median(p[0] / p[1] for p in pairs)
        verdict = "met" if ratio <= TRAIN_RATIO_TARGET else "MISSED"
        print(
            f"Learner.train, {config:11s}  {ours * 1e6:6.2f} us/iteration, harness {harness * 1e6:6.2f} us: "
            f"{ratio:.2f} x (target <= {TRAIN_RATIO_TARGET} x: {verdict})"
        )
        if ratio > TRAIN_RATIO_TARGET:
            missed.append(f"Learner.train ({config}) costs {ratio:.2f} x the harness's iteration")
    loop = statistics.median(python_loop(args.iterations // 4) for _ in range(args.repeats))
    print(f"training step by step from Python  {loop * 1e6:6.2f} us/iteration (no target)")
    for name, make in [
        ("ArmTracking.step, Discrete", lambda: cl_control.ArmTracking()),
        ("ArmTracking.step, continuous", lambda: cl_control.ArmTracking(continuous=True)),
        ("gym.make('cl_control/ArmTracking-v0')", lambda: gym.make("cl_control/ArmTracking-v0")),
    ]:
        median = statistics.median(per_step(make(), args.steps) for _ in range(args.repeats))
        print(f"{name:38s} {median * 1e6:6.2f} us/step (no target)")
    for m in missed:
        print(f"target missed: {m}", file=sys.stderr)
    return TARGET_MISSED if missed else 0


if __name__ == "__main__":
    sys.exit(main())
