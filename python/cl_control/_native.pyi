"""Type stubs of the native module of cl_control (the Rust core)."""

from os import PathLike
from typing import Any, Mapping, Optional, Sequence, Union

Row = tuple[float, float, float, float, float]
Summary = tuple[float, float, float, list[Row]]
Observation = tuple[float, float, float]
StepResult = tuple[Observation, float, bool, float, float]
#: A reference: a seed, or a held-out set's name (``"tuning"`` or ``"test"``) and an index into it.
Reference = Union[int, tuple[str, int]]

CONFIG_NAMES: list[str]
STATISTICS: list[str]
DEFAULT_RESAMPLES: int
DEFAULT_CONFIDENCE: float

class ClError(ValueError): ...
class ConfigError(ClError): ...
class ProblemError(ClError): ...
class LearnError(ClError): ...
class PersistError(ClError): ...
class SimulationError(ClError): ...
class StatsError(ClError): ...

class Learner:
    """The CL (Categorization and Learning) learner on a problem of detectors and actions."""

    def __init__(
        self,
        detectors: Sequence[tuple[str, int, float, float]],
        actions: Sequence[str],
        config: str = "recommended",
        overrides: Optional[Mapping[str, Any]] = None,
        exclusive: Sequence[tuple[str, str]] = ...,
        seed: int = 0,
    ) -> None: ...
    def seed(self, seed: int) -> None:
        """Reseeds the learner's generator."""
    def train(self, iterations: int, reference_seed: Optional[int] = None) -> tuple[int, int, float]:
        """Trains on the arm task for ``iterations`` iterations of the harness's training loop, in Rust; returns
        ``(iterations, episode_iterations, mean_reward)``. Calls with the same ``reference_seed`` continue one episode."""
    def evaluate(self, reference: Any = None, steps: Optional[int] = None, index: Optional[int] = None) -> Any:
        """The greedy policy evaluated on one reference of the arm task, as a ``PidResult``."""
    def evaluate_set(self, set: str) -> list[float]:
        """The greedy policy's MSE on every reference of the ``"tuning"`` or ``"test"`` set."""
    def select(self, values: Sequence[float]) -> int:
        """The action chosen in learning mode (exploration included) for the detector values."""
    def greedy(self, values: Sequence[float]) -> int:
        """The greedy (evaluation-mode) action for the detector values."""
    def learn(self, values: Sequence[float], action: int, reward: float, next: Sequence[float]) -> None:
        """Learns from one transition."""
    def rules_total(self) -> int:
        """The number of rules."""
    def census(self) -> dict[str, Any]:
        """The rule census: ``{"total", "by_detectors", "by_order"}``."""
    def counters(self) -> dict[str, int]:
        """The event counters since creation."""
    def config(self) -> dict[str, Any]:
        """The configuration's fields."""
    def rules(self) -> list[dict[str, Any]]:
        """Every rule as a dict."""
    def rules_table(self, structured: bool = False) -> Any:
        """Every rule as a row of columns (a dict of equal-length lists: ``order``, ``action``, ``action_label``,
        ``detectors``, ``q``, ``e2``, ``n``, ``habituation``, ``feature.<detector>`` with -1 for no condition), or with
        ``structured=True`` a NumPy structured array of the same fields."""
    def to_json(self) -> str:
        """The learner in the versioned rule-file format."""
    @staticmethod
    def from_json(text: str, seed: int = 0) -> "Learner":
        """A learner read from rule-file text."""
    def save(self, path: Union[str, PathLike[str]]) -> None:
        """Writes the rule file atomically."""
    @staticmethod
    def load(path: Union[str, PathLike[str]], seed: int = 0) -> "Learner":
        """Reads a rule file written by ``save``."""

class ArmCore:
    """The arm tracking task stepped by the caller (the core of ``ArmTracking``)."""

    def __init__(self, steps: Optional[int] = None) -> None: ...
    def bounds(self) -> tuple[list[float], list[float]]: ...
    def voltages(self) -> list[float]: ...
    def voltage_limit(self) -> float: ...
    def period(self) -> float: ...
    def steps(self) -> int: ...
    def reset(self, reference: Optional[Reference] = None) -> Observation: ...
    def step(self, volt: float) -> StepResult: ...
    def step_action(self, action: int) -> StepResult: ...

