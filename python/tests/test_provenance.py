"""`cl_control.provenance.versions`: what the benchmarks' result files record of the software that made them."""

import platform
import sys
import types

import gymnasium
import numpy as np
import pytest

from cl_control.provenance import versions


def test_versions_name_each_library_with_its_version(monkeypatch):
    torch = types.SimpleNamespace(__version__="9.8.7+cpu", get_num_threads=lambda: 3)
    sb3 = types.SimpleNamespace(__version__="6.5.4")
    monkeypatch.setitem(sys.modules, "torch", torch)
    monkeypatch.setitem(sys.modules, "stable_baselines3", sb3)
    v = versions()
    assert list(v) == [
        "python",
        "cl-control",
        "stable-baselines3",
        "torch",
        "gymnasium",
        "numpy",
        "torch_threads",
        "platform",
    ]
    assert v["stable-baselines3"] == "6.5.4" and v["torch"] == "9.8.7+cpu" and v["torch_threads"] == "3"
    assert v["gymnasium"] == gymnasium.__version__ and v["numpy"] == np.__version__
    assert v["python"] == platform.python_version() and v["platform"] == platform.platform()
    assert v["cl-control"] and all(isinstance(x, str) for x in v.values())


def test_versions_without_torch_is_an_import_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "torch", None)
    with pytest.raises(ImportError):
        versions()
