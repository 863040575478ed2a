"""The references an episode or an evaluation can follow, as the Rust task names them."""

from __future__ import annotations

from typing import Any, Optional, Union

import numpy as np

from . import _native
from ._native import ConfigError

#: The held-out reference sets of the Rust report, ``{"tuning": (first seed, count), "test": (first seed, count)}``:
#: parameters are chosen on the tuning references only; the report's headline figures come from the test references.
REFERENCE_SETS: dict[str, tuple[int, int]] = dict(_native.reference_sets())

NativeReference = Union[None, int, tuple[str, int]]


def _is_int(x: object) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, bool)


def native_reference(
    reference: Union[None, int, str], index: Optional[int] = None, names: tuple[str, str] = ("reference", "index")
) -> NativeReference:
    """The native module's name of a reference: ``None`` or ``"figure2"`` (the fixed evaluation reference), a seed
    (``int >= 0``), or ``"tuning"``/``"test"`` with ``index`` in ``0..count-1`` (that set's reference);
    ``names`` are the argument names the errors give.

    >>> native_reference("test", 3)
    ('test', 3)
    >>> native_reference("figure2") is None
    True
    """
    if reference in REFERENCE_SETS:
        count = REFERENCE_SETS[reference][1]
        if index is None:
            raise ValueError(
                f"{names[1]} is missing: {names[0]} = {reference!r} needs an index, an int in 0..={count - 1} "
                f"({count} references)"
            )
        if not _is_int(index) or not 0 <= index < count:
            raise ValueError(
                f"{names[1]} = {index!r} is out of range for the {reference} set: "
                f"must be an int in 0..={count - 1} ({count} references)"
            )
        return (str(reference), int(index))
    if index is not None:
        raise ValueError(f"{names[1]} = {index!r} is only valid with a {names[0]} set, one of {sorted(REFERENCE_SETS)}")
    if reference is None or reference == "figure2":
        return None
    if _is_int(reference) and reference >= 0:
        return int(reference)
    raise ValueError(
        f"{names[0]} = {reference!r} is invalid: must be 'figure2', one of {sorted(REFERENCE_SETS)} "
        "(with an index) or a seed (int >= 0)"
    )


def check_int(value: Any, name: str, lo: int, hi: int, error: type = ConfigError) -> int:
    """``value`` if it is an ``int`` (or a NumPy integer) in ``lo..=hi``, otherwise a ``TypeError`` (a ``bool`` or a
    ``float`` included) or an ``error`` (``ConfigError``) naming ``name`` and the range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} = {value!r} is invalid: must be an int in {lo}..={hi}")
    if not lo <= int(value) <= hi:
        raise error(f"{name} = {value!r} is out of range: must be an int in {lo}..={hi}")
    return int(value)


def check_seed(seed: Any, name: str, error: type = ConfigError) -> int:
    """``seed`` if it is an ``int`` of 64 bits without sign; see :func:`check_int`."""
    return check_int(seed, name, 0, 2**64 - 1, error)
