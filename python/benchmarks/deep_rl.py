"""Stable-Baselines3's DQN and PPO on the arm tracking task, scored as every other method of the comparison.

Each method trains for exactly ``--steps`` environment steps (the paper's 50 000 iterations) on
``cl_control/ArmTracking-v0`` in episodes of 2 000 control periods on references of the training distribution
(``reset(seed=s)`` for the first episode of seed ``s``, then the environment's own seeded draws), once per seed.
The networks see each error divided by its detectors' range (the observation space's bound), so that all three
inputs lie in [-1, 1]: the integral's range is 0.0025 rad·s, and unscaled it would be invisible next to the others.
The trained network is then evaluated greedily (``deterministic=True``) on every test and tuning reference of the
Rust report and on the Figure 2 reference: the voltages it chooses are replayed through the Rust task's own
evaluation loop (``cl_control.replay``), so each MSE is computed by the same code as the report's.
Each MSE is divided by the Ziegler–Nichols PID's on the same reference (``cl_control.evaluate_pid``), and the
ratios are summarised by ``cl_control.stats``, the bindings of the harness's own statistics (IQM, mean, median and
probability of improvement with 95 % stratified bootstrap intervals, the worst run, the performance profile;
the bootstrap seeded with the first seed, as the harness seeds it with the first master seed).
Every ``--eval-every`` steps the greedy policy is also scored on the test references (the learning curve).

The results go to ``<out>/<method>.json`` (format ``cl-control/external-method/1``) and ``<out>/results.md``;
each finished run is kept in ``<runs>/<method>-<seed>.json`` and reused unless ``--fresh``.
Not run in CI: it needs PyTorch. Regenerate the committed results (from the repository's root)::

    python python/benchmarks/deep_rl.py --out docs/results/deep-rl

with a Python that has ``cl_control`` and ``stable-baselines3`` installed (``docs/python.md``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

import cl_control
from cl_control.deep_rl_settings import ARM
from cl_control.provenance import versions
from cl_control import stats

FORMAT = "cl-control/external-method/1"

#: The settings of each method; everything not listed is Stable-Baselines3's default (``defaults`` below).
SETTINGS: dict[str, dict[str, Any]] = ARM

LABELS = {"dqn": "SB3 DQN (MLP 256x256)", "ppo": "SB3 PPO (MLP 64x64)"}

#: Constructor arguments that are not hyperparameters (logging, devices, seeding), left out of the recorded settings.
NOT_SETTINGS = {"verbose", "seed", "device", "tensorboard_log", "_init_setup_model", "stats_window_size"}


def effective_settings(method: str) -> dict[str, Any]:
    """Every hyperparameter of the method as the runs use it: Stable-Baselines3's defaults with ``SETTINGS`` over them."""
    import inspect

    from stable_baselines3 import DQN, PPO

    signature = inspect.signature({"dqn": DQN, "ppo": PPO}[method].__init__)
    defaults = {
        name: p.default
        for name, p in signature.parameters.items()
        if p.default is not inspect.Parameter.empty and name not in NOT_SETTINGS
    }
    return {"policy": "MlpPolicy", **defaults, **SETTINGS[method]}


Policy = Callable[[np.ndarray], np.ndarray]


class Evaluator:
    """The held-out references with the PID's MSE on each, and greedy scoring of a policy on them."""

    def __init__(self) -> None:
        gains = cl_control.tune_pid()
        self.gains = gains
        self.sets = {name: list(range(count)) for name, (_, count) in cl_control.REFERENCE_SETS.items()}
        self.pid = {
            name: [cl_control.evaluate_pid(gains.kp, gains.ti, gains.td, name, index=j).mse for j in indices]
            for name, indices in self.sets.items()
        }
        self.pid["figure2"] = [cl_control.evaluate_pid(gains.kp, gains.ti, gains.td).mse]

    def reference_seeds(self, name: str) -> list[int]:
        """The seeds of a held-out set's references, in index order."""
        first, count = cl_control.REFERENCE_SETS[name]
        return list(range(first, first + count))

    def mse(self, policy: Policy, name: str) -> list[float]:
        """The MSE of ``policy`` on every reference of ``name`` (a set or ``"figure2"``), rad², computed by the Rust
        evaluation loop from the voltages the policy chose; the references are stepped in lockstep, one batch."""
        options = (
            [{"reference": "figure2"}]
            if name == "figure2"
            else [{"reference": name, "index": j} for j in self.sets[name]]
        )
        envs = [cl_control.ArmTracking() for _ in options]
        obs = [env.reset(options=o)[0] for env, o in zip(envs, options)]
        volts: list[list[float]] = [[] for _ in envs]
        active = list(range(len(envs)))
        while active:
            actions = policy(np.stack([obs[i] for i in active]))
            still = []
            for i, action in zip(active, actions):
                obs[i], _, _, truncated, info = envs[i].step(int(action))
                volts[i].append(info["volt"])
                if not truncated:
                    still.append(i)
            active = still
        return [
            cl_control.replay(v, o["reference"], index=o.get("index")).mse for v, o in zip(volts, options)
        ]


