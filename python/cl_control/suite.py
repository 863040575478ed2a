"""The benchmark suite's plan as the Rust suite (``cl_suite``) has it: each task's training budget, its checkpoints
and the master seeds, so that a method trained from Python gets the budget of the suite's learners."""

from __future__ import annotations

from typing import NamedTuple

from . import _native


class SuiteTask(NamedTuple):
    """One task of the suite's plan."""

    #: Its name in the suite (``docs/suite.md``).
    name: str
    #: Training periods of each run.
    iterations: int
    #: The periods after which the suite scores its learners on the test cases (the last is the run's end).
    checkpoints: list[int]


class SuitePlan(NamedTuple):
    """The suite's plan: its tasks, in the registry's order, and the master seeds of every learner's runs."""

    tasks: list[SuiteTask]
    seeds: list[int]


def suite_plan(quick: bool = False) -> SuitePlan:
    """The full suite's plan (``quick=True``: the quick one, CI's).

    >>> plan = suite_plan()
    >>> plan.seeds
    [2028, 2029, 2030, 2031, 2032]
    >>> plan.tasks[0].name, plan.tasks[0].iterations, plan.tasks[0].checkpoints[-1] == plan.tasks[0].iterations
    ('arm', 50000, True)
    """
    tasks, seeds = _native.suite_plan(quick)
    return SuitePlan([SuiteTask(n, int(i), [int(c) for c in at]) for n, i, at in tasks], [int(s) for s in seeds])
