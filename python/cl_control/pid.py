"""The PID baseline and the Rust task's own evaluation loop, on the environment's references."""

from __future__ import annotations

from typing import NamedTuple, Optional, Sequence, Union

from . import _native
from .references import native_reference


class PidResult(NamedTuple):
    """An evaluation: MSE of e_theta (rad²) and mean reward over samples 1..N, largest |e_theta|, and the
    trace rows ``(time, reference, theta, error, volt)`` for samples 0..N."""

    mse: float
    mean_reward: float
    max_abs_error: float
    trace: list


class ZnGains(NamedTuple):
    """The ultimate gain and period found on the arm and the classic Ziegler–Nichols PID gains."""

    ku: float
    tu: float
    kp: float
    ti: float
    td: float


def tune_pid() -> ZnGains:
    """Runs the reproduction's ultimate-gain experiment on the arm and applies the classic Ziegler–Nichols rule.

    >>> g = tune_pid()
    >>> g.kp == 0.6 * g.ku and g.ti == g.tu / 2
    True
    """
    return ZnGains(*_native.tune_pid())


def evaluate_pid(
    kp: float,
    ti: float,
    td: float,
    reference: Union[None, int, str] = None,
    steps: Optional[int] = None,
    index: Optional[int] = None,
) -> PidResult:
    """Evaluates the PID (output clipped at ±48 V) through the Rust task's evaluation loop on the evaluation
    reference (``reference=None`` or ``"figure2"``), the reference of seed ``reference`` (an ``int``), or the
    held-out reference ``index`` of the Rust report's ``"tuning"`` or ``"test"`` set, for ``steps`` periods
    (default: a held-out reference's own length, otherwise the evaluation reference's).

    >>> g = tune_pid()
    >>> r = evaluate_pid(g.kp, g.ti, g.td)
    >>> 0.0 < r.mse < 0.1
    True
    >>> 0.0 < evaluate_pid(g.kp, g.ti, g.td, "test", index=0).mse < 0.1
    True
    """
    return PidResult(*_native.evaluate_pid(kp, ti, td, native_reference(reference, index), steps))


def replay(
    volts: Sequence[float], reference: Union[None, int, str] = None, index: Optional[int] = None
) -> PidResult:
    """Replays the voltages ``volts`` (one per period) on a reference (named as in :func:`evaluate_pid`) through
    the Rust task's evaluation loop, for ``len(volts)`` periods: the trajectory the environment gives for the same
    actions and reference."""
    return PidResult(*_native.replay(list(map(float, volts)), native_reference(reference, index), len(volts)))
