"""Tests (a)-(e) of issue 4: holds, stubs, squeeze-outs and neighbour stalls come out of physics."""

from __future__ import annotations

import math

import pytest

from grasper.workcell import PIECE_THICKNESS_MM

from .helpers import CENTRE, cell, grasp, rect, warnings, wedge

X, Y = CENTRE
MAX_PENETRATION_MM = 1.0  # test (e)


def test_a_centred_grasp_on_parallel_faces_lifts_and_holds() -> None:
    wc = cell([(rect(), X, Y, 0.0, 0.5)])
    trace, watch = grasp(wc, X, Y, 90.0, 50.0)  # closing along y, across the 30 mm faces
    out = wc.score()
    assert out.success, out.reason
    assert out.held and out.lift_mm >= 20.0
    assert trace.closed_opening_mm == pytest.approx(30.0, abs=1.5)
    assert trace.descend_effort < 0.3  # no stall on the way down
    assert watch.penetration_mm < MAX_PENETRATION_MM
    assert warnings(wc) == {}


def test_b_finger_onto_piece_top_stalls_zed_at_piece_thickness() -> None:
    wc = cell([(rect(), X, Y, 0.0, 0.5)])
    # opening equal to the 30 mm width, shifted 2 mm along the closing axis: one pad lands on top
    trace, watch = grasp(wc, X, Y + 2.0, 90.0, 30.0, stop_after_descent=True)
    assert trace.descend_effort == pytest.approx(0.5, abs=0.01)  # saturated at MAX_FORCE (half peak)
    assert PIECE_THICKNESS_MM - 1.6 < trace.descend_tip_mm < PIECE_THICKNESS_MM  # ~1.1 mm soft contact
    assert watch.penetration_mm < MAX_PENETRATION_MM
    pose = wc.piece_pose("rect")
    assert math.hypot(pose.x_mm - X, pose.y_mm - Y) < 1.0  # the piece is not shoved aside


def _wedge_trial(angle: float, mu: float, across_legs: bool = True):  # type: ignore[no-untyped-def]
    piece, origin = wedge(angle)
    wc = cell([(piece, X - origin[0], Y - origin[1], 0.0, mu)])
    if across_legs:  # gripper centre line at x = 0 of the drawing, closing along y
        trace, watch = grasp(wc, X, Y, 90.0, 88.0)
    else:  # across the parallel front and back cuts, closing along x
        t = math.tan(math.radians(angle) / 2)
        front = min(12.0 / t, 25.0)
        trace, watch = grasp(wc, X + (front - 25.0) / 2, Y, 0.0, 25.0 + front + 12.0)
    return wc, trace, watch


def test_c_faces_beyond_friction_limit_squeeze_out() -> None:
    wc, _, watch = _wedge_trial(70.0, 0.5)  # 70 deg > 2 atan(0.5) = 53.1 deg
    out = wc.score()
    assert not out.success
    pose = wc.piece_pose("wedge")
    moved = math.hypot(pose.x_mm - X, pose.y_mm - Y)
    assert moved > 10.0 or abs(pose.yaw_deg) > 10.0, (moved, pose.yaw_deg)  # squeezed out / rotated
    assert watch.penetration_mm < MAX_PENETRATION_MM
    assert warnings(wc) == {}


def test_c_parallel_faces_of_the_same_piece_hold() -> None:
    wc, _, watch = _wedge_trial(70.0, 0.5, across_legs=False)
    out = wc.score()
    assert out.success, out.reason
    assert watch.penetration_mm < MAX_PENETRATION_MM


def test_c_pair_just_inside_the_limit_holds_and_reports_its_margin() -> None:
    wc, _, watch = _wedge_trial(46.0, 0.5)  # 46 deg < 53.1 deg
    out = wc.score()
    assert out.success, out.reason
    report = wc.grip_report()
    # two-finger wedge theory: friction / normal = tan(angle / 2) = 0.424, margin 0.076
    assert report.ratio == pytest.approx(math.tan(math.radians(23.0)), abs=0.04)
    assert 0.0 < report.margin < 0.15
    assert 0.0 < report.margin_fraction < 0.3
    assert min(report.normal_n) > 5.0  # about the 10 N grip per pad
    assert watch.penetration_mm < MAX_PENETRATION_MM


def test_d_finger_landing_on_a_neighbour_stalls() -> None:
    gap = 20.0  # edge to edge along the closing axis; the open pad (45..53 mm) lands on it
    wc = cell([(rect("target"), X, Y, 0.0, 0.5), (rect("neighbour"), X, Y + 30.0 + gap, 0.0, 0.5)])
    trace, watch = grasp(wc, X, Y, 90.0, 90.0, stop_after_descent=True)
    assert trace.descend_effort == pytest.approx(0.5, abs=0.01)
    assert PIECE_THICKNESS_MM - 1.6 < trace.descend_tip_mm < PIECE_THICKNESS_MM
    assert watch.penetration_mm < MAX_PENETRATION_MM
    n = wc.piece_pose("neighbour")
    assert math.hypot(n.x_mm - X, n.y_mm - (Y + 30.0 + gap)) < 0.5  # stalled on, not shoved


def test_d_clear_neighbour_does_not_stall() -> None:
    wc = cell([(rect("target"), X, Y, 0.0, 0.5), (rect("neighbour"), X, Y + 30.0 + 45.0, 0.0, 0.5)])
    trace, _ = grasp(wc, X, Y, 90.0, 60.0)
    assert trace.descend_tip_mm < 2.0 and trace.descend_effort < 0.3
    assert wc.score().success
