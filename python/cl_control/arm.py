"""The paper's learner problem on the arm (Table 1), for :class:`cl_control.Learner`."""

from __future__ import annotations

from typing import Any, Sequence

from . import _native


def arm_problem() -> dict[str, Any]:
    """The keyword arguments of :class:`cl_control.Learner` for the arm task, as the Rust harness builds them:
    four detectors of 22 features (``e_theta0`` over ±π/8 and ``e_theta`` over ±π/2 rad, ``e_theta_dot`` over
    ±5 rad/s, ``e_theta_int`` over ±0.0025 rad·s), the two position detectors exclusive, and the 17 voltages.

    >>> from cl_control import Learner
    >>> p = arm_problem()
    >>> [d[0] for d in p["detectors"]], p["actions"][0], p["exclusive"]
    (['e_theta0', 'e_theta', 'e_theta_dot', 'e_theta_int'], '-48 V', [('e_theta0', 'e_theta')])
    >>> Learner(**p, config="recommended").greedy([0.0, 0.0, 0.0, 0.0]) in range(17)
    True
    """
    detectors, actions, exclusive = _native.arm_problem()
    return {"detectors": detectors, "actions": actions, "exclusive": exclusive}


def arm_values(observation: Sequence[float]) -> list[float]:
    """The detector values of :func:`arm_problem` for an :class:`cl_control.ArmTracking` observation
    ``[e_theta, e_theta_dot, integral]``: the position error feeds both position detectors."""
    e, e_dot, integral = (float(x) for x in observation)
    return [e, e, e_dot, integral]
