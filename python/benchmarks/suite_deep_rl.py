"""Stable-Baselines3's DQN and PPO on every task of the benchmark suite, with the suite's budget and master seeds,
scored by the Rust tasks' own evaluation loops: the deep-RL rows of ``cargo xtask suite``.

For each task and method, one run per master seed trains for exactly the task's budget of control periods (read
from the Rust suite, ``cl_control.suite_plan``) on the task's Gymnasium environment (``TASKS``), its episodes the
Rust training run's of the seed (``reset(seed=s)``, then the environment's seeded next starts; a vectorised run's
copy ``i`` follows seed ``s + i``). The hyperparameters are RL Baselines3 Zoo's tuned sets for the closest task
(``ZOO``; each task's ``choice``: the set, and why it is the closest), the zoo's ``n_timesteps`` replaced by the
suite's budget. The paper's arm (``cl_control/ArmTracking-v0``) takes instead the arm comparison's own sets and
episodes (``python/benchmarks/deep_rl.py``, ``ARM_SET``): episodes of 2 000 periods, the first on the reference the
Rust training stream of seed ``s`` draws (``reset(seed=s)``), the next ones on references of the training
distribution drawn by the environment's seeded generator. The networks see each observation divided by its bound
(the observation space's), so that every input lies in [-1, 1]; where the zoo's set normalises (``normalize:
true``), a ``VecNormalize`` does so on top, and its statistics, frozen, feed the greedy policy.

After training, and at each of the suite's checkpoints, the network acts greedily (``deterministic=True``) on
every held-out case; the actions it chooses are replayed through the Rust task's evaluation loop
(``swingup_replay``, ``balance_replay``, ``tracking_replay``; the arm's voltages through ``replay``, on the
references of ``REFERENCE_SETS``), so each score is computed by the code that scores the suite's other methods. At
a checkpoint only the test cases are scored (the suite's curve); at the end both sets.

Each finished run is kept in ``<runs>/<task>-<method>-<seed>.json`` and reused (``--fresh`` retrains), so the
runs can be sharded by ``--task``, ``--method`` and ``--seeds`` and a stopped benchmark resumes. Every invocation
then rewrites ``<out>/<task>-<method>.json`` (format ``cl-control/suite-method/1``, documented in
``docs/results/suite/deep-rl/README.md``) for each task and method it was given, from every finished run of the
suite's first master seeds without a gap (a kept run after a missing seed waits for it). The Rust suite reads
those files (``crates/cl-suite/src/external.rs``).
Not run in CI: it needs PyTorch. From the repository's root::

    python python/benchmarks/suite_deep_rl.py --task pendulum-balance --method ppo --seeds 2028

with a Python that has ``cl_control`` and ``stable-baselines3`` installed (``docs/python.md``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time
from pathlib import Path
from typing import Any, Callable, NamedTuple

import numpy as np

import cl_control
from cl_control.deep_rl_settings import ARM as ARM_SETTINGS
from cl_control.provenance import versions

FORMAT = "cl-control/suite-method/1"

#: Where the tuned sets come from: the file of RL Baselines3 Zoo and the version of it that was read.
ZOO_FILES = {
    "dqn": {"file": "hyperparams/dqn.yml", "commit": "019107eb14187e85dd4cc72076390376662609b4"},
    "ppo": {"file": "hyperparams/ppo.yml", "commit": "00128b5d46d497b772f3bd891ae9f520919e8971"},
}

#: RL Baselines3 Zoo's tuned sets used here, as the zoo's files give them (without ``n_timesteps`` and ``policy``,
#: always ``MlpPolicy``): ``n_envs`` and ``normalize`` are the zoo's keys for the vectorised environment and
#: ``VecNormalize``; the rest are the algorithm's arguments.
ZOO: dict[tuple[str, str], dict[str, Any]] = {
    ("dqn", "MountainCar-v0"): {
        "learning_rate": 4e-3,
        "batch_size": 128,
        "buffer_size": 10_000,
        "learning_starts": 1_000,
        "gamma": 0.98,
        "target_update_interval": 5_000,
        "train_freq": 16,
        "gradient_steps": 8,
        "exploration_fraction": 0.2,
        "exploration_final_eps": 0.07,
        "policy_kwargs": {"net_arch": [256, 256]},
    },
    # The zoo's CartPole-v1 and Acrobot-v1 sets for DQN are the same values.
    ("dqn", "CartPole-v1"): {
        "learning_rate": 2.5e-4,
        "batch_size": 512,
        "buffer_size": 100_000,
        "learning_starts": 0,
        "gamma": 0.99,
        "target_update_interval": 5_000,
        "train_freq": 16,
        "gradient_steps": 4,
        "exploration_fraction": 0.06,
        "exploration_final_eps": 0.11,
    },
    ("ppo", "Pendulum-v1"): {
        "n_envs": 4,
        "n_steps": 1024,
        "gae_lambda": 0.95,
        "gamma": 0.9,
        "n_epochs": 10,
        "ent_coef": 0.0,
        "learning_rate": 1e-3,
        "clip_range": 0.2,
        "use_sde": True,
        "sde_sample_freq": 4,
    },
    ("ppo", "Acrobot-v1"): {
        "normalize": True,
        "n_envs": 16,
        "n_steps": 256,
        "gae_lambda": 0.94,
        "gamma": 0.99,
        "n_epochs": 4,
        "ent_coef": 0.0,
    },
    ("ppo", "Reacher-v2"): {
        "normalize": True,
        "n_envs": 1,
        "batch_size": 32,
        "n_steps": 512,
        "gamma": 0.9,
        "learning_rate": 0.000104019,
        "ent_coef": 7.52585e-08,
        "clip_range": 0.3,
        "n_epochs": 5,
        "gae_lambda": 1.0,
        "max_grad_norm": 0.9,
        "vf_coef": 0.950368,
    },
}

#: The paper's arm takes the arm comparison's own sets (``deep_rl.SETTINGS``, docs/results/deep-rl/README.md) in
#: that comparison's training episodes of ``ARM_EPISODE`` periods, so that the suite's rows of the arm are that
#: comparison's methods, trained and scored at the suite's seeds and cases. ``ARM_SET`` names them in ``CHOICE``.
ARM_SET = "the arm comparison"
#: The arm comparison's training episode: 2 000 periods (``deep_rl.py --episode-steps``' default), PPO's rollout.
ARM_EPISODE = 2_000
SETS: dict[tuple[str, str], dict[str, Any]] = {
    **ZOO,
    **{(m, ARM_SET): {"episode_steps": ARM_EPISODE, **s} for m, s in ARM_SETTINGS.items()},
}
#: Where each collection of sets comes from, as a file's ``source`` gives it.
ORIGIN = {
    "zoo": "RL Baselines3 Zoo (DLR-RM/rl-baselines3-zoo), tuned hyperparameters",
    ARM_SET: "the arm comparison's settings (python/benchmarks/deep_rl.py, docs/results/deep-rl/README.md)",
}

#: Keys of a zoo set that a discrete action space cannot take, left out with this reason.
DROPPED = {
    "use_sde": "generalised state-dependent exploration (gSDE) is for continuous actions; the suite's are discrete",
    "sde_sample_freq": "gSDE's resampling period, without gSDE",
}


class Task(NamedTuple):
    """A suite task as this benchmark trains and scores it."""

    #: The Gymnasium environment's id.
    env: str
    #: The score of a list of actions on a held-out case ``(set, index)``, by the Rust task's evaluation loop.
    score: Callable[[list[int], tuple[str, int]], float]
    #: The number of cases of each held-out set.
    sets: Callable[[], dict[str, int]]
    #: The zoo's task whose set each method takes, and why it is the closest (``ARM_SET``: the arm comparison's).
    choice: dict[str, tuple[str, str]]
    #: The reset options of held-out case ``index`` of set ``name`` (the arm names its references, the other
    #: tasks their starts).
    case: Callable[[str, int], dict[str, Any]] = lambda name, index: {"start": name, "index": index}


def _swing(name: str) -> Callable[[list[int], tuple[str, int]], float]:
    return lambda actions, case: cl_control.swingup_replay(name, actions, case).mean_cost


def _tracking(name: str) -> Callable[[list[int], tuple[str, int]], float]:
    return lambda actions, case: cl_control.tracking_replay(name, actions, case).score


ACROBOT_DQN = (
    "CartPole-v1",
    "the zoo tunes DQN on no tracking task; its discrete-action control sets are CartPole-v1's and Acrobot-v1's, "
    "the same values in this version: Acrobot-v1 is links under gravity driven by a discrete torque",
)

def _arm(actions: list[int], case: tuple[str, int]) -> float:
    return cl_control.replay([ARM_VOLTS[a] for a in actions], case[0], index=case[1]).mse


#: The arm's voltage of each action, V.
ARM_VOLTS = cl_control.ArmTracking().voltages

TASKS: dict[str, Task] = {
    "arm": Task(
        "cl_control/ArmTracking-v0",
        _arm,
        lambda: {name: count for name, (_, count) in cl_control.REFERENCE_SETS.items()},
        {
            m: (ARM_SET, "the paper's arm is the task the arm comparison set these for (its own deep-RL rows)")
            for m in ("dqn", "ppo")
        },
        lambda name, index: {"reference": name, "index": index},
    ),
    "pendulum-swingup": Task(
        "cl_control/PendulumSwingUp-v0",
        _swing("pendulum"),
        lambda: cl_control.swingup_sets("pendulum"),
        {
            "ppo": ("Pendulum-v1", "the same rod, torque limit and cost; the zoo's set is for continuous torques"),
            "dqn": (
                "MountainCar-v0",
                "the zoo's discrete-action task that, like the torque-limited swing-up, needs energy pumped "
                "back and forth because the input cannot climb directly (Pendulum-v1 has no DQN set: its actions "
                "are continuous)",
            ),
        },
    ),
    "cartpole-swingup": Task(
        "cl_control/CartPoleSwingUp-v0",
        _swing("cartpole"),
        lambda: cl_control.swingup_sets("cartpole"),
        {
            "ppo": (
                "Acrobot-v1",
                "the zoo's underactuated swing-up (a hanging link raised by pumping energy through one actuator), "
                "which the task is; CartPole-v1's set tunes balancing from upright with a reward for staying alive",
            ),
            "dqn": (
                "CartPole-v1",
                "the same cart and pole with discrete forces (the zoo's Acrobot-v1 set, the underactuated "
                "swing-up, is the same values)",
            ),
        },
    ),
    "pendulum-balance": Task(
        "cl_control/PendulumBalance-v0",
        lambda actions, case: cl_control.balance_replay(actions, case).mean_square_angle,
        cl_control.balance_sets,
        {
            "ppo": ("Pendulum-v1", "a torque-driven pendulum with a cost of its angle from upright"),
            "dqn": ("CartPole-v1", "the zoo's discrete-action balancing task: keep a pole upright from near it"),
        },
    ),
    "arm-load": Task(
        "cl_control/ArmVariableLoad-v0",
        _tracking("armload"),
        lambda: cl_control.tracking_sets("armload"),
        {
            "ppo": (
                "Pendulum-v1",
                "one joint driven against gravity by a bounded input with a cost of its angle's error: the zoo "
                "has no one-joint tracking task",
            ),
            "dqn": ACROBOT_DQN,
        },
    ),
    "two-link": Task(
        "cl_control/TwoLinkTracking-v0",
        _tracking("twolink"),
        lambda: cl_control.tracking_sets("twolink"),
        {
            "ppo": ("Reacher-v2", "a two-link planar arm driven to a target: the zoo's closest tracking task"),
            "dqn": ACROBOT_DQN,
        },
    ),
}

LABELS = {"dqn": "SB3 DQN", "ppo": "SB3 PPO"}
#: The row's name in the suite's tables.
ROW = {"dqn": "sb3-dqn", "ppo": "sb3-ppo"}
#: Constructor arguments that are not hyperparameters (logging, devices, seeding), left out of the recorded settings.
NOT_SETTINGS = {"verbose", "seed", "device", "tensorboard_log", "_init_setup_model", "stats_window_size"}


def zoo_set(task: str, method: str) -> tuple[str, dict[str, Any], dict[str, str]]:
    """The zoo's task (or ``ARM_SET``), its set as used (the keys of ``DROPPED`` left out) and the keys left out
    with why."""
    zoo_task = TASKS[task].choice[method][0]
    full = SETS[(method, zoo_task)]
    used = {k: v for k, v in full.items() if k not in DROPPED}
    return zoo_task, used, {k: DROPPED[k] for k in full if k in DROPPED}


#: The keys of a set that shape the environment, not the algorithm: the zoo's vectorised copies and
#: ``VecNormalize``, and the arm's training episode (``ArmTracking``'s ``steps``).
ENVIRONMENT_KEYS = ("n_envs", "normalize", "episode_steps")


def algorithm_arguments(used: dict[str, Any]) -> dict[str, Any]:
    """The algorithm's constructor arguments of a set (without the environment's keys)."""
    return {k: v for k, v in used.items() if k not in ENVIRONMENT_KEYS}


def effective_settings(method: str, used: dict[str, Any]) -> dict[str, Any]:
    """Every hyperparameter as the runs use it: Stable-Baselines3's defaults with the zoo's set over them."""
    import inspect

    from stable_baselines3 import DQN, PPO

    signature = inspect.signature({"dqn": DQN, "ppo": PPO}[method].__init__)
    defaults = {
        name: p.default
        for name, p in signature.parameters.items()
        if p.default is not inspect.Parameter.empty and name not in NOT_SETTINGS
    }
    episode = {"episode_steps": used["episode_steps"]} if "episode_steps" in used else {}
    return {
        "policy": "MlpPolicy",
        "n_envs": used.get("n_envs", 1),
        "normalize": bool(used.get("normalize", False)),
        **episode,
        **defaults,
        **algorithm_arguments(used),
    }


def settings_key(settings: dict[str, Any], iterations: int) -> str:
    """A digest of the settings and the budget: a kept run made with others is not reused."""
    text = json.dumps({"settings": settings, "iterations": iterations}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class Scaled:
    """Divides an observation (or a batch) by the environment's bound, so that every input lies in [-1, 1]."""

    def __init__(self, high: np.ndarray) -> None:
        self.high = np.asarray(high, dtype=np.float64)

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        return observation / self.high


