"""The swing-up tasks of the benchmark suite as Gymnasium environments: the torque-limited pendulum and the cart-pole
on a bounded track, both from around hanging (``docs/pendulum.md`` and ``docs/cartpole.md``, "The swing-up task")."""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native
from .env import action_index
from .references import check_seed

#: The starts an episode can take, by ``options["start"]``: ``"random"`` (the training start of the seed, or the
#: training run's next start), ``"fixed"`` (hanging at rest), ``"tuning"`` or ``"test"`` with ``options["index"]``
#: (that held-out start of the Rust task), or an ``int`` (the training start of that seed).
STARTS = ("random", "fixed", "tuning", "test")


class SwingReplay(NamedTuple):
    """An evaluation of a replayed action list through the Rust task's evaluation loop."""

    #: The mean cost per period (the task's score: lower is better).
    mean_cost: float
    #: The fraction of periods that start within 0.1 rad of upright.
    upright: float
    #: The state at the start of each period evaluated (pendulum ``[theta, omega]``, cart-pole
    #: ``[x, v, theta, omega]``; the angle from upright, not wrapped).
    states: list[list[float]]


def swingup_sets(task: str) -> dict[str, int]:
    """The number of starts of each held-out set of ``task`` (``"pendulum"`` or ``"cartpole"``).

    >>> swingup_sets("pendulum")["test"]
    10
    """
    return dict(_native.swingup_sets(task))


def swingup_baseline(task: str, set: str = "tuning") -> list[float]:
    """The classical baseline's (energy swing-up with an LQR near the top, ``ctrl-swingup``) mean cost per period on
    each start of ``set`` of ``task``, in order: what an agent's ``-return / periods`` on the same starts compares
    with. Parameters are chosen on ``"tuning"``; ``"test"`` only reports.

    >>> len(swingup_baseline("cartpole", "tuning"))
    5
    """
    return list(_native.swingup_baseline(task, set))


def swingup_replay(task: str, actions: Any, start: Union[str, tuple[str, int]] = "fixed") -> SwingReplay:
    """Replays ``actions`` (action indices, at most one episode's; the zero input after them) on ``start`` (``"fixed"``
    or ``("tuning" | "test", index)``) of ``task`` through the Rust task's own evaluation loop."""
    mean_cost, upright, states = _native.swingup_replay(task, [_as_int(a) for a in actions], start)
    return SwingReplay(mean_cost, upright, states)


def _as_int(a: Any) -> Any:
    return int(a) if isinstance(a, np.integer) else a


def native_start(
    choice: Any, index: Any, seed: Optional[int], sets: dict[str, int], seeded: bool, rng: Any, unit: str = "starts"
) -> Any:
    """The native start of ``options["start"]`` (``choice``) and ``options["index"]`` for an environment whose
    held-out sets have the sizes ``sets`` (counted in ``unit``): ``(set, index)``, ``"fixed"``, a seed, or None (the
    training run's next start, once ``seeded``); a first ``"random"`` start without ``seed`` draws the seed from
    ``rng``. Every bad value is a ``ValueError`` naming the option and what it may be."""
    if isinstance(choice, str) and choice in sets:
        count = sets[choice]
        if index is None:
            raise ValueError(f"options['index'] is missing: start {choice!r} needs an int in 0..={count - 1}")
        if isinstance(index, (bool, np.bool_)) or not isinstance(index, (int, np.integer)) or not 0 <= index < count:
            raise ValueError(
                f"options['index'] = {index!r} is out of range for the {choice} set: "
                f"must be an int in 0..={count - 1} ({count} {unit})"
            )
        return (str(choice), int(index))
    if index is not None:
        raise ValueError(f"options['index'] = {index!r} is only valid with a start set, one of {sorted(sets)}")
    if choice == "fixed":
        return "fixed"
    if choice == "random":
        if seed is not None:
            return seed
        if seeded:
            return None
        return int(rng.integers(0, 2**63))
    if isinstance(choice, (int, np.integer)) and not isinstance(choice, (bool, np.bool_)) and choice >= 0:
        return check_seed(int(choice), "options['start']")
    raise ValueError(
        f"options['start'] = {choice!r} is invalid: must be 'random', 'fixed', one of {sorted(sets)} "
        "(with an index) or a seed (int >= 0)"
    )


class _SwingUp(gym.Env):
    """The shared environment of the swing-up tasks; see :class:`PendulumSwingUp` and :class:`CartPoleSwingUp`."""

    metadata: dict[str, Any] = {"render_modes": []}
    _task = ""
    _input = ""

    def __init__(self, core: Any, render_mode: Optional[str] = None):
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported: {type(self).__name__} does not render")
        self.render_mode = None
        self._core = core
        low, high = core.bounds()
        self.observation_space = spaces.Box(np.array(low), np.array(high), dtype=np.float64)
        self._inputs = core.inputs()
        self.action_space = spaces.Discrete(len(self._inputs))
        self._period = core.period()
        self._sets = self._sets_of()
        self._k = 0

    def _sets_of(self) -> dict[str, int]:
        return swingup_sets(self._task)

    @property
    def periods(self) -> int:
        """Control periods per episode (then ``truncated`` is true)."""
        return int(self._core.periods())

    @property
    def period(self) -> float:
        """The control period, s."""
        return float(self._period)

    @property
    def inputs(self) -> list[float]:
        """The input of each action (N·m for the pendulum, N for the cart-pole)."""
        return list(self._inputs)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None):
        """Starts an episode; see the class documentation for ``seed`` and ``options``."""
        if seed is not None:
            seed = check_seed(seed, "seed")
        super().reset(seed=seed)
        options = dict(options or {})
        choice = options.pop("start", "random")
        index = options.pop("index", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}: the options are 'start' and 'index'")
        info: dict[str, Any] = {"time": 0.0}
        native = self._native_start(choice, index, seed)
        if isinstance(native, tuple):
            info["start"], info["index"] = native
        else:
            info["start"] = "next" if native is None else native
        obs, state = self._core.reset(native)
        info["state"] = np.array(state)
        self._k = 0
        return np.array(obs), info

    def _native_start(self, choice: Any, index: Any, seed: Optional[int]) -> Any:
        return native_start(choice, index, seed, self._sets, self._core.seeded(), self.np_random)

    def step(self, action):
        """Applies the action's input for one control period (the Rust task's ``step``)."""
        index = action_index(action, len(self._inputs))
        obs, reward, terminated, truncated, state = self._core.step(index)
        self._k += 1
        info = {"time": self._k * self._period, "state": np.array(state), self._input: self._inputs[index]}
        return np.array(obs), reward, terminated, truncated, info