SwingStart = Union[None, int, str, tuple[str, int]]
SwingStep = tuple[list[float], float, bool, bool, list[float]]

class PendulumCore:
    """The pendulum's swing-up task stepped by the caller (the core of ``PendulumSwingUp``)."""

    def __init__(self) -> None: ...
    def bounds(self) -> tuple[list[float], list[float]]: ...
    def inputs(self) -> list[float]: ...
    def period(self) -> float: ...
    def periods(self) -> int: ...
    def seeded(self) -> bool: ...
    def reset(self, start: SwingStart = None) -> tuple[list[float], list[float]]: ...
    def step(self, action: int) -> SwingStep: ...

class CartPoleCore:
    """The cart-pole's swing-up task stepped by the caller (the core of ``CartPoleSwingUp``)."""

    def __init__(self) -> None: ...
    def bounds(self) -> tuple[list[float], list[float]]: ...
    def inputs(self) -> list[float]: ...
    def period(self) -> float: ...
    def periods(self) -> int: ...
    def seeded(self) -> bool: ...
    def reset(self, start: SwingStart = None) -> tuple[list[float], list[float]]: ...
    def step(self, action: int) -> SwingStep: ...

def swingup_replay(
    task: str, actions: Sequence[int], start: Union[str, tuple[str, int]]
) -> tuple[float, float, list[list[float]]]:
    """Replays action indices on a swing-up start through the Rust evaluation loop: (mean cost, upright, states)."""

def swingup_training(
    task: str, seed: int, actions: Sequence[int]
) -> tuple[list[float], list[tuple[float, bool, bool, list[float]]]]:
    """Plays action indices through the harness's training loop from the training start of ``seed``: the first
    state, then per period (reward, terminal, time limit, the state the run continues from)."""

def swingup_baseline(task: str, set: str) -> list[float]:
    """The classical baseline's mean cost on each start of a held-out set of a swing-up task."""

def swingup_sets(task: str) -> dict[str, int]:
    """The sizes of a swing-up task's held-out sets: ``{"tuning": n, "test": m}``."""

class BalanceCore:
    """The balance task stepped by the caller (the core of ``PendulumBalance``)."""

    def __init__(self) -> None: ...
    def bounds(self) -> tuple[list[float], list[float]]: ...
    def inputs(self) -> list[float]: ...
    def period(self) -> float: ...
    def periods(self) -> int: ...
    def seeded(self) -> bool: ...
    def reset(self, start: SwingStart = None) -> tuple[list[float], list[float]]: ...
    def step(self, action: int) -> SwingStep: ...

def balance_replay(actions: Sequence[int], start: Union[str, tuple[str, int]]) -> tuple[float, list[list[float]]]:
    """Replays action indices on a balance start through the Rust evaluation loop: (mean θ², states)."""

def balance_training(
    seed: int, actions: Sequence[int]
) -> tuple[list[float], list[tuple[float, bool, bool, list[float]]]]:
    """Plays action indices through the harness's training loop on the balance task from the training start of
    ``seed``: the first state, then per period (reward, terminal, time limit, the state the run continues from)."""

def balance_baseline(set: str) -> list[float]:
    """The PD law's mean θ² on each start of a held-out set of the balance task."""

def balance_sets() -> dict[str, int]:
    """The sizes of the balance task's held-out sets: ``{"tuning": n, "test": m}``."""

def suite_plan(quick: bool = False) -> tuple[list[tuple[str, int, list[int]]], list[int]]:
    """The suite's tasks (name, training periods, checkpoints) in the registry's order, and its master seeds."""

TrackingStart = Union[None, int, str, tuple[str, int]]
TrackingReset = tuple[list[float], list[float], list[float]]
TrackingStep = tuple[list[float], float, bool, bool, list[float], list[float]]

class ArmLoadCore:
    """The arm with a variable load stepped by the caller (the core of ``ArmVariableLoad``)."""

    def __init__(self, variant: str = "standard") -> None: ...
    def bounds(self) -> tuple[list[float], list[float]]: ...
    def inputs(self) -> list[list[float]]: ...
    def period(self) -> float: ...
    def periods(self) -> int: ...
    def training_periods(self) -> int: ...
    def seeded(self) -> bool: ...
    def variant(self) -> str: ...
    def sets(self) -> dict[str, int]: ...
    def reset(self, start: TrackingStart = None) -> TrackingReset: ...
    def step(self, action: int) -> TrackingStep: ...
    @staticmethod
    def controllers() -> tuple[list[str], str, str]: ...
    def fixed_mse(self, name: str, set: str) -> list[float]: ...

