"""The balance task of the benchmark suite as a Gymnasium environment: a torque-driven pendulum balanced from starts
near upright (``task_pendulum::Balance``, ``docs/suite.md``)."""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Union

from . import _native
from .swingup import _as_int, _SwingUp


class BalanceReplay(NamedTuple):
    """An evaluation of a replayed action list through the Rust task's evaluation loop."""

    #: The task's score: the mean θ² over the samples after each action, rad² (lower is better).
    mean_square_angle: float
    #: The state ``[theta, omega]`` at the start of each period evaluated (theta from upright, not wrapped).
    states: list[list[float]]


def balance_sets() -> dict[str, int]:
    """The number of starts of each held-out set of the balance task.

    >>> balance_sets()
    {'tuning': 4, 'test': 10}
    """
    return dict(sorted(_native.balance_sets().items(), key=lambda kv: kv[0] != "tuning"))


def balance_baseline(set: str = "tuning") -> list[float]:
    """The task's hand-written PD law's (``task_pendulum::Pd::BASELINE``) mean θ² on each start of ``set``, in order.

    >>> len(balance_baseline("test"))
    10
    """
    return list(_native.balance_baseline(set))


def balance_replay(actions: Any, start: Union[str, tuple[str, int]] = "fixed") -> BalanceReplay:
    """Replays ``actions`` (action indices, at most one episode's; the zero torque after them) on ``start``
    (``"fixed"`` or ``("tuning" | "test", index)``) through the Rust task's own evaluation loop.

    >>> r = balance_replay([3] * 100, ("test", 0))
    >>> len(r.states), r.mean_square_angle > 0.0
    (100, True)
    """
    score, states = _native.balance_replay([_as_int(a) for a in actions], start)
    return BalanceReplay(score, states)


class PendulumBalance(_SwingUp):
    """The torque-driven pendulum balanced from near upright (``task_pendulum::Balance``): θ'' = (g/l) sin θ − b θ'
    + u with g/l = 9.81 1/s², b = 0.1 1/s and a ±5 N·m limit (stronger than gravity's pull near the top), ten
    semi-implicit Euler steps of 5 ms per 50 ms period.

    - Observation: what the task's learners see, ``[wrap(theta), theta_dot]`` (theta from upright, wrapped to
      (-pi, pi]); the velocity is clipped to ±30 rad/s for the ``Box`` (``info["state"]`` holds the unclipped,
      unwrapped ``[theta, omega]``).
    - Action: ``Discrete(7)``, the torques -5, -3, -1, 0, 1, 3, 5 N·m (an ``int``, a NumPy integer or a 1-element
      integer array; a ``float`` is refused, not rounded).
    - Reward: ``-|wrap(theta)|`` after the period, as the Rust task's ``step`` gives it.
    - Episodes: 100 periods (5 s), then ``truncated`` (``End::TimeLimit``); ``terminated`` is never true.
    - ``reset(seed=s)`` is the Rust training run's first start of seed ``s`` (θ and θ' uniform in ±0.4 rad and
      ±0.5 rad/s); a following ``reset()`` is that run's next start, as :class:`PendulumSwingUp`'s;
      ``options={"start": "fixed"}`` starts at θ = 0.3 rad at rest, ``{"start": "test", "index": j}`` from test
      start ``j`` (``"tuning"`` likewise), ``{"start": n}`` from the training start of seed ``n``.
    - Score: on a held-out start, the mean over the episode's steps of ``wrap(info["state"][0])²`` is the task's
      score (the mean θ²), what :func:`balance_replay` computes for the same actions.

    ``info`` holds ``time`` (s), ``state`` and ``torque`` (N·m) after a step, ``start`` (and ``index``) after a reset.

    >>> env = PendulumBalance()
    >>> obs, info = env.reset(options={"start": "fixed"})
    >>> obs.tolist(), env.action_space
    ([0.3, 0.0], Discrete(7))
    """

    _task = "balance"
    _input = "torque"

    def __init__(self, render_mode: Optional[str] = None):
        super().__init__(_native.BalanceCore(), render_mode)

    def _sets_of(self) -> dict[str, int]:
        return balance_sets()
