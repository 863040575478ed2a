"""The arm tracking task as a Gymnasium environment."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._native import ArmCore

#: The references an episode can follow, by ``options["reference"]``: ``"random"`` (drawn from the seed),
#: ``"figure2"`` (the fixed evaluation reference), or an ``int`` (the reference drawn from that seed).
REFERENCES = ("random", "figure2")


class ArmTracking(gym.Env):
    """The DC-motor arm following a sigma-shaped reference (Agostini & Celaya 2005, section 3).

    - Observation: the errors the CL learner sees, ``[e_theta, e_theta_dot, integral]`` (rad, rad/s, rad·s),
      each clipped to the widest range of the detectors reading it (Table 1), as a ``Box`` of those ranges.
    - Action: ``Discrete(17)``, the paper's voltages -48, -42, ..., 48 V; with ``continuous=True`` a
      ``Box(-48, 48, (1,))`` voltage.
    - Reward: ``-|e_theta|`` after the action (equation 7), with the unclipped position error.
    - Episodes: ``steps`` control periods of 50 ms (default: the evaluation reference's length), then
      ``truncated`` is true; ``terminated`` is never true.
    - ``reset(seed=s)`` follows the reference the Rust training stream of seed ``s`` draws (the training
      distribution); ``reset()`` without a seed draws the reference's seed from the environment's generator.
      ``options={"reference": "figure2"}`` selects the fixed evaluation reference, ``{"reference": n}`` the
      reference of seed ``n``.

    ``info`` holds ``time`` (s), ``theta`` (rad), ``position_error`` (unclipped, rad), ``volt`` (V, as given)
    and, after ``reset``, ``reference`` (the seed, or ``"figure2"``).

    >>> env = ArmTracking()
    >>> obs, info = env.reset(options={"reference": "figure2"})
    >>> obs, reward, terminated, truncated, info = env.step(8)   # 0 V
    >>> bool(reward <= 0.0), terminated, truncated
    (True, False, False)
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, continuous: bool = False, steps: int | None = None, render_mode: str | None = None):
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported: ArmTracking does not render")
        self.render_mode = None
        self._core = ArmCore(steps)
        low, high = self._core.bounds()
        self.observation_space = spaces.Box(np.array(low), np.array(high), dtype=np.float64)
        self.continuous = continuous
        limit = self._core.voltage_limit()
        if continuous:
            self.action_space = spaces.Box(-limit, limit, shape=(1,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(len(self._core.voltages()))
        self._voltages = self._core.voltages()
        self._period = self._core.period()
        self._k = 0

    @property
    def steps(self) -> int:
        """The number of control periods of an episode."""
        return self._core.steps()

    @property
    def voltages(self) -> list[float]:
        """The voltage of each discrete action, V."""
        return list(self._voltages)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Starts an episode; see the class documentation for ``seed`` and ``options``."""
        super().reset(seed=seed)
        options = dict(options or {})
        choice = options.pop("reference", "random")
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}: the only option is 'reference'")
        if choice == "figure2":
            reference: int | str = "figure2"
            obs = self._core.reset(None)
        elif choice == "random":
            reference = seed if seed is not None else int(self.np_random.integers(0, 2**63))
            obs = self._core.reset(reference)
        elif isinstance(choice, (int, np.integer)) and not isinstance(choice, bool) and choice >= 0:
            reference = int(choice)
            obs = self._core.reset(reference)
        else:
            raise ValueError(
                f"options['reference'] = {choice!r} is invalid: must be one of {REFERENCES} or a seed (int >= 0)"
            )
        self._k = 0
        return np.array(obs), {"reference": reference, "time": 0.0}

    def step(self, action):
        """Holds the action's voltage for one control period (50 ms)."""
        if self.continuous:
            volt = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
            obs, reward, truncated, error, theta = self._core.step(volt)
        else:
            index = int(action)
            obs, reward, truncated, error, theta = self._core.step_action(index)
            volt = self._voltages[index]
        self._k += 1
        info = {"time": self._k * self._period, "theta": theta, "position_error": error, "volt": volt}
        return np.array(obs), reward, False, truncated, info
