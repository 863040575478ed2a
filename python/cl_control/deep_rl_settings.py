"""The deep-RL hyperparameter sets the benchmarks use on the paper's arm task, in one place for both scripts.

``python/benchmarks/deep_rl.py`` (the arm comparison) trains with them, and ``python/benchmarks/suite_deep_rl.py``
uses the same sets for the suite's arm rows. Everything not listed is Stable-Baselines3's default. The sets are data:
importing this module imports no deep-RL library.
"""

from __future__ import annotations

from typing import Any

#: The settings of each method on the arm, as constructor arguments of Stable-Baselines3's ``DQN`` and ``PPO``.
ARM: dict[str, dict[str, Any]] = {
    "dqn": {
        "policy_kwargs": {"net_arch": [256, 256]},
        "learning_rate": 1e-3,
        "buffer_size": 50_000,
        "batch_size": 64,
        "train_freq": 4,
        "target_update_interval": 1_000,
        "exploration_initial_eps": 1.0,
        "exploration_final_eps": 0.05,
        "exploration_fraction": 0.2,
        "gamma": 0.95,
    },
    # Stable-Baselines3's defaults except the rollout: 2 000 steps (one training episode) instead of 2 048, so that
    # 50 000 steps are exactly 25 rollouts, and minibatches of 50 (the divisor of 2 000 nearest the default 64).
    "ppo": {"n_steps": 2_000, "batch_size": 50},
}
