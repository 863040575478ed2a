"""Regenerates the rliable cross-check fixtures of the `eval-stats` crate.

Run from the repository root, in a virtual environment with rliable 1.2:

    python3 -m venv .venv-rliable
    .venv-rliable/bin/pip install "rliable==1.2.0" "pandas<3" numpy scipy
    .venv-rliable/bin/python crates/eval-stats/tests/data/rliable_fixtures.py

It writes `crates/eval-stats/tests/data/rliable.json`: fixed score matrices (inputs) and what rliable
computes on them (outputs).
Point estimates are rliable's, computed once.
Interval end points are the mean and standard deviation over `SEEDS` independent rliable bootstraps of
`REPS` resamples each, so that the Rust test can state its tolerance in units of bootstrap noise.
rliable draws its resampling indices from NumPy's global generator, which is seeded before each bootstrap.
"""

import json
import pathlib

import numpy as np
import rliable
from rliable import library as rly
from rliable import metrics

REPS = 2000
SEEDS = 20
OUT = pathlib.Path(__file__).with_name("rliable.json")


def matrices():
    """The fixed inputs: scores are costs (lower is better), such as MSE ratios to a baseline."""
    rng = np.random.default_rng(20211206)
    scale = np.exp(rng.normal(0.0, 0.5, size=8))
    ratios = np.round(scale * np.exp(rng.normal(0.0, 0.4, size=(10, 8))), 6)
    # Few distinct values: ties at the trimming cuts and at the profile's thresholds.
    ties = rng.choice([0.5, 0.75, 1.0, 1.25, 2.0], size=(3, 5))
    # A heavy tail: one run of one reference far worse than the rest.
    tail = np.round(np.exp(rng.normal(-0.3, 0.3, size=(7, 4))), 6)
    tail[2, 1] = 40.0
    return {"ratios-10x8": ratios, "ties-3x5": ties, "tail-7x4": tail}


def curves_input():
    """Scores at 5 checkpoints, improving with training: runs x references x checkpoints."""
    rng = np.random.default_rng(42)
    base = np.exp(rng.normal(0.0, 0.4, size=(6, 4, 1)))
    decay = np.array([4.0, 2.0, 1.4, 1.1, 1.0]).reshape(1, 1, 5)
    return np.round(base * decay * np.exp(rng.normal(0.0, 0.2, size=(6, 4, 5))), 6)


def multitask_input():
    """Costs of three methods on four tasks (10, 8 and 1 runs: the last a fixed controller), and per task the
    simple baseline's and the reference's costs; normalised scores are higher-better, 0 simple, 1 reference."""
    rng = np.random.default_rng(28)
    simple = np.array([4.0, 1.5, 0.8, 12.0])
    reference = np.array([0.5, 0.3, 0.1, 2.0])
    span = simple - reference
    costs = {}
    for name, runs, level in [("a", 10, 0.8), ("b", 8, 0.5), ("c", 1, 0.6)]:
        fraction = level + rng.normal(0.0, 0.3, size=(runs, 4))
        costs[name] = np.round(simple - fraction * span, 6)
    # A tie across methods: one run of a scores exactly c's cost on task 2.
    costs["a"][3, 2] = costs["c"][0, 2]
    return costs, simple, reference


def normalised(costs, simple, reference):
    return (simple - costs) / (simple - reference)


def pair_improvement(x, y):
    """rliable's probability of improvement of x over y (higher is better) with its interval spread."""
    point = float(metrics.probability_of_improvement(x, y))
    ends = []
    for seed in range(SEEDS):
        np.random.seed(seed)
        func = lambda a, b: np.array([metrics.probability_of_improvement(a, b)])
        _, ci = rly.get_interval_estimates({"x": [x, y]}, func, reps=REPS)
        ends.append(np.asarray(ci["x"], dtype=float).reshape(2, -1))
    ends = np.stack(ends)
    return {"point": point, "interval": {"mean": ends.mean(axis=0).tolist(), "std": ends.std(axis=0, ddof=1).tolist()}}


