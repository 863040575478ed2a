"""The tracking tasks of the benchmark suite as Gymnasium environments: the paper's arm with a variable load
(``docs/arm-load.md``) and the two-link arm tracking a reference per joint (``docs/twolink.md``, "The tracking
task"), each stepped by its Rust task, with the scores of the task's fixed controllers."""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native
from .env import action_index
from .references import check_seed
from .swingup import native_start

#: The tracking tasks by name: ``"armload"`` (``task_armload::ArmLoadTask``) and ``"twolink"``
#: (``task_twolink::TwoLinkTask``).
TRACKING_TASKS = ("armload", "twolink")
#: The variants of each task: ``"standard"`` (the suite's) and ``"quick"`` (shorter references, fewer cases: CI's).
VARIANTS = ("standard", "quick")

_CORES = {"armload": _native.ArmLoadCore, "twolink": _native.TwoLinkCore}
_SCORE_CORES: dict[tuple[str, str], Any] = {}


class FixedControllers(NamedTuple):
    """A tracking task's fixed controllers."""

    #: Every fixed controller's name, in report order.
    names: list[str]
    #: The simple baseline: the suite's normalised score 0.
    baseline: str
    #: The model-based reference: the suite's normalised score 1.
    reference: str


class TrackingReplay(NamedTuple):
    """An evaluation of a replayed action list through the Rust task's evaluation loop."""

    #: The task's score: the mean squared position error over the samples after each action (for the two-link arm
    #: of ``e1² + e2²``), rad²; lower is better.
    score: float
    #: The state at the start of each period evaluated (the arm with a variable load ``[theta, omega, mass]``, the
    #: two-link arm ``[q1, q2, q1_dot, q2_dot]``).
    states: list[list[float]]
    #: The position errors at the start of each period evaluated, one per joint (rad).
    position_errors: list[list[float]]


def _core_class(task: str) -> Any:
    if task not in _CORES:
        raise _native.ConfigError(f"task {task!r} is invalid: must be one of {list(TRACKING_TASKS)}")
    return _CORES[task]


def _score_core(task: str, variant: str) -> Any:
    key = (task, variant)
    if key not in _SCORE_CORES:
        _SCORE_CORES[key] = _core_class(task)(variant)
    return _SCORE_CORES[key]


def tracking_sets(task: str, variant: str = "standard") -> dict[str, int]:
    """The number of cases of each held-out set of ``task`` (``"armload"`` or ``"twolink"``) in ``variant``.

    >>> tracking_sets("twolink")
    {'tuning': 4, 'test': 10}
    """
    return dict(sorted(_core_class(task)(variant).sets().items(), key=lambda kv: kv[0] != "tuning"))


def tracking_controllers(task: str) -> FixedControllers:
    """The fixed controllers of ``task``: their names, the baseline's and the reference's.

    >>> tracking_controllers("armload")
    FixedControllers(names=['pid-zn', 'pid-nominal', 'pid-range', 'rhc-exact'], baseline='pid-nominal', reference='rhc-exact')
    """
    names, baseline, reference = _core_class(task).controllers()
    return FixedControllers(list(names), baseline, reference)


def tracking_fixed(task: str, name: str, set: str = "tuning", variant: str = "standard") -> list[float]:
    """The score (mean squared position error, rad²) of the fixed controller ``name`` (one of
    :func:`tracking_controllers` ``(task).names``) on each case of ``set`` of ``task`` in ``variant``, in order: the
    task's own ``fixed_mse``, what an agent's ``mean(info["squared_error"])`` over an episode on the same case
    compares with. Gains are tuned on the tuning cases only (on the first call for a task and variant, then kept);
    ``"test"`` only reports.
    """
    return list(_score_core(task, variant).fixed_mse(name, set))


def tracking_baseline(task: str, set: str = "tuning", variant: str = "standard") -> list[float]:
    """The baseline's scores on each case of ``set`` (the task's ``baseline``: :func:`tracking_fixed` of
    :func:`tracking_controllers` ``(task).baseline``)."""
    return tracking_fixed(task, tracking_controllers(task).baseline, set, variant)