def make_env(task: str, used: dict[str, Any]):
    """The task's training environment with scaled observations (a function SB3's vectorisers call once per copy),
    its episodes of ``used["episode_steps"]`` periods where the set gives them (the arm's)."""
    import gymnasium as gym
    from gymnasium.wrappers import TransformObservation

    episode = {"steps": used["episode_steps"]} if "episode_steps" in used else {}
    raw = gym.make(TASKS[task].env, **episode)
    scale = Scaled(raw.observation_space.high)
    space = gym.spaces.Box(-1.0, 1.0, shape=raw.observation_space.shape, dtype=np.float64)
    return TransformObservation(raw, scale, space)


def make_model(task: str, method: str, seed: int, used: dict[str, Any]):
    """A fresh model of ``method`` on ``used.n_envs`` copies of the task's environment, seeded by ``seed``."""
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    venv = make_vec_env(lambda: make_env(task, used), n_envs=used.get("n_envs", 1), seed=seed)
    if used.get("normalize"):
        venv = VecNormalize(venv, gamma=used.get("gamma", 0.99))
    algorithm = {"dqn": DQN, "ppo": PPO}[method]
    return algorithm("MlpPolicy", venv, seed=seed, verbose=0, device="cpu", **algorithm_arguments(used))


def greedy(model, task: str) -> Callable[[np.ndarray], np.ndarray]:
    """The model's deterministic action for a batch of raw observations (scaled, then normalised with the frozen
    statistics where the run normalises)."""
    from stable_baselines3.common.vec_env import VecNormalize

    import gymnasium as gym

    high = gym.make(TASKS[task].env).observation_space.high
    scale = Scaled(high)
    venv = model.get_env()
    normalise = venv.normalize_obs if isinstance(venv, VecNormalize) else (lambda x: x)
    return lambda batch: model.predict(normalise(scale(batch)), deterministic=True)[0]