class TwoLinkCore:
    """The two-link arm's tracking task stepped by the caller (the core of ``TwoLinkTracking``)."""

    def __init__(self, variant: str = "standard") -> None: ...
    def bounds(self) -> tuple[list[float], list[float]]: ...
    def inputs(self) -> list[list[float]]: ...
    def period(self) -> float: ...
    def periods(self) -> int: ...
    def training_periods(self) -> int: ...
    def seeded(self) -> bool: ...
    def variant(self) -> str: ...
    def sets(self) -> dict[str, int]: ...
    def reset(self, start: TrackingStart = None) -> TrackingReset: ...
    def step(self, action: int) -> TrackingStep: ...
    @staticmethod
    def controllers() -> tuple[list[str], str, str]: ...
    def fixed_mse(self, name: str, set: str) -> list[float]: ...

def tracking_replay(
    task: str, actions: Sequence[int], start: Union[str, tuple[str, int]], variant: str = "standard"
) -> tuple[float, list[list[float]], list[list[float]]]:
    """Replays action indices on a case of a tracking task through the Rust evaluation loop: (score, states,
    position errors)."""

def tracking_training(
    task: str, seed: int, actions: Sequence[int], variant: str = "standard"
) -> tuple[tuple[list[float], list[float]], list[tuple[float, bool, bool, list[float], list[float]]]]:
    """Plays action indices through the harness's training loop from the training start of ``seed``: the first
    observation and state, then per period (reward, terminal, time limit, the observation and the state the run
    continues from)."""

def replay(volts: Sequence[float], reference: Optional[Reference] = None, steps: Optional[int] = None) -> Summary:
    """Replays voltages through the Rust task's evaluation loop."""

def evaluate_pid(
    kp: float, ti: float, td: float, reference: Optional[Reference] = None, steps: Optional[int] = None
) -> Summary:
    """Evaluates a PID on a reference."""

def tune_pid() -> tuple[float, float, float, float, float]:
    """Ziegler–Nichols on the arm: (ku, tu, kp, ti, td)."""

def arm_problem() -> tuple[
    list[tuple[str, int, float, float]], list[str], list[tuple[str, str]]
]:
    """The learner's problem of the paper's task."""

def _harness_run(config: str, iterations: int, learner_seed: int, reference_seed: int) -> tuple[str, float]:
    """The harness's own training run: the rule file and the seconds per iteration."""

MAX_STEPS: int
MAX_ITERATIONS: int

def training_stream(seed: int, steps: int) -> list[float]:
    """The reference angle of the Rust training stream of ``seed`` at samples 0..steps."""

def reference_sets() -> dict[str, tuple[int, int]]:
    """The held-out reference sets: ``{"tuning": (first seed, count), "test": (first seed, count)}``."""

Rows = list[list[float]]

def stats_summary(
    rows: Rows, baseline: Optional[list[float]], seed: int, resamples: int, confidence: float
) -> str:
    """The summary of a score matrix, as JSON text (see ``cl_control.stats.summary``)."""

def stats_estimate(
    rows: Rows,
    baseline: Optional[list[float]],
    name: str,
    threshold: Optional[float],
    seed: int,
    resamples: int,
    confidence: float,
) -> str:
    """One statistic with its interval, as JSON text."""

def stats_profile(
    rows: Rows, baseline: Optional[list[float]], taus: Optional[list[float]], seed: int, resamples: int, confidence: float
) -> str:
    """The performance profile, as JSON text."""

def stats_curve(
    checkpoints: list[Rows],
    baseline: Optional[list[float]],
    name: str,
    threshold: Optional[float],
    seed: int,
    resamples: int,
    confidence: float,
) -> str:
    """One statistic at each checkpoint with its band, as JSON text."""

def stats_set_report(
    set: str, reference_seeds: list[int], pid_mse: list[float], rows: list[tuple[int, int, list[float]]], seed: int
) -> str:
    """A held-out set's figures as the harness's report computes them, as JSON text."""
