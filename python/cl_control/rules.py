"""The rule table of :meth:`cl_control.Learner.rules_table` as a NumPy structured array.

NumPy is imported only when a structured array is asked for.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

#: The NumPy type of each fixed column; text columns are sized to their longest entry, feature columns are int32.
NUMERIC = {"order": "i8", "action": "i8", "q": "f8", "e2": "f8", "n": "i8", "habituation": "f8"}
TEXT = ("action_label", "detectors")


def structured(columns: Mapping[str, Sequence[Any]]) -> Any:
    """One record per rule with a field per column of ``columns`` (a dict of equal-length lists), in its order.

    >>> t = structured({"order": [1, 2], "action": [0, 1], "action_label": ["low", "high"], "detectors": ["x", "x+y"],
    ...                 "q": [0.5, 1.0], "e2": [0.0, 0.1], "n": [3, 4], "habituation": [0.0, 0.0],
    ...                 "feature.x": [1, 0], "feature.y": [-1, 2]})
    >>> t.dtype.names[:3], t["action_label"].tolist(), int(t[1]["feature.y"])
    (('order', 'action', 'action_label'), ['low', 'high'], 2)
    """
    import numpy as np

    fields = []
    for name, values in columns.items():
        if name in NUMERIC:
            fields.append((name, NUMERIC[name]))
        elif name in TEXT:
            fields.append((name, f"U{max((len(v) for v in values), default=1)}"))
        else:
            fields.append((name, "i4"))
    table = np.empty(len(next(iter(columns.values()), [])), dtype=fields)
    for name, values in columns.items():
        table[name] = values
    return table
