"""The physics behind the plan parameters of kb/parameters.pl (issue 10).

Each parameter trades one physical failure against another, and the MuJoCo workcell
produces both sides:

- ``grasp_shift`` (the pads moved along the faces): moving the pads' band off a neighbour
  turns a stall on it into a clean descent and a held grasp; moving them along faces that
  converge closes them at a width the faces' separation does not predict, which violates
  the close expectation (``|opening - separation| =< 4``).
- ``closing_offset`` (the pads' centre moved along the closing axis): centring the pads on
  a piece whose extent in their band is lopsided lets a narrower opening clear a neighbour;
  moving it further lands the near pad on the piece itself.
"""

from __future__ import annotations

from grasper.sim.pieces import make_piece
from grasper.workcell import PIECE_THICKNESS_MM

from .helpers import CENTRE, cell, grasp, rect, wedge

X, Y = CENTRE
CLOSE_TOLERANCE_MM = 4.0  # close_opening_tolerance_mm of kb/domain.pl


def _stalled(trace) -> bool:  # type: ignore[no-untyped-def]
    """The descent stopped on something at the force cap, a piece's thickness up."""
    return trace.descend_effort > 0.45 and trace.descend_tip_mm > PIECE_THICKNESS_MM - 1.6


def _neighbour_at_the_band_edge():  # type: ignore[no-untyped-def]
    # target 40 x 30 mm, closing along y; a neighbour 10 mm beyond it along the closing
    # axis, 18 mm along the faces: it reaches 8 mm into the pads' 20 mm band
    return cell([(rect("target"), X, Y, 0.0, 0.5), (rect("neighbour"), X + 18.0, Y + 40.0, 0.0, 0.5)])


def test_shift_takes_the_pads_band_off_a_neighbour() -> None:
    wc = _neighbour_at_the_band_edge()
    trace, _ = grasp(wc, X, Y, 90.0, 50.0, stop_after_descent=True)
    assert _stalled(trace), (trace.descend_effort, trace.descend_tip_mm)

    wc = _neighbour_at_the_band_edge()
    trace, _ = grasp(wc, X - 15.0, Y, 90.0, 50.0)  # 15 mm along the faces, away from it
    assert not _stalled(trace) and trace.descend_tip_mm < 2.0
    assert wc.score().success, wc.score().reason


def _wedge_close(shift_mm: float) -> float:
    piece, origin = wedge(30.0)  # legs converging toward +x, 30 mm apart at x = 0
    wc = cell([(piece, X - origin[0], Y - origin[1], 0.0, 0.8)])
    trace, _ = grasp(wc, X + shift_mm, Y, 90.0, 60.0, stop_after_descent=False)
    return trace.closed_opening_mm


def test_shift_along_converging_faces_closes_away_from_their_separation() -> None:
    # the flat pads bear on the legs at their wider edge: 30 + 2 x 10 x tan(15 deg) = 35.4 mm
    centred = _wedge_close(0.0)
    assert abs(centred - 35.4) < 1.5, centred
    # 14 mm toward the narrow end the legs are 2 x 14 x tan(15 deg) = 7.5 mm closer: no one
    # expected opening holds for both, within the close tolerance
    assert centred - _wedge_close(14.0) > CLOSE_TOLERANCE_MM


def _lopsided():  # type: ignore[no-untyped-def]
    # a 40 x 30 mm plate with a 10 x 6 mm tab on its +y side: in a 20 mm band across the
    # middle it reaches 21 mm toward +y and 15 mm toward -y of the faces' midpoint
    return make_piece("target", [(-20, -15), (20, -15), (20, 15), (5, 15), (5, 21), (-5, 21), (-5, 15), (-20, 15)])


def _with_neighbour_below():  # type: ignore[no-untyped-def]
    # a neighbour 10 mm below the plate's -y face
    return cell([(_lopsided(), X, Y, 0.0, 0.5), (rect("neighbour"), X, Y - 15.0 - 10.0 - 15.0, 0.0, 0.5)])


def test_offset_centres_the_pads_so_a_narrower_opening_clears_a_neighbour() -> None:
    wc = _with_neighbour_below()
    trace, _ = grasp(wc, X, Y, 90.0, 44.0, stop_after_descent=True)  # 2 x 21 mm + 1 mm a side
    assert _stalled(trace)  # the -y pad (22..30 mm) lands on the neighbour (25 mm)

    wc = _with_neighbour_below()
    trace, _ = grasp(wc, X, Y + 3.0, 90.0, 38.0)  # centred on the 36 mm extent
    assert not _stalled(trace) and trace.descend_tip_mm < 2.0
    assert wc.score().success, wc.score().reason


def test_too_much_offset_lands_the_near_pad_on_the_piece() -> None:
    wc = cell([(rect("target"), X, Y, 0.0, 0.5)])
    trace, _ = grasp(wc, X, Y - 5.0, 90.0, 36.0, stop_after_descent=True)  # 18 - 5 < 15 mm
    assert _stalled(trace)
    wc = cell([(rect("target"), X, Y, 0.0, 0.5)])
    trace, _ = grasp(wc, X, Y, 90.0, 36.0, stop_after_descent=True)
    assert not _stalled(trace)
