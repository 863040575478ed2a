"""The arm tracking task as a Gymnasium environment."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._native import ArmCore
from .references import REFERENCE_SETS, check_seed, native_reference

#: The references an episode can follow, by ``options["reference"]``: ``"random"`` (drawn from the seed),
#: ``"figure2"`` (the fixed evaluation reference), ``"tuning"`` or ``"test"`` with ``options["index"]`` (that
#: held-out reference of the Rust report), or an ``int`` (the reference drawn from that seed).
REFERENCES = ("random", "figure2", *REFERENCE_SETS)


class ArmTracking(gym.Env):
    """The DC-motor arm following a sigma-shaped reference (Agostini & Celaya 2005, section 3).

    - Observation: the errors the CL learner sees, ``[e_theta, e_theta_dot, integral]`` (rad, rad/s, rad·s),
      each clipped to the widest range of the detectors reading it (Table 1), as a ``Box`` of those ranges.
    - Action: ``Discrete(17)``, the paper's voltages -48, -42, ..., 48 V (an ``int``, a NumPy integer or a
      1-element integer array; a ``float`` is refused, not rounded); with ``continuous=True`` a ``Box(-1, 1, (1,))``
      fraction of the voltage limit (the voltage is ``48 * action`` V, saturated at ±48 V by the arm), the
      normalised space Gymnasium recommends.
    - Reward: ``-|e_theta|`` after the action (equation 7), with the unclipped position error.
    - Episodes: ``steps`` control periods of 50 ms (default: a held-out reference's own length, otherwise the
      evaluation reference's), then ``truncated`` is true; ``terminated`` is never true.
    - ``reset(seed=s)`` follows the reference the Rust training stream of seed ``s`` draws (the training
      distribution); ``reset()`` without a seed draws the reference's seed from the environment's generator.
      ``options={"reference": "figure2"}`` selects the fixed evaluation reference, ``{"reference": n}`` the
      reference of seed ``n``, ``{"reference": "test", "index": j}`` the test reference ``j`` of the Rust report
      (``"tuning"`` likewise; ``REFERENCE_SETS`` gives each set's seeds and size), exactly as the report evaluates it.

    ``info`` holds ``time`` (s), ``theta`` (rad), ``position_error`` (unclipped, rad), ``volt`` (V, before saturation)
    and, after ``reset``, ``reference`` (the seed, ``"figure2"``, or the set's name with its ``index``).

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
        self._limit = limit
        if continuous:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(len(self._core.voltages()))
        self._voltages = self._core.voltages()
        self._period = self._core.period()
        self._k = 0

    @property
    def steps(self) -> int:
        """The number of control periods of the current (or, before any reset, the default) episode."""
        return self._core.steps()

    @property
    def voltages(self) -> list[float]:
        """The voltage of each discrete action, V."""
        return list(self._voltages)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Starts an episode; see the class documentation for ``seed`` and ``options``."""
        if seed is not None:
            check_seed(seed, "seed")
        super().reset(seed=seed)
        options = dict(options or {})
        choice = options.pop("reference", "random")
        index = options.pop("index", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}: the options are 'reference' and 'index'")
        info: dict[str, Any] = {"time": 0.0}
        if choice == "random" and index is None:
            info["reference"] = seed if seed is not None else int(self.np_random.integers(0, 2**63))
            obs = self._core.reset(info["reference"])
        else:
            native = native_reference(choice, index, ("options['reference']", "options['index']"))
            if native is None:
                info["reference"] = "figure2"
            elif isinstance(native, tuple):
                info["reference"], info["index"] = native
            else:
                info["reference"] = native
            obs = self._core.reset(native)
        self._k = 0
        return np.array(obs), info

    def step(self, action):
        """Holds the action's voltage for one control period (50 ms)."""
        if self.continuous:
            volt = self._limit * continuous_fraction(action)
            obs, reward, truncated, error, theta = self._core.step(volt)
        else:
            index = action_index(action, len(self._voltages))
            obs, reward, truncated, error, theta = self._core.step_action(index)
            volt = self._voltages[index]
        self._k += 1
        info = {"time": self._k * self._period, "theta": theta, "position_error": error, "volt": volt}
        return np.array(obs), reward, False, truncated, info


def continuous_fraction(action: Any) -> float:
    """The one number of a continuous action (a number or a 1-element array, as ``Box(1,)`` samples give it); an
    empty or longer array, or what is not a number, is a ``ValueError``/``TypeError`` naming the action."""
    try:
        values = np.asarray(action, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as e:
        raise TypeError(f"action = {action!r} is invalid: must be one number (a fraction of the voltage limit)") from e
    if values.size != 1:
        raise ValueError(f"action = {action!r} is invalid: must be one number, not {values.size}")
    return float(values[0])


def action_index(action: Any, count: int) -> Any:
    """The ``int`` of a discrete action given as an ``int``, a NumPy integer or a 1-element integer array (as
    Gymnasium's ``Discrete`` samples and vectorised wrappers give it); anything else is a ``TypeError``. The range
    is checked by the native step, which names it."""
    if isinstance(action, (int, np.integer)) and not isinstance(action, (bool, np.bool_)):
        return int(action)
    if isinstance(action, np.ndarray) and action.size == 1 and np.issubdtype(action.dtype, np.integer):
        return int(action.reshape(-1)[0])
    raise TypeError(
        f"action = {action!r} is invalid: must be an int in 0..={count - 1} (or a 1-element integer array); "
        "a float is not rounded"
    )
