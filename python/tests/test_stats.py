"""cl_control.stats: the harness's own statistics, equal bit for bit to the committed report, and its errors."""

import json
import pathlib

import pytest

import cl_control
from cl_control import stats

REPORT = pathlib.Path(__file__).resolve().parents[2] / "docs" / "results" / "quick" / "report.json"


def report():
    return json.loads(REPORT.read_text())


def test_set_report_equals_every_set_of_the_committed_report():
    r = report()
    compared = 0
    for learner in r["learners"]:
        for s in learner["sets"]:
            rows = [(row["source"]["master_seed"], row["source"]["run"], row["mse"]) for row in s["rows"]]
            again = stats.set_report(s["set"], s["reference_seeds"], s["pid_mse"], rows, seed=r["bootstrap"]["seed"])
            assert again == s, f"{learner['name']} on {s['set']}"
            compared += 1
    assert compared >= 2


def test_summary_is_the_set_reports_summary():
    r = report()
    s = r["learners"][0]["sets"][0]
    mse = [row["mse"] for row in s["rows"]]
    seed = r["bootstrap"]["seed"]
    assert stats.summary(mse, s["pid_mse"], seed=seed) == s["summary"]
    assert stats.profile(mse, s["pid_mse"], seed=seed) == s["profile"]
    assert stats.estimate(mse, "mean", baseline=s["pid_mse"], seed=seed) == s["summary"]["mean"]


def test_the_seed_and_resamples_change_the_intervals_not_the_points():
    mse = [[0.8, 2.4], [1.2, 1.8], [0.6, 3.3], [0.9, 2.0]]
    a, b = stats.summary(mse, seed=1), stats.summary(mse, seed=2)
    assert a["iqm"]["point"] == b["iqm"]["point"]
    assert a["iqm"]["interval"] != b["iqm"]["interval"]
    assert stats.summary(mse, seed=1) == a
    narrow = stats.estimate(mse, "mean", confidence=0.5, seed=1)
    assert narrow["interval"]["confidence"] == 0.5
    assert narrow["interval"]["upper"] - narrow["interval"]["lower"] < a["mean"]["interval"]["upper"] - a["mean"]["interval"]["lower"]


def test_fraction_below_and_curve():
    mse = [[0.5, 2.0], [1.5, 0.25]]
    assert stats.estimate(mse, "fraction_below", threshold=1.0)["point"] == 0.5
    c = stats.curve([mse, [[0.5, 0.5], [0.5, 0.5]]], statistic="mean")
    assert c["statistic"] == "mean"
    assert [p["point"] for p in c["points"]] == [1.0625, 0.5]


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: stats.summary([[1.0], [1.0, 2.0]]), "ragged scores: run 1 has 2 entries, run 0 has 1"),
        (lambda: stats.summary([]), "scores is empty"),
        (lambda: stats.summary([[float("nan")]]), "must be finite"),
        (lambda: stats.summary([[1.0, 2.0]], [1.0, 0.0]), r"baseline\[1\] is 0: a baseline score must be finite and > 0"),
        (lambda: stats.summary([[1.0]], resamples=0), "resamples = 0 is out of range: must be an int in 1..=1000000"),
        (lambda: stats.summary([[1.0]], confidence=1.0), "confidence is 1, allowed: strictly between 0 and 1"),
        (lambda: stats.estimate([[1.0]], "average"), 'unknown statistic "average": must be one of mean'),
        (lambda: stats.estimate([[1.0]], "fraction_below"), "needs a threshold"),
        (lambda: stats.estimate([[1.0]], "iqm", threshold=1.0), "takes no threshold"),
        (lambda: stats.curve([[[1.0, 2.0]], [[1.0]]]), r"checkpoints\[1\]"),
        (lambda: stats.set_report("train", [1], [1.0], [], seed=0), "must be 'test' or 'tuning'"),
        (lambda: stats.set_report("test", [1, 2], [1.0], [], seed=0), "pid_mse: references: expected 2, found 1"),
        (lambda: stats.set_report("test", [1], [1.0], [(1, 0, [1.0, 2.0])], seed=0), r"rows\[0\]: references"),
    ],
)
def test_bad_input_is_a_stats_error_naming_it(call, message):
    with pytest.raises(cl_control.StatsError, match=message):
        call()
    assert issubclass(cl_control.StatsError, cl_control.ClError)
