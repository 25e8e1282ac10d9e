"""A trial's readings on its own time axis: operators end to end, expectations over them."""

from __future__ import annotations

import numpy as np
import pytest

from grasper.viz.readings import parse_expectation, readings_plot, trial_readings

from . import synthetic as syn


@pytest.mark.parametrize(("text", "parsed"), [
    ("force(zed) < 30", ("force(zed)", None, 30.0)),
    ("position(zed) =< 1.0", ("position(zed)", None, 1.0)),
    ("position(zed) >= 60.0", ("position(zed)", 60.0, None)),
    ("opening > 2.5e1", ("opening", 25.0, None)),
    ("|opening - 16.82| =< 4.0", ("opening", 12.82, 20.82)),
    ("|opening - -1| =< 0.5", ("opening", -1.5, -0.5)),
    ("stalled(gripper)", None),
    ("elapsed(1.0)", None),
    ("force(zed) < Limit", None),
])
def test_expectation_forms(text: str, parsed: tuple | None) -> None:
    assert parse_expectation(text) == parsed


def _monitors() -> list:
    return [op.monitor for op in syn.plan().operators]


def test_operators_lie_end_to_end_and_untimed_ones_are_named() -> None:
    r = trial_readings(syn.execution(syn.FACES_MM, violated=False), _monitors())
    assert [(s.step, s.operator) for s in r.spans] == [(2, "descend"), (3, "close"), (4, "lift")]
    assert [(round(s.t0_s, 6), round(s.t1_s, 6)) for s in r.spans] == [(0.0, 1.0), (1.0, 2.6), (2.6, 3.4)]
    assert r.untimed == ("0 move_to", "1 open_to")
    t, _ = r.signals["height_mm"]
    assert np.all(np.diff(t) > 0) and len(t) == 10 + 16 + 8  # one axis, never restarting
    assert r.violation is None and not any(th.violated for th in r.thresholds)


def test_expectations_are_drawn_over_their_operator() -> None:
    r = trial_readings(syn.execution(syn.FACES_MM, violated=False), _monitors())
    by_step = {th.step: th for th in r.thresholds}
    assert (by_step[2].signal, by_step[2].low, by_step[2].high) == ("force", None, 30.0)
    assert (by_step[2].t0_s, by_step[2].t1_s) == (0.0, pytest.approx(1.0))
    assert (by_step[3].signal, by_step[3].low, by_step[3].high) == ("opening_mm", 23.3, 31.3)
    # opening_change =< 2 while lifting: a band around the opening before the lift (27.3 mm)
    assert (by_step[4].signal, by_step[4].low, by_step[4].high) == ("opening_mm", 25.3, 29.3)
    assert by_step[4].text == "opening_change =< 2.0 (27.3 ± 2 mm)"


def test_the_violated_reading_is_marked_at_its_operator() -> None:
    r = trial_readings(syn.execution(12.8, violated=True), _monitors())
    assert [s.operator for s in r.spans] == ["descend", "close"]  # the plan stopped at close
    assert r.violation is not None
    assert (r.violation.signal, r.violation.value) == ("opening_mm", pytest.approx(12.8))
    assert r.violation.t_s == pytest.approx(r.spans[-1].t1_s)
    assert [th.violated for th in r.thresholds] == [False, True]


def test_each_unit_gets_its_own_plot_and_clears_a_missing_violation() -> None:
    r = trial_readings(syn.execution(12.8, violated=True), _monitors())
    mm, force = readings_plot(r, "mm"), readings_plot(r, "force")
    assert {"signals/height_mm", "signals/opening_mm"} <= set(mm) and "signals/force" not in mm
    assert {"signals/force", "signals/grip_force"} <= set(force) and "signals/opening_mm" not in force
    assert type(force["violation"]).__name__ == "Clear" and type(mm["violation"]).__name__ == "Points2D"
