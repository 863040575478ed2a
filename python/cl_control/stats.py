"""The evaluation statistics of the Rust harness, for scores computed in Python.

These are the functions of the ``eval-stats`` crate that the harness's reports use, with the same defaults:
scores are **costs** (lower is better), a matrix of runs × references, usually MSEs divided reference by reference by
a baseline's MSE (``baseline=``, e.g. the Ziegler–Nichols PID's from :func:`cl_control.evaluate_pid`).
Intervals are 95 % percentile intervals of a stratified bootstrap (runs resampled within each reference) of
``DEFAULT_RESAMPLES`` resamples, seeded by ``seed``; the harness seeds its reports with the first master seed.
The same input and seed give the same bits as the Rust crate. ``docs/evaluation.md`` defines every statistic.

Estimates are dicts ``{"point", "interval": {"lower", "upper", "confidence"}}``; bad input raises
:class:`StatsError` with the Rust message (which row, cell or parameter, and what is allowed).

>>> from cl_control import stats
>>> mse = [[0.8, 2.4], [1.2, 1.8], [0.6, 3.3]]       # 3 runs x 2 references
>>> s = stats.summary(mse, baseline=[1.0, 2.0], seed=42)
>>> s["probability_of_improvement"]["point"], s["worst"]["value"], s["worst"]["cell"]["run"]
(0.5, 1.65, 2)
>>> stats.estimate(mse, "iqm", baseline=[1.0, 2.0], seed=42) == s["iqm"]
True
"""

from __future__ import annotations

import json
from typing import Any, Optional, Sequence

from . import _native
from ._native import DEFAULT_CONFIDENCE, DEFAULT_RESAMPLES, STATISTICS, StatsError
from .references import check_int, check_seed

#: The most resamples of one bootstrap (500 times the default).
MAX_RESAMPLES = 1_000_000

__all__ = [
    "DEFAULT_CONFIDENCE",
    "DEFAULT_RESAMPLES",
    "STATISTICS",
    "StatsError",
    "curve",
    "estimate",
    "profile",
    "set_report",
    "summary",
]

Matrix = Sequence[Sequence[float]]


def _bootstrap(seed: Any, resamples: Any) -> tuple[int, int]:
    return check_seed(seed, "seed", StatsError), check_int(resamples, "resamples", 1, MAX_RESAMPLES, StatsError)


def _rows(scores: Matrix) -> list[list[float]]:
    return [[float(x) for x in row] for row in scores]


def _baseline(baseline: Optional[Sequence[float]]) -> Optional[list[float]]:
    return None if baseline is None else [float(x) for x in baseline]


def summary(
    scores: Matrix,
    baseline: Optional[Sequence[float]] = None,
    *,
    seed: int = 0,
    resamples: int = DEFAULT_RESAMPLES,
    confidence: float = DEFAULT_CONFIDENCE,
) -> dict[str, Any]:
    """The report's headline figures of ``scores`` (divided by ``baseline`` when given): ``iqm``, ``mean``, ``median``
    (of all scores pooled) and ``probability_of_improvement`` (fraction below 1, a tie counting one half), each with
    its interval from the same resamples, and ``worst`` (the largest score and its ``cell``: seed, run, reference)."""
    text = _native.stats_summary(_rows(scores), _baseline(baseline), *_bootstrap(seed, resamples), confidence)
    return json.loads(text)


def estimate(
    scores: Matrix,
    statistic: str,
    baseline: Optional[Sequence[float]] = None,
    *,
    threshold: Optional[float] = None,
    seed: int = 0,
    resamples: int = DEFAULT_RESAMPLES,
    confidence: float = DEFAULT_CONFIDENCE,
) -> dict[str, Any]:
    """One statistic (a name of ``STATISTICS``; ``"fraction_below"`` takes ``threshold``) with its interval."""
    text = _native.stats_estimate(
        _rows(scores), _baseline(baseline), statistic, threshold, *_bootstrap(seed, resamples), confidence
    )
    return json.loads(text)


def profile(
    scores: Matrix,
    baseline: Optional[Sequence[float]] = None,
    *,
    taus: Optional[Sequence[float]] = None,
    seed: int = 0,
    resamples: int = DEFAULT_RESAMPLES,
    confidence: float = DEFAULT_CONFIDENCE,
) -> dict[str, Any]:
    """The performance profile ``{"taus", "fractions"}``: the fraction of scores <= tau at each threshold with its band
    (default thresholds: the report's, 0.125 to 8 evenly in log scale)."""
    grid = None if taus is None else [float(t) for t in taus]
    text = _native.stats_profile(_rows(scores), _baseline(baseline), grid, *_bootstrap(seed, resamples), confidence)
    return json.loads(text)


def curve(
    checkpoints: Sequence[Matrix],
    baseline: Optional[Sequence[float]] = None,
    statistic: str = "iqm",
    *,
    threshold: Optional[float] = None,
    seed: int = 0,
    resamples: int = DEFAULT_RESAMPLES,
    confidence: float = DEFAULT_CONFIDENCE,
) -> dict[str, Any]:
    """``statistic`` at each checkpoint (``checkpoints[c]``: the same runs × references at checkpoint ``c``) with its
    band ``{"statistic", "points"}``; a resample keeps each run's whole curve."""
    matrices = [_rows(m) for m in checkpoints]
    text = _native.stats_curve(matrices, _baseline(baseline), statistic, threshold, *_bootstrap(seed, resamples), confidence)
    return json.loads(text)


def set_report(
    set: str,
    reference_seeds: Sequence[int],
    pid_mse: Sequence[float],
    rows: Sequence[tuple[int, int, Sequence[float]]],
    *,
    seed: int,
) -> dict[str, Any]:
    """A method's figures on the held-out ``set`` (``"test"`` or ``"tuning"``) exactly as the harness's report has
    them in ``learners[].sets[]``: ``rows`` are ``(master seed, run, MSE on each reference)``, and the figures are the
    summary of the ratios to ``pid_mse``, the worst run and the performance profile, with the report's bootstrap
    seeded with ``seed`` (the report uses its first master seed)."""
    native_rows = [(int(m), int(r), [float(x) for x in mse]) for m, r, mse in rows]
    text = _native.stats_set_report(
        set, [int(s) for s in reference_seeds], [float(x) for x in pid_mse], native_rows, check_seed(seed, "seed", StatsError)
    )
    return json.loads(text)