def multitask():
    costs, simple, reference = multitask_input()
    scores = {k: normalised(v, simple, reference) for k, v in costs.items()}
    taus = np.linspace(-0.5, 1.5, 9)
    methods = []
    for name, n in scores.items():
        methods.append({
            "name": name,
            "costs": costs[name].tolist(),
            "normalised": n.tolist(),
            "iqm": aggregate(metrics.aggregate_iqm, n),
            "score_distribution": profile(n, taus),
        })
    names = list(scores)
    improvement = {f"{x}>{y}": pair_improvement(scores[x], scores[y]) for x in names for y in names if x != y}
    return {
        "simple": simple.tolist(),
        "reference": reference.tolist(),
        "taus": taus.tolist(),
        "methods": methods,
        "improvement": improvement,
    }


def spread(func, scores):
    """Mean and standard deviation of rliable's percentile interval end points over SEEDS bootstraps."""
    ends = []
    for seed in range(SEEDS):
        np.random.seed(seed)
        _, ci = rly.get_interval_estimates({"x": scores}, func, reps=REPS)
        ends.append(np.asarray(ci["x"], dtype=float).reshape(2, -1))
    ends = np.stack(ends)
    return {"mean": ends.mean(axis=0).tolist(), "std": ends.std(axis=0, ddof=1).tolist()}


def improvement_spread(ratios):
    """rliable's probability of improvement of the scores over a baseline of ratio 1 on every reference."""
    x, y = -ratios, -np.ones((1, ratios.shape[1]))
    point = float(metrics.probability_of_improvement(x, y))
    ends = []
    for seed in range(SEEDS):
        np.random.seed(seed)
        func = lambda a, b: np.array([metrics.probability_of_improvement(a, b)])
        _, ci = rly.get_interval_estimates({"x": [x, y]}, func, reps=REPS)
        ends.append(np.asarray(ci["x"], dtype=float).reshape(2, -1))
    ends = np.stack(ends)
    return {
        "point": point,
        "interval": {"mean": ends.mean(axis=0).tolist(), "std": ends.std(axis=0, ddof=1).tolist()},
    }


def aggregate(func, scores):
    """rliable's point estimate and interval spread of one aggregate."""
    wrapped = lambda s: np.array([func(s)])
    return {"point": float(func(scores)), "interval": spread(wrapped, scores)}


def profile(scores, taus):
    """rliable's score distribution (fraction of scores above tau) and its interval spread."""
    point, _ = rly.create_performance_profile({"x": scores}, taus, reps=2)
    wrapped = lambda s: rly.score_distributions(s, taus)
    return {"point": np.asarray(point["x"], dtype=float).tolist(), "interval": spread(wrapped, scores)}


def main():
    fixtures = []
    for name, scores in matrices().items():
        taus = np.geomspace(0.25, 4.0, 9)
        fixtures.append({
            "name": name,
            "scores": scores.tolist(),
            "iqm": aggregate(metrics.aggregate_iqm, scores),
            "mean": aggregate(metrics.aggregate_mean, scores),
            "median_of_reference_means": aggregate(metrics.aggregate_median, scores),
            "taus": taus.tolist(),
            "profile_above": profile(scores, taus),
            "probability_of_improvement": improvement_spread(scores),
        })
    curves = curves_input()
    checkpoints = curves.shape[2]
    iqm_per_checkpoint = lambda s: np.array(
        [metrics.aggregate_iqm(s[:, :, c]) for c in range(checkpoints)])
    curve = {
        "name": "curves-6x4x5",
        "scores": curves.tolist(),
        "iqm": {
            "point": iqm_per_checkpoint(curves).tolist(),
            "interval": spread(iqm_per_checkpoint, curves),
        },
    }
    out = {
        "generator": "crates/eval-stats/tests/data/rliable_fixtures.py",
        "rliable": getattr(rliable, "__version__", "1.2.0"),
        "numpy": np.__version__,
        "reps": REPS,
        "seeds": SEEDS,
        "matrices": fixtures,
        "curves": curve,
        "multitask": multitask(),
    }
    OUT.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