def tracking_replay(
    task: str, actions: Any, start: Union[str, tuple[str, int]] = "fixed", variant: str = "standard"
) -> TrackingReplay:
    """Replays ``actions`` (action indices, at most one evaluation's; the zero input after them) on ``start``
    (``"fixed"`` or ``("tuning" | "test", index)``) of ``task`` in ``variant`` through the Rust task's own
    evaluation loop (``LearningTask::evaluate``).

    >>> r = tracking_replay("twolink", [12] * 10, ("test", 0), variant="quick")
    >>> len(r.states[0]), len(r.position_errors[0]), r.score > 0.0
    (4, 2, True)
    """
    actions = [int(a) if isinstance(a, np.integer) else a for a in actions]
    score, states, errors = _native.tracking_replay(task, actions, start, variant)
    return TrackingReplay(score, states, errors)


class _Tracking(gym.Env):
    """The shared environment of the tracking tasks; see :class:`ArmVariableLoad` and :class:`TwoLinkTracking`."""

    metadata: dict[str, Any] = {"render_modes": []}
    _task = ""
    _input = ""

    def __init__(self, variant: str = "standard", render_mode: Optional[str] = None):
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported: {type(self).__name__} does not render")
        if variant not in VARIANTS:
            raise ValueError(f"variant {variant!r} is invalid: must be one of {list(VARIANTS)}")
        self.render_mode = None
        self._core = _CORES[self._task](variant)
        low, high = self._core.bounds()
        self.observation_space = spaces.Box(np.array(low), np.array(high), dtype=np.float64)
        self._inputs = [self._input_value(u) for u in self._core.inputs()]
        self.action_space = spaces.Discrete(len(self._inputs))
        self._period = self._core.period()
        self._sets = dict(self._core.sets())
        self._k = 0

    @staticmethod
    def _input_value(u: list[float]) -> Any:
        return tuple(u)

    @property
    def variant(self) -> str:
        """The task's variant, ``"standard"`` or ``"quick"``."""
        return str(self._core.variant())

    @property
    def periods(self) -> int:
        """Control periods of the current episode (then ``truncated`` is true): a training episode's, or the
        evaluation's of a case; before any reset a training episode's."""
        return int(self._core.periods())

    @property
    def training_periods(self) -> int:
        """Control periods per training episode."""
        return int(self._core.training_periods())

    @property
    def period(self) -> float:
        """The control period, s."""
        return float(self._period)

    @property
    def inputs(self) -> list[Any]:
        """The input of each action."""
        return list(self._inputs)

    @property
    def sets(self) -> dict[str, int]:
        """The number of cases of each held-out set."""
        return dict(self._sets)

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
        native = native_start(choice, index, seed, self._sets, self._core.seeded(), self.np_random, "cases")
        info: dict[str, Any] = {"time": 0.0}
        if isinstance(native, tuple):
            info["start"], info["index"] = native
        else:
            info["start"] = "next" if native is None else native
        obs, state, errors = self._core.reset(native)
        info.update(self._info(state, errors))
        self._k = 0
        return np.array(obs), info

    def step(self, action):
        """Applies the action's input for one control period."""
        index = action_index(action, len(self._inputs))
        obs, reward, terminated, truncated, state, errors = self._core.step(index)
        self._k += 1
        info = {"time": self._k * self._period, self._input: self._inputs[index], **self._info(state, errors)}
        return np.array(obs), reward, terminated, truncated, info

    def _info(self, state: list[float], errors: list[float]) -> dict[str, Any]:
        return {
            "state": np.array(state),
            "position_errors": np.array(errors),
            "squared_error": float(sum(e * e for e in errors)),
        }


