"""The guaranteed baseline refuses exactly where its worst-case bounds allow no grasp."""

from __future__ import annotations

import pytest

from grasper import workcell
from grasper.baselines import GuaranteedBaseline, error_bound, friction_angle_limit_deg
from grasper.errors import PlanningError

from .scenes import rectangle, trapezoid


def test_bound_sums_its_parts() -> None:
    b = error_bound(330.0, 0.0)
    assert b.perception_mm == pytest.approx(3.0)
    assert b.camera_offset_mm == pytest.approx(2.5 * 2**0.5)
    assert b.arm_links_mm == pytest.approx(3.0)
    assert b.total_mm == pytest.approx(15.8, abs=0.01)
    assert friction_angle_limit_deg() == pytest.approx(38.58, abs=0.01)


def test_accepts_an_isolated_rectangle_with_room_for_the_bound() -> None:
    plan = GuaranteedBaseline().plan([rectangle("o1", 330, 0, 40, 20)], "o1", 10.0)
    b = error_bound(330.0, 0.0).total_mm
    assert plan.params["face_pair"] == "f1-f3"  # the 20 mm ends leave no friction margin
    assert plan.params["opening_width_mm"] >= 20.0 + 2 * b
    assert plan.params["worst_case_clearance_mm"] > 0.0


def _boxed(gap_mm: float) -> list:  # type: ignore[type-arg]
    """The rectangle with a neighbour ``gap_mm`` beyond each face."""
    return [
        rectangle("o1", 330, 0, 40, 20),
        rectangle("o2", 330, 10 + gap_mm + 10, 40, 20), rectangle("o3", 330, -10 - gap_mm - 10, 40, 20),
        rectangle("o4", 330 + 20 + gap_mm + 10, 0, 20, 60), rectangle("o5", 330 - 20 - gap_mm - 10, 0, 20, 60),
    ]


def test_refuses_when_neighbours_are_within_the_bound() -> None:
    b = error_bound(330.0, 0.0).total_mm
    need = 2 * b + workcell.PAD_THICKNESS_MM  # both pads must tolerate b either way
    with pytest.raises(PlanningError, match="no guaranteed grasp of o1"):
        GuaranteedBaseline().plan(_boxed(need - 2.0), "o1", 10.0)
    plan = GuaranteedBaseline().plan(_boxed(need + 3.0), "o1", 10.0)
    assert plan.params["face_pair"] == "f1-f3"


def test_refuses_faces_outside_the_friction_cone_margin() -> None:
    with pytest.raises(PlanningError, match="f2-f4: friction margin -"):
        GuaranteedBaseline().plan([trapezoid("o1", 330, 0)], "o1", 10.0)
