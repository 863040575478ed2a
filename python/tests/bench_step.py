"""The cost of one environment step from Python (not a test: run ``python tests/bench_step.py``).

Prints the best and the median over repeats of the time per ``env.step`` for the bare environment and for the one
``gymnasium.make`` returns (with its checker and order wrappers), and the Rust task's own step for comparison.
"""

import statistics
import time

import gymnasium as gym

import cl_control


def per_step(env, steps: int, repeats: int = 7) -> tuple[float, float]:
    """Best and median seconds per step over `repeats` runs of `steps` steps (episodes restarted as needed)."""
    times = []
    for r in range(repeats):
        env.reset(seed=r)
        done = 0
        start = time.perf_counter()
        while done < steps:
            _, _, _, truncated, _ = env.step(done % 17)
            done += 1
            if truncated:
                env.reset()
        times.append((time.perf_counter() - start) / steps)
    return min(times), statistics.median(times)


def main() -> None:
    steps = 20_000
    bare = per_step(cl_control.ArmTracking(), steps)
    made = per_step(gym.make("cl_control/ArmTracking-v0"), steps)
    cont = per_step(cl_control.ArmTracking(continuous=True), steps)
    for name, (best, median) in [
        ("ArmTracking.step, Discrete", bare),
        ("ArmTracking.step, continuous", cont),
        ("gym.make('cl_control/ArmTracking-v0')", made),
    ]:
        print(f"{name:40s} best {best * 1e6:6.2f} us, median {median * 1e6:6.2f} us")
    print(f"target: <= 10 us per step (bare, best batch): {'met' if bare[0] <= 10e-6 else 'NOT MET'}")

if __name__ == "__main__":
    main()
