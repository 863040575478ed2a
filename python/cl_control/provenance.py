"""What a benchmark's result file records of the software that made it: the versions of Python, of ``cl-control``
and of the deep-RL libraries, PyTorch's thread count and the platform.

The deep-RL libraries are imported when :func:`versions` is called, not with the package: they are the benchmarks'
dependencies (``pip install stable-baselines3``), not the package's.
"""

from __future__ import annotations

import importlib.metadata
import platform

import numpy as np


def versions() -> dict[str, str]:
    """The versions of Python, ``cl-control``, Stable-Baselines3, PyTorch, Gymnasium and NumPy, PyTorch's thread
    count and the platform, each as a string (``ImportError`` if Stable-Baselines3 or PyTorch is not installed)."""
    import gymnasium
    import stable_baselines3
    import torch

    return {
        "python": platform.python_version(),
        "cl-control": importlib.metadata.version("cl-control"),
        "stable-baselines3": stable_baselines3.__version__,
        "torch": torch.__version__,
        "gymnasium": gymnasium.__version__,
        "numpy": np.__version__,
        "torch_threads": str(torch.get_num_threads()),
        "platform": platform.platform(),
    }