class PendulumSwingUp(_SwingUp):
    """The torque-limited pendulum's swing-up and balance (``task_swingup::PendulumSwingUpTask``): Gymnasium's
    ``Pendulum-v1`` rod (1 kg, 1 m, g = 10 m/s², a 2 N·m limit against a 5 N·m gravity torque), RK4 at 50 ms.

    - Observation: ``[cos theta, sin theta, theta_dot]`` (theta from upright), as ``Pendulum-v1`` gives it; the
      velocity is clipped to ±16 rad/s for the ``Box`` (``info["state"]`` holds the unclipped ``[theta, omega]``).
    - Action: ``Discrete(5)``, the torques -2, -1, 0, 1, 2 N·m (an ``int``, a NumPy integer or a 1-element integer
      array; a ``float`` is refused, not rounded).
    - Reward: minus ``Pendulum-v1``'s cost ``wrap(theta)² + 0.1 theta_dot² + 0.001 u²`` at the state where the
      torque is applied, as the Rust task's ``step`` gives it.
    - Episodes: 200 periods (10 s), then ``truncated`` (``End::TimeLimit``); ``terminated`` is never true.
    - ``reset(seed=s)`` is the Rust training run's first start of seed ``s`` (``LearningTask::start``); a following
      ``reset()`` is that run's next start (``LearningTask::reset``), so a sequence of episodes starts where a Rust
      training run of the same seed starts; a first ``reset()`` without a seed draws the seed from the environment's
      generator. ``options={"start": "fixed"}`` starts hanging at rest, ``{"start": "test", "index": j}`` from test
      start ``j`` (``"tuning"`` likewise), ``{"start": n}`` from the training start of seed ``n``; a held-out start
      leaves the training run's next start as it was.
    - Score: ``-return / 200`` on a held-out start is the task's mean cost, compared with
      :func:`swingup_baseline` ``("pendulum", set)``.

    ``info`` holds ``time`` (s), ``state`` and ``torque`` (N·m) after a step, ``start`` (and ``index``) after a reset.

    >>> env = PendulumSwingUp()
    >>> obs, info = env.reset(options={"start": "fixed"})
    >>> obs, reward, terminated, truncated, info = env.step(2)   # 0 N·m
    >>> bool(reward < 0.0), terminated, truncated
    (True, False, False)
    """

    _task = "pendulum"
    _input = "torque"

    def __init__(self, render_mode: Optional[str] = None):
        super().__init__(_native.PendulumCore(), render_mode)


class CartPoleSwingUp(_SwingUp):
    """The cart-pole's swing-up and balance on a bounded track (``task_swingup::CartPoleSwingUpTask``): Gymnasium's
    ``CartPole-v1`` cart and pole (a 10 N limit), RK4 at 20 ms, the pole from around hanging, the track ±2.4 m.

    - Observation: ``[x, x_dot, cos theta, sin theta, theta_dot]`` (theta from upright), clipped for the ``Box`` to
      ±4.8 m, ±12 m/s and ±30 rad/s (``info["state"]`` holds the unclipped ``[x, v, theta, omega]``).
    - Action: ``Discrete(5)``, the forces -10, -5, 0, 5, 10 N.
    - Reward: minus ``wrap(theta)² + 0.1 theta_dot² + 0.1 x²`` at the state where the force is applied; the period
      that leaves the track also costs ``pi² + 1`` for each period left, as the Rust task's ``step`` gives it.
    - Episodes: 500 periods (10 s), then ``truncated`` (``End::TimeLimit``); ``terminated`` when the cart passes
      the track limit (``End::Terminal``).
    - ``reset`` and ``options`` as :class:`PendulumSwingUp`'s.
    - Score: ``-return / 500`` on a held-out start is the task's mean cost, compared with
      :func:`swingup_baseline` ``("cartpole", set)``.

    ``info`` holds ``time`` (s), ``state`` and ``force`` (N) after a step, ``start`` (and ``index``) after a reset.

    >>> env = CartPoleSwingUp()
    >>> obs, info = env.reset(seed=1)
    >>> obs.shape, env.action_space
    ((5,), Discrete(5))
    """

    _task = "cartpole"
    _input = "force"

    def __init__(self, render_mode: Optional[str] = None):
        super().__init__(_native.CartPoleCore(), render_mode)
