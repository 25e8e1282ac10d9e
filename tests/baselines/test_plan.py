"""The shared operator sequence and check of grasper/baselines/plan.py."""

from __future__ import annotations

from pathlib import Path

import pytest

from grasper.baselines import BASELINE_NAMES, make_baseline
from grasper.baselines.plan import check_step, face_candidates, make_plan
from grasper.kb import KnowledgeBase

from .scenes import rectangle

# What kb.plan returned for this rectangle (o1, 40 x 20 at (330, 0)) with opening 20.
GRASPER_OPERATORS = [
    ("move_to", {"x_mm": 330.0, "y_mm": 0.0, "z_mm": 40.0, "angle_deg": 90.0}, None),
    ("open_to", {"width_mm": 20.0}, None),
    ("descend", {"z_mm": 1.0}, (2, ("position(zed)", "force(zed)"), "force(zed) < 30",
                                "position(zed) =< 1.0",
                                "no_gripper_collision(g,o1,330.0,0.0,90.0,1,1,0,0,20.0)")),
    ("close", {}, (3, ("opening",), "|opening - 20| =< 4.0", "stalled(gripper)", "stable_grasp(g,o1,f1,f3,0.0,0)")),
    ("lift", {"z_mm": 60.0}, (4, ("opening_change",), "opening_change =< 2.0", "position(zed) >= 60.0",
                              "stable_grasp(g,o1,f1,f3,0.0,0)")),
    ("hold", {"seconds": 1.0}, (5, ("opening_change",), "opening_change =< 2.0", "elapsed(1.0)",
                                "stable_grasp(g,o1,f1,f3,0.0,0)")),
]


def _plan(opening: float = 20.0):  # type: ignore[no-untyped-def]
    cand = next(c for c in face_candidates(rectangle("o1", 330, 0, 40, 20)) if c.label == "f1-f3")
    return make_plan("p", "o1", cand, opening, {})


def _operators(plan) -> list:  # type: ignore[no-untyped-def]
    got = []
    for op in plan.operators:
        m = op.monitor
        mon = None if m is None else (m.step, m.record, m.expectation, m.termination, m.justification)
        got.append((op.name, op.args, mon))
    return got


def test_operator_sequence_matches_grasper() -> None:
    assert _operators(_plan()) == GRASPER_OPERATORS


def test_grasper_operators_are_what_kb_plan_returns(tmp_path: Path) -> None:
    kb = KnowledgeBase(tmp_path, fresh=True)
    kb.assert_scene([rectangle("o1", 330, 0, 40, 20)], "o1", 10.0)
    plan = kb.plan("o1")
    assert plan.params["opening_width_mm"] == pytest.approx(20.0)
    assert _operators(plan) == GRASPER_OPERATORS


@pytest.mark.parametrize(
    ("step", "readings", "ok"),
    [
        (2, {"force(zed)": 60.0, "position(zed)": 6.0}, False),
        (2, {"force(zed)": 5.0, "position(zed)": 1.0}, True),
        (3, {"opening": 23.9}, True),
        (3, {"opening": 12.0}, False),
        (4, {"opening_change": 2.5}, False),
        (5, {"opening_change": 0.3}, True),
        (0, {}, True),
    ],
)
def test_check_evaluates_grasper_expectations(step: int, readings: dict[str, float], ok: bool) -> None:
    verdict = check_step(_plan(), step, readings)
    assert (verdict.ok, verdict.step) == (ok, step)


def test_check_names_the_missing_reading() -> None:
    with pytest.raises(ValueError, match=r"lacks 'force\(zed\)'"):
        check_step(_plan(), 2, {"opening": 3.0})
    with pytest.raises(ValueError, match="`step` must be in 0..5, got 6"):
        check_step(_plan(), 6, {})


@pytest.mark.parametrize("name", BASELINE_NAMES)
def test_every_baseline_flags_a_stub(name: str) -> None:
    baseline = make_baseline(name, seed=3)
    plan = baseline.plan([rectangle("o1", 330, 0, 40, 20)], "o1", 10.0)
    assert baseline.name == name
    assert [op.name for op in plan.operators] == [op[0] for op in GRASPER_OPERATORS]
    assert not baseline.check(plan, 2, {"force(zed)": 60.0, "position(zed)": 6.0}).ok
    assert baseline.check(plan, 2, {"force(zed)": 5.0, "position(zed)": 1.0}).ok
    assert plan.params["opening_width_mm"] == plan.operators[1].args["width_mm"]


def test_make_baseline_rejects_unknown_names() -> None:
    with pytest.raises(ValueError, match="got 'fixed'"):
        make_baseline("fixed", 0)