#: The bound of each observation (the detectors' ranges): the networks see ``observation / SCALE``, in [-1, 1].
SCALE = cl_control.ArmTracking().observation_space.high


def scaled(observation: np.ndarray) -> np.ndarray:
    """The network's input for an observation (or a batch of them)."""
    return observation / SCALE


def make_model(method: str, seed: int, episode_steps: int):
    """A fresh DQN or PPO model on ``ArmTracking-v0`` with episodes of ``episode_steps`` periods, scaled observations."""
    import gymnasium as gym
    from gymnasium.wrappers import TransformObservation
    from stable_baselines3 import DQN, PPO

    raw = gym.make("cl_control/ArmTracking-v0", steps=episode_steps)
    space = gym.spaces.Box(-1.0, 1.0, shape=SCALE.shape, dtype=np.float64)
    env = TransformObservation(raw, scaled, space)
    algorithm = {"dqn": DQN, "ppo": PPO}[method]
    return algorithm("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **SETTINGS[method])


def weights(model) -> dict[str, Any]:
    """The parameters the method keeps: the network that acts, and the rest (a target network, a critic)."""
    policy = model.policy
    if hasattr(policy, "q_net"):
        acting = sum(p.numel() for p in policy.q_net.parameters())
        other = sum(p.numel() for p in policy.q_net_target.parameters())
        parts = {"q_net": acting, "q_net_target": other}
    else:
        total = sum(p.numel() for p in policy.parameters())
        actor = policy.mlp_extractor.policy_net, policy.action_net
        acting = sum(p.numel() for m in actor for p in m.parameters())
        other = total - acting
        parts = {"actor": acting, "critic": other}
    itemsize = next(policy.parameters()).element_size()
    return {"kind": "weights", "count": acting, "bytes": (acting + other) * itemsize, "parts": parts, "itemsize": itemsize}


def train_run(method: str, seed: int, args: argparse.Namespace, evaluator: Evaluator) -> dict[str, Any]:
    """Trains one model for ``args.steps`` steps, scoring the test set every ``args.eval_every`` steps; the run's record."""
    from stable_baselines3.common.callbacks import BaseCallback

    curve: list[dict[str, Any]] = []
    spent = {"cpu": 0.0, "wall": 0.0}

    class Checkpoints(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps % args.eval_every == 0 and self.num_timesteps < args.steps:
                cpu, wall = time.process_time(), time.perf_counter()
                curve.append({"steps": self.num_timesteps, "mse": evaluator.mse(greedy(self.model), "test")})
                spent["cpu"] += time.process_time() - cpu
                spent["wall"] += time.perf_counter() - wall
            return True

    cpu, wall = time.process_time(), time.perf_counter()
    model = make_model(method, seed, args.episode_steps)
    model.learn(total_timesteps=args.steps, callback=Checkpoints())
    cpu, wall = time.process_time() - cpu - spent["cpu"], time.perf_counter() - wall - spent["wall"]
    if model.num_timesteps != args.steps:
        raise RuntimeError(f"{method} seed {seed} took {model.num_timesteps} steps, not {args.steps}")
    policy = greedy(model)
    final = {name: evaluator.mse(policy, name) for name in ("test", "tuning", "figure2")}
    curve.append({"steps": args.steps, "mse": final["test"]})
    return {
        "method": method,
        "seed": seed,
        "steps": args.steps,
        "mse": final,
        "curve": curve,
        "memory": weights(model),
        "cpu_seconds": cpu,
        "wall_seconds": wall,
        "evaluation_cpu_seconds": spent["cpu"],
    }


def greedy(model) -> Policy:
    """The model's deterministic action for a batch of observations."""
    return lambda batch: model.predict(scaled(batch), deterministic=True)[0]


def runs_of(method: str, args: argparse.Namespace, evaluator: Evaluator) -> list[dict[str, Any]]:
    """Every seed's run record, trained now or read from ``args.runs``."""
    records = []
    for seed in args.seeds:
        path = args.runs / f"{method}-{seed}.json"
        if path.exists() and not args.fresh:
            record = json.loads(path.read_text())
            if record["steps"] != args.steps or len(record["curve"]) != args.steps // args.eval_every:
                raise SystemExit(f"{path} was made with other --steps or --eval-every: remove it or use --fresh")
        else:
            record = train_run(method, seed, args, evaluator)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(record))
        print(
            f"{method} seed {seed}: test mean ratio {mean_ratio(record['mse']['test'], evaluator.pid['test']):.3f}, "
            f"{record['cpu_seconds']:.1f} s CPU",
            flush=True,
        )
        records.append(record)
    return records


def mean_ratio(mse: list[float], pid: list[float]) -> float:
    """The mean over references of the ratio to the PID."""
    return float(np.mean(np.array(mse) / np.array(pid)))


def set_block(name: str, records: list[dict[str, Any]], evaluator: Evaluator, seed: int) -> dict[str, Any]:
    """The set's reference seeds, PID MSEs, per-run MSEs and the harness's figures over them."""
    runs = [{"seed": r["seed"], "mse": r["mse"][name]} for r in records]
    rows = [(r["seed"], 0, r["mse"][name]) for r in records]
    report = stats.set_report(name, evaluator.reference_seeds(name), evaluator.pid[name], rows, seed=seed)
    return {
        "reference_seeds": report["reference_seeds"],
        "pid_mse": report["pid_mse"],
        "runs": runs,
        "summary": report["summary"],
        "worst_run": report["worst_run"],
        "profile": report["profile"],
    }


def method_result(method: str, records: list[dict[str, Any]], args: argparse.Namespace, evaluator: Evaluator):
    """The external-method file of one method."""
    seed = args.seeds[0]
    pid_test = evaluator.pid["test"]
    checkpoints = [c["steps"] for c in records[0]["curve"]]
    curve = []
    for k, steps in enumerate(checkpoints):
        runs = [{"seed": r["seed"], "mse": r["curve"][k]["mse"]} for r in records]
        ratios = [np.array(run["mse"]) / np.array(pid_test) for run in runs]
        curve.append({"steps": steps, "test_mean_ratio": float(np.mean(ratios)), "runs": runs})
    iqm_curve = stats.curve([[c["mse"] for c in run["runs"]] for run in curve], pid_test, "iqm", seed=seed)
    cpu = [r["cpu_seconds"] for r in records]
    return {
        "format": FORMAT,
        "method": method,
        "label": LABELS[method],
        "steps": args.steps,
        "memory": records[0]["memory"],
        "cpu_seconds_per_run": float(np.mean(cpu)),
        "cpu_seconds": cpu,
        "wall_seconds": [r["wall_seconds"] for r in records],
        "evaluation_cpu_seconds": [r["evaluation_cpu_seconds"] for r in records],
        "seeds": list(args.seeds),
        "episode_steps": args.episode_steps,
        "observation_scale": SCALE.tolist(),
        "settings": effective_settings(method),
        "settings_changed_from_defaults": sorted(SETTINGS[method]),
        "bootstrap": {"seed": seed, "resamples": stats.DEFAULT_RESAMPLES, "confidence": stats.DEFAULT_CONFIDENCE},
        "pid_gains": evaluator.gains._asdict(),
        "test": set_block("test", records, evaluator, seed),
        "tuning": set_block("tuning", records, evaluator, seed),
        "figure2": {
            "pid_mse": evaluator.pid["figure2"][0],
            "runs": [{"seed": r["seed"], "mse": r["mse"]["figure2"][0]} for r in records],
        },
        "curve": curve,
        "test_iqm_curve": iqm_curve,
        "versions": versions(),
    }


def cell(estimate: dict[str, Any]) -> str:
    """A point estimate with its interval, as the report's tables print it."""
    i = estimate["interval"]
    return f"{estimate['point']:.3f} [{i['lower']:.3f}, {i['upper']:.3f}]"


def markdown(results: list[dict[str, Any]]) -> str:
    """The short table of the results."""
    lines = [
        "# Deep RL on the arm tracking task (Stable-Baselines3)",
        "",
        "Ratios of MSE to the Ziegler–Nichols PID's on the same reference, after exactly "
        f"{results[0]['steps']} training steps; 95 % stratified bootstrap intervals "
        f"({results[0]['bootstrap']['resamples']} resamples, seed {results[0]['bootstrap']['seed']}). "
        "Figure 2: the mean over runs of the ratio on the Figure 2 reference. "
        "Weights: the parameters of the network that acts (README.md, Memory). "
        "Generated by `python/benchmarks/deep_rl.py` (see README.md).",
        "",
        "| method | set | runs × refs | IQM | mean | median | P(better than PID) | worst | Figure 2 | weights | CPU s/run |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        figure2 = np.mean([run["mse"] for run in r["figure2"]["runs"]]) / r["figure2"]["pid_mse"]
        for name in ("test", "tuning"):
            s = r[name]["summary"]
            shape = f"{len(r[name]['runs'])} × {len(r[name]['reference_seeds'])}"
            lines.append(
                f"| {r['label']} | {name} | {shape} | {cell(s['iqm'])} | {cell(s['mean'])} | {cell(s['median'])} "
                f"| {cell(s['probability_of_improvement'])} | {s['worst']['value']:.3f} | {figure2:.3f} "
                f"| {r['memory']['count']} | {r['cpu_seconds_per_run']:.1f} |"
            )
    lines += ["", "Learning curve: mean test ratio at each checkpoint (IQM with its interval in the JSON files).", ""]
    lines.append("| steps | " + " | ".join(r["label"] for r in results) + " |")
    lines.append("|---" * (len(results) + 1) + "|")
    for k, point in enumerate(results[0]["curve"]):
        lines.append(
            f"| {point['steps']} | " + " | ".join(f"{r['curve'][k]['test_mean_ratio']:.3f}" for r in results) + " |"
        )
    return "\n".join(lines) + "\n"


def require_sb3():
    """PyTorch (returned) and Stable-Baselines3, or an exit saying how to install them."""
    try:
        import stable_baselines3  # noqa: F401
        import torch
    except ImportError as e:
        raise SystemExit(
            f"{e.name or 'torch'} is not installed: this benchmark trains DQN and PPO with PyTorch and "
            "Stable-Baselines3.\n"
            "  pip install torch --index-url https://download.pytorch.org/whl/cpu\n"
            '  pip install "./python[examples]"\n'
            "To compare CL and the PID without them: python python/examples/sb3_compare.py --skip-sb3"
        ) from None
    return torch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", choices=sorted(SETTINGS), default=["dqn", "ppo"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3, 4, 5], help="one run per seed")
    parser.add_argument("--steps", type=int, default=50_000, help="training steps per run")
    parser.add_argument("--eval-every", type=int, default=5_000, help="steps between learning-curve points")
    parser.add_argument("--episode-steps", type=int, default=2_000, help="control periods per training episode")
    parser.add_argument("--out", type=Path, default=Path("target/deep-rl"), help="directory of the results")
    parser.add_argument("--runs", type=Path, default=Path("target/deep-rl/runs"), help="directory of finished runs")
    parser.add_argument("--fresh", action="store_true", help="retrain runs already in --runs")
    parser.add_argument("--threads", type=int, default=1, help="PyTorch CPU threads")
    args = parser.parse_args()
    if args.steps % args.eval_every != 0:
        parser.error(f"--steps {args.steps} must be a multiple of --eval-every {args.eval_every}")

    torch = require_sb3()
    torch.set_num_threads(args.threads)
    evaluator = Evaluator()
    records = {m: runs_of(m, args, evaluator) for m in args.methods}
    results = [method_result(m, records[m], args, evaluator) for m in args.methods]
    args.out.mkdir(parents=True, exist_ok=True)
    for r in results:
        (args.out / f"{r['method']}.json").write_text(json.dumps(r, indent=1) + "\n")
    (args.out / "results.md").write_text(markdown(results))
    print(markdown(results), file=sys.stdout)


if __name__ == "__main__":
    main()
