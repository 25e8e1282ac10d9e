"""The results format and summary (design.md section 4)."""

from __future__ import annotations

import math

from grasper.records import TrialRecord, Violation, results_document, summarize, validate_results
from grasper.viz.curve import rolling_rate


def _rec(i: int, ok: bool, violated: bool = False) -> TrialRecord:
    v = Violation(2, "descend", "force(zed) < 30", "no_gripper_collision(...)", {"force(zed)": 60.0}) if violated else None
    return TrialRecord(index=i, piece="p", scene={}, success=ok, outcome="held" if ok else "not held",
                       violation=v, tuned=[{"parameter": "opening_width", "direction": "increase"}] if violated else [],
                       timings_ms={"planning": 10.0 + i, "total": 900.0})


def test_summary_splits_the_run_in_halves() -> None:
    trials = [_rec(0, False, True), _rec(1, False), _rec(2, True), _rec(3, True)]
    s = summarize(trials, preferences_learned=1)
    assert (s["success_rate_first_half"], s["success_rate_last_half"]) == (0.0, 1.0)
    assert s["failures_by_expectation"] == {"force(zed) < 30": 1}
    assert s["median_plan_ms"] == 11.5


def test_documents_validate_and_bad_ones_do_not() -> None:
    doc = results_document({"seed": 1}, [_rec(0, True), _rec(1, False, True)], 1)
    assert validate_results(doc) == []
    doc["trials"][1]["violation"] = {"step": 2}
    del doc["summary"]["success_rate"]
    problems = validate_results(doc)
    assert any("violation lacks" in p for p in problems) and any("success_rate" in p for p in problems)


def test_empty_run_has_nan_rates_and_rolling_rate_windows() -> None:
    assert math.isnan(summarize([], 0)["success_rate"])
    assert rolling_rate([True, False, False, True], window=2) == [1.0, 0.5, 0.0, 0.5]


def test_trials_to_a_rolling_90_percent() -> None:
    from grasper.stats import trials_to_rolling

    ok = [False] * 3 + [True] * 12
    assert trials_to_rolling(ok, rate=0.9, window=10) == 12  # trials 3..11 + one more
    assert trials_to_rolling(ok[:5]) is None
    assert trials_to_rolling([True, False] * 10, rate=0.5, window=2) == 2