def scores(task: str, policy: Callable[[np.ndarray], np.ndarray], set_name: str) -> list[float]:
    """The task's score of ``policy`` on every case of ``set_name``, computed by the Rust evaluation loop from the
    actions the policy chose; the cases are stepped in lockstep, one batch per period."""
    import gymnasium as gym

    count = TASKS[task].sets()[set_name]
    envs = [gym.make(TASKS[task].env).unwrapped for _ in range(count)]
    obs = [env.reset(options=TASKS[task].case(set_name, j))[0] for j, env in enumerate(envs)]
    actions: list[list[int]] = [[] for _ in envs]
    active = list(range(count))
    while active:
        chosen = policy(np.stack([obs[i] for i in active]))
        still = []
        for i, a in zip(active, chosen):
            obs[i], _, terminated, truncated, _ = envs[i].step(int(a))
            actions[i].append(int(a))
            if not (terminated or truncated):
                still.append(i)
        active = still
    return [TASKS[task].score(a, (set_name, j)) for j, a in enumerate(actions)]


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
    return {"kind": "weights", "count": acting, "bytes": (acting + other) * itemsize, "parts": parts}


def train_run(task: str, method: str, seed: int, plan_task: Any, used: dict[str, Any]) -> dict[str, Any]:
    """Trains one run for the task's budget, scoring the test cases at each checkpoint; the run's record."""
    from stable_baselines3.common.callbacks import BaseCallback

    budget = plan_task.iterations
    curve: list[list[float]] = []
    spent = {"cpu": 0.0, "wall": 0.0}

    class Checkpoints(BaseCallback):
        """Scores the test cases at each checkpoint before the last; stops an on-policy run at the budget (a rollout
        that ends exactly there is trained on, as the arm comparison's last one is)."""

        def _on_step(self) -> bool:
            n = self.num_timesteps
            if n in plan_task.checkpoints and n < budget and len(curve) < plan_task.checkpoints.index(n) + 1:
                cpu, wall = time.process_time(), time.perf_counter()
                curve.append(scores(task, greedy(self.model, task), "test"))
                spent["cpu"] += time.process_time() - cpu
                spent["wall"] += time.perf_counter() - wall
            return method == "dqn" or n < budget or n % (self.model.n_steps * self.model.n_envs) == 0

    cpu, wall = time.process_time(), time.perf_counter()
    model = make_model(task, method, seed, used)
    model.learn(total_timesteps=budget, callback=Checkpoints())
    cpu, wall = time.process_time() - cpu - spent["cpu"], time.perf_counter() - wall - spent["wall"]
    if model.num_timesteps != budget:
        raise RuntimeError(f"{task} {method} seed {seed} took {model.num_timesteps} steps, not {budget}")
    if len(curve) != len(plan_task.checkpoints) - 1:
        raise RuntimeError(f"{task} {method} seed {seed} scored {len(curve)} checkpoints before its end")
    cpu_eval, wall_eval = time.process_time(), time.perf_counter()
    policy = greedy(model, task)
    final = {name: scores(task, policy, name) for name in ("test", "tuning")}
    curve.append(final["test"])
    return {
        "seed": seed,
        "steps": budget,
        "test": final["test"],
        "tuning": final["tuning"],
        "curve": curve,
        "memory": weights(model),
        "cpu_seconds": cpu,
        "wall_seconds": wall,
        "evaluation_cpu_seconds": spent["cpu"] + time.process_time() - cpu_eval,
        "evaluation_wall_seconds": spent["wall"] + time.perf_counter() - wall_eval,
    }