class ArmVariableLoad(_Tracking):
    """The paper's arm with a variable load (``task_armload::ArmLoadTask``): the DC-motor arm of Agostini & Celaya
    (2005) tracking the arm task's sigma-shaped references while its payload (2–30 kg, the paper's 10 kg nominal)
    differs between episodes and steps once in each, 50 ms periods.

    - Observation: what the task's learners see, ``[e_theta, e_theta_dot, integral]`` (rad, rad/s, rad·s), each
      clipped to the widest range of the arm task's detectors reading it (Table 1); the load is not observed (the
      PIDs do not measure it either). ``info["state"]`` is ``[theta, omega, mass]``, the mass (kg) the next period
      carries.
    - Action: ``Discrete(17)``, the paper's voltages -48, -42, ..., 48 V (an ``int``, a NumPy integer or a
      1-element integer array; a ``float`` is refused, not rounded).
    - Reward: ``-|e_theta|`` after the action (equation 7), unclipped.
    - Episodes: a training episode is 400 periods (20 s) of the task's training stream with its two masses and the
      step drawn from the run's seed, then ``truncated`` (``End::TimeLimit``); an episode on a case lasts that
      case's evaluation (1 200–1 600 periods for the standard cases, 1 350 for the fixed one), then ``truncated``;
      ``terminated`` is never true.
    - ``reset(seed=s)`` is the Rust training run's first episode of seed ``s`` (``LearningTask::start``); a following
      ``reset()`` is that run's next episode (``LearningTask::reset``), so a sequence of episodes is the training
      run of the same seed; a first ``reset()`` without a seed draws the seed from the environment's generator.
      ``options={"start": "fixed"}`` is the fixed case (the paper's Figure 2 reference, 10 kg stepping to 30 kg at
      its middle), ``{"start": "test", "index": j}`` test case ``j`` (``"tuning"`` likewise), ``{"start": n}`` the
      training run of seed ``n``; a case leaves the training run's next episode as it was.
    - Score: on a case, the mean of ``info["squared_error"]`` over the episode's steps is the task's score (the
      mean squared position error), compared with :func:`tracking_fixed` ``("armload", name, set)``.

    ``variant="quick"`` is the task's CI variant (references of 6 segments, 2 tuning and 3 test cases).
    ``info`` holds ``time`` (s, since the episode's start), ``state``, ``position_errors`` (``[e_theta]``,
    unclipped), ``squared_error`` and, after a step, ``volt`` (V); after a reset ``start`` (and ``index``).

    >>> env = ArmVariableLoad()
    >>> obs, info = env.reset(seed=3)
    >>> obs, reward, terminated, truncated, info = env.step(8)   # 0 V
    >>> bool(reward <= 0.0), terminated, truncated, env.periods
    (True, False, False, 400)
    """

    _task = "armload"
    _input = "volt"

    def __init__(self, variant: str = "standard", render_mode: Optional[str] = None):
        super().__init__(variant, render_mode)

    @staticmethod
    def _input_value(u: list[float]) -> Any:
        return float(u[0])


class TwoLinkTracking(_Tracking):
    """The two-link planar arm tracking a reference per joint (``task_twolink::TwoLinkTask``): two rods in a vertical
    plane with coupled inertia, Coriolis and gravity, torque limits of 40 and 20 N·m, RK4 at 10 ms periods.

    - Observation: what the task's learners see, per joint ``[e, e_dot, integral]`` (rad, rad/s, rad·s; joint 1's
      three then joint 2's), each clipped to the widest range of the task's detectors reading it (±pi, ±5, ±0.05);
      ``info["state"]`` is ``[q1, q2, q1_dot, q2_dot]`` (``q2`` relative to link 1, not wrapped).
    - Action: ``Discrete(25)``, one per pair of joint torques: action ``a`` applies joint 1's torque ``a // 5`` of
      -24, -8, 0, 8, 24 N·m and joint 2's ``a % 5`` of -6, -1.5, 0, 1.5, 6 N·m.
    - Reward: ``-(|e1| + |e2|)`` after the action (equation 7 summed over the joints), unclipped.
    - Episodes: a training episode is 1 000 periods (10 s) of the joints' training streams drawn from the run's
      seed, then ``truncated``; an episode on a case lasts that case's evaluation (the shorter reference's: 1 500–2 500
      periods for the standard cases), then ``truncated``; ``terminated`` is never true.
    - ``reset`` and ``options`` as :class:`ArmVariableLoad`'s (the fixed case is the reference pair of seeds
      70 001–70 002).
    - Score: on a case, the mean of ``info["squared_error"]`` (``e1² + e2²``) over the episode's steps is the task's
      score, compared with :func:`tracking_fixed` ``("twolink", name, set)``.

    ``variant="quick"`` is the task's CI variant (references of 3 segments, 2 tuning and 3 test cases).
    ``info`` holds ``time`` (s, since the episode's start), ``state``, ``position_errors`` (``[e1, e2]``),
    ``squared_error`` and, after a step, ``torques`` (N·m per joint); after a reset ``start`` (and ``index``).

    >>> env = TwoLinkTracking()
    >>> obs, info = env.reset(options={"start": "test", "index": 0})
    >>> obs.shape, env.action_space, env.inputs[12]
    ((6,), Discrete(25), (0.0, 0.0))
    """

    _task = "twolink"
    _input = "torques"

    def __init__(self, variant: str = "standard", render_mode: Optional[str] = None):
        super().__init__(variant, render_mode)
