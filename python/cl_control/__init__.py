"""cl-control from Python: the arm tracking task of Agostini & Celaya (2005) and the suite's swing-up and tracking
tasks as Gymnasium environments, the CL (Categorization and Learning) learner and the Ziegler–Nichols PID, backed by the Rust
crates.

- :class:`ArmTracking`, registered as ``cl_control/ArmTracking-v0`` (17 discrete voltages) and
  ``cl_control/ArmTrackingContinuous-v0`` (a fraction of the ±48 V limit in [-1, 1]).
- :class:`PendulumSwingUp` (``cl_control/PendulumSwingUp-v0``) and :class:`CartPoleSwingUp`
  (``cl_control/CartPoleSwingUp-v0``): the swing-up tasks of ``task-swingup``, five discrete inputs each;
  :func:`swingup_baseline` gives their classical baseline's scores, :func:`swingup_replay` the Rust evaluation loop.
- :class:`PendulumBalance` (``cl_control/PendulumBalance-v0``): the balance task of ``task-pendulum`` (seven
  torques); :func:`balance_baseline` gives its PD law's scores, :func:`balance_replay` the Rust evaluation loop.
- :class:`ArmVariableLoad` (``cl_control/ArmVariableLoad-v0``) and :class:`TwoLinkTracking`
  (``cl_control/TwoLinkTracking-v0``): the tracking tasks of ``task-armload`` and ``task-twolink`` (17 voltages; 25
  pairs of joint torques); :func:`tracking_fixed` and :func:`tracking_baseline` give their fixed controllers'
  scores, :func:`tracking_replay` the Rust evaluation loop.
- :func:`suite_plan`: the benchmark suite's tasks with their training budgets, checkpoints and master seeds.
- :class:`Learner`, the CL learner on any problem of detectors and actions.
- :func:`tune_pid`, :func:`evaluate_pid` and :func:`replay`: the PID baseline and the Rust task's own evaluation loop.
- :mod:`cl_control.stats`: the harness's evaluation statistics (IQM, mean, median, probability of improvement with
  stratified bootstrap intervals, the worst run, performance profiles, curves) for scores computed in Python.
- :mod:`cl_control.provenance`: the versions of the software a benchmark's result file records.
- :mod:`cl_control.deep_rl_settings`: the deep-RL hyperparameter sets of the benchmarks on the paper's arm.
- :class:`ClError` and its subclasses: the Rust errors, with the same messages.

>>> import gymnasium as gym
>>> import cl_control
>>> env = gym.make("cl_control/ArmTracking-v0")
>>> obs, info = env.reset(seed=3)
>>> obs.shape, env.action_space
((3,), Discrete(17))
"""

from gymnasium.envs.registration import register

from ._native import (
    CONFIG_NAMES,
    ClError,
    ConfigError,
    LearnError,
    Learner,
    PersistError,
    ProblemError,
    SimulationError,
    StatsError,
)
from .env import REFERENCES, ArmTracking
from .pid import PidResult, evaluate_pid, replay, tune_pid
from .references import REFERENCE_SETS
from .arm import arm_problem, arm_values
from .balance import BalanceReplay, PendulumBalance, balance_baseline, balance_replay, balance_sets
from .suite import SuitePlan, SuiteTask, suite_plan
from .swingup import STARTS, CartPoleSwingUp, PendulumSwingUp, SwingReplay, swingup_baseline, swingup_replay, swingup_sets
from .tracking import (
    TRACKING_TASKS,
    ArmVariableLoad,
    FixedControllers,
    TrackingReplay,
    TwoLinkTracking,
    tracking_baseline,
    tracking_controllers,
    tracking_fixed,
    tracking_replay,
    tracking_sets,
)
from . import stats

__all__ = [
    "ArmTracking",
    "ArmVariableLoad",
    "BalanceReplay",
    "CONFIG_NAMES",
    "CartPoleSwingUp",
    "ClError",
    "ConfigError",
    "FixedControllers",
    "LearnError",
    "Learner",
    "PendulumBalance",
    "PendulumSwingUp",
    "PersistError",
    "PidResult",
    "ProblemError",
    "REFERENCES",
    "REFERENCE_SETS",
    "STARTS",
    "SimulationError",
    "StatsError",
    "SuitePlan",
    "SuiteTask",
    "SwingReplay",
    "TRACKING_TASKS",
    "TrackingReplay",
    "TwoLinkTracking",
    "arm_problem",
    "arm_values",
    "balance_baseline",
    "balance_replay",
    "balance_sets",
    "evaluate_pid",
    "replay",
    "stats",
    "suite_plan",
    "swingup_baseline",
    "swingup_replay",
    "swingup_sets",
    "tracking_baseline",
    "tracking_controllers",
    "tracking_fixed",
    "tracking_replay",
    "tracking_sets",
    "tune_pid",
]

register(id="cl_control/ArmTracking-v0", entry_point="cl_control.env:ArmTracking")
register(
    id="cl_control/ArmTrackingContinuous-v0",
    entry_point="cl_control.env:ArmTracking",
    kwargs={"continuous": True},
)
register(id="cl_control/PendulumSwingUp-v0", entry_point="cl_control.swingup:PendulumSwingUp")
register(id="cl_control/CartPoleSwingUp-v0", entry_point="cl_control.swingup:CartPoleSwingUp")
register(id="cl_control/PendulumBalance-v0", entry_point="cl_control.balance:PendulumBalance")
register(id="cl_control/ArmVariableLoad-v0", entry_point="cl_control.tracking:ArmVariableLoad")
register(id="cl_control/TwoLinkTracking-v0", entry_point="cl_control.tracking:TwoLinkTracking")