def run_path(runs: Path, task: str, method: str, seed: int) -> Path:
    return runs / f"{task}-{method}-{seed}.json"


def read_run(path: Path, key: str) -> dict[str, Any]:
    """A kept run, refused if it was made with other settings or another budget."""
    record = json.loads(path.read_text())
    if record.get("settings_key") != key:
        raise SystemExit(f"{path} was made with other settings or another budget: remove it or use --fresh")
    return record


def method_file(task: str, method: str, plan: Any, runs: Path) -> dict[str, Any] | None:
    """The suite-method file of ``task`` and ``method`` from every kept run of the plan's seeds (None if none)."""
    plan_task = next(t for t in plan.tasks if t.name == task)
    zoo_task, used, _ = zoo_set(task, method)
    settings = effective_settings(method, used)
    key = settings_key(settings, plan_task.iterations)
    # The file holds the runs of the first master seeds, without a gap (the suite's rows are one run per master
    # seed, the first ones): a kept run after a missing seed waits for it.
    records = []
    for s in plan.seeds:
        if not run_path(runs, task, method, s).exists():
            break
        records.append(read_run(run_path(runs, task, method, s), key))
    waiting = [s for s in plan.seeds[len(records):] if run_path(runs, task, method, s).exists()]
    if waiting:
        missing = plan.seeds[len(records)]
        print(f"{task} {method}: the runs of seeds {waiting} wait for seed {missing}'s, not yet trained", flush=True)
    if not records:
        return None
    sets = TASKS[task].sets()
    return {
        "format": FORMAT,
        "task": task,
        "method": ROW[method],
        "label": f"{LABELS[method]} ({zoo_task}{'' if zoo_task == ARM_SET else ' set'})",
        "env": TASKS[task].env,
        "iterations": plan_task.iterations,
        "checkpoints": plan_task.checkpoints,
        "cases": {"tuning": sets["tuning"], "test": sets["test"]},
        "seeds": [r["seed"] for r in records],
        "missing_seeds": [s for s in plan.seeds if s not in {r["seed"] for r in records}],
        "settings": settings,
        "source": source(task, method, plan_task.iterations),
        "observation": "each component divided by the observation space's bound, so that it lies in [-1, 1]",
        "memory": records[0]["memory"],
        "cpu_seconds_per_run": float(np.mean([r["cpu_seconds"] for r in records])),
        "runs": [
            {k: r[k] for k in ("seed", "test", "tuning", "curve", "cpu_seconds", "wall_seconds",
                                "evaluation_cpu_seconds", "versions")}
            for r in records
        ],
    }


