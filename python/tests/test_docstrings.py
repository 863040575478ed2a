"""The examples in the package's docstrings run and give what they show."""

import doctest
import importlib

import pytest

import cl_control

MODULES = ["cl_control", "cl_control.env", "cl_control.swingup", "cl_control.balance", "cl_control.suite", "cl_control.tracking", "cl_control.pid", "cl_control.arm", "cl_control.references", "cl_control.rules", "cl_control.stats", "cl_control.provenance"]


@pytest.mark.parametrize("name", MODULES)
def test_module_docstrings(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_native_learner_docstring():
    parser = doctest.DocTestParser()
    test = parser.get_doctest(cl_control.Learner.__doc__, {}, "cl_control.Learner", None, 0)
    assert test.examples, "the Learner docstring has examples"
    runner = doctest.DocTestRunner()
    runner.run(test)
    assert runner.failures == 0