def source(task: str, method: str, iterations: int) -> dict[str, Any]:
    """Where the set of ``task`` and ``method`` comes from: the collection, its file and version, the task it was
    set for, why it is the closest, the set as given there, what was left out or replaced."""
    zoo_task, _, dropped = zoo_set(task, method)
    why = TASKS[task].choice[method][1]
    if zoo_task == ARM_SET:
        return {
            "collection": ORIGIN[ARM_SET],
            "file": "python/benchmarks/deep_rl.py",
            "task": "cl_control/ArmTracking-v0",
            "why": why,
            "set": SETS[(method, zoo_task)],
            "left_out": dropped,
            "replaced": {"seeds": "the suite's master seeds", "steps": f"the suite's budget of {iterations} periods"},
        }
    return {
        "collection": ORIGIN["zoo"],
        **ZOO_FILES[method],
        "task": zoo_task,
        "why": why,
        "set": ZOO[(method, zoo_task)],
        "left_out": dropped,
        "replaced": {"n_timesteps": f"the suite's budget of {iterations} periods"},
    }


def require_sb3():
    """PyTorch (returned) and Stable-Baselines3, or an exit saying how to install them."""
    try:
        import stable_baselines3  # noqa: F401
        import torch
    except ImportError as e:
        raise SystemExit(
            f"{e.name or 'torch'} is not installed: this benchmark trains DQN and PPO with PyTorch and "
            'Stable-Baselines3 (docs/python.md): pip install torch, then pip install "./python[examples]"'
        ) from None
    return torch


def main() -> None:
    plan = cl_control.suite_plan()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", nargs="+", choices=list(TASKS), default=list(TASKS))
    parser.add_argument("--method", nargs="+", choices=["dqn", "ppo"], default=["dqn", "ppo"])
    parser.add_argument("--seeds", nargs="+", type=int, default=plan.seeds, help="master seeds (the suite's)")
    parser.add_argument("--out", type=Path, default=Path("docs/results/suite/deep-rl"), help="result files")
    parser.add_argument("--runs", type=Path, default=None, help="finished runs (default <out>/runs)")
    parser.add_argument("--fresh", action="store_true", help="retrain runs already kept")
    parser.add_argument("--threads", type=int, default=1, help="PyTorch CPU threads")
    args = parser.parse_args()
    unknown = sorted(set(args.seeds) - set(plan.seeds))
    if unknown:
        parser.error(f"--seeds {unknown} are not the suite's master seeds {plan.seeds}")
    unknown_tasks = sorted(set(TASKS) - {t.name for t in plan.tasks})
    if unknown_tasks:
        raise SystemExit(f"{unknown_tasks} are not tasks of the suite {[t.name for t in plan.tasks]}")
    runs = args.runs or args.out / "runs"

    torch = require_sb3()
    torch.set_num_threads(args.threads)
    for task in args.task:
        plan_task = next(t for t in plan.tasks if t.name == task)
        for method in args.method:
            _, used, _ = zoo_set(task, method)
            key = settings_key(effective_settings(method, used), plan_task.iterations)
            for seed in args.seeds:
                path = run_path(runs, task, method, seed)
                if path.exists() and not args.fresh:
                    read_run(path, key)
                    continue
                print(f"{task} {method} seed {seed}: training {plan_task.iterations} periods", flush=True)
                record = train_run(task, method, seed, plan_task, used)
                record["settings_key"] = key
                record["versions"] = versions()
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_suffix(".tmp")
                tmp.write_text(json.dumps(record) + "\n")
                tmp.replace(path)
                print(
                    f"{task} {method} seed {seed}: mean test score {np.mean(record['test']):.6g}, "
                    f"{record['cpu_seconds']:.0f} s CPU",
                    flush=True,
                )
            result = method_file(task, method, plan, runs)
            if result is not None:
                args.out.mkdir(parents=True, exist_ok=True)
                (args.out / f"{task}-{method}.json").write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
