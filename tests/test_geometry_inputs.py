"""The geometry foreign predicates check their inputs: a GeometryError saying what is wrong,
never a GEOS exception, and planning turns it into a refusal with the reason (issue 16,
requirement 2)."""

from __future__ import annotations

import doctest
import math
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.errors import GEOSException

import grasper.geometry as geometry
from grasper.errors import GeometryError, PlanningError

SQUARE = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]
BOWTIE = [(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)]
NAN = float("nan")
SEEDED = settings(derandomize=True, database=None, deadline=None, max_examples=150,
                  suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize(("call", "message"), [
    (lambda: geometry.min_span(BOWTIE, 0, 0, 0, 20),
     "min_span: the object is not a simple polygon: Self-intersection[5 5]"),
    (lambda: geometry.min_span(SQUARE[:2], 0, 0, 0, 20),
     "min_span: the object: a polygon needs 3 or more vertices, got 2"),
    (lambda: geometry.min_span([(0, 0), (1, NAN), (0, 1)], 0, 0, 0, 20),
     "min_span: the object: a vertex is not finite"),
    (lambda: geometry.min_span([(0, 0), "ab", (0, 1)], 0, 0, 0, 20),
     "min_span: the object: vertices must be (x, y) number pairs, got [(0, 0), 'ab', (0, 1)]"),
    (lambda: geometry.min_span(SQUARE, NAN, 0, 0, 20), "`x` must be finite, got nan"),
    (lambda: geometry.min_span(SQUARE, 0, "y", 0, 20), "`y` must be a number, got 'y'"),
    (lambda: geometry.min_span(SQUARE, 0, 0, math.inf, 20), "`angle_deg` must be finite, got inf"),
    (lambda: geometry.min_span(SQUARE, 0, 0, 0, 0), "`band_mm` must be positive, got 0"),
    (lambda: geometry.closest_distance([SQUARE, BOWTIE], 0, 0, 0, 20),
     "closest_distance: neighbour 2 of 2 is not a simple polygon: Self-intersection[5 5]"),
    (lambda: geometry.closest_distance([], 0, 0, 0, -1), "`band_mm` must be positive, got -1"),
    (lambda: geometry.grasp_site(BOWTIE, [], 0, 0, 0, 20, 1, 1, 0, 0),
     "grasp_site: the object is not a simple polygon: Self-intersection[5 5]"),
    (lambda: geometry.grasp_site(SQUARE, [SQUARE, BOWTIE], 0, 0, 0, 20, 1, 1, 0, 0),
     "grasp_site: neighbour 2 of 2 is not a simple polygon: Self-intersection[5 5]"),
    (lambda: geometry.grasp_site(SQUARE, [], 0, 0, 0, 20, 0, 1, 0, 0),
     "grasp_site: `su` and `sv` must be 1 or -1, got 0, 1"),
    (lambda: geometry.grasp_site(SQUARE, [], 0, 0, 0, 20, 1, 1, NAN, 0), "`shift_mm` must be finite, got nan"),
    (lambda: geometry.grasp_site(SQUARE, [], 0, 0, 0, 20, 1, 1, 0, "o"), "`offset_mm` must be a number, got 'o'"),
    (lambda: geometry.grasp_site(SQUARE, [], 0, 0, 0, 0, 1, 1, 0, 0), "`band_mm` must be positive, got 0"),
    (lambda: geometry.face_protrusion(BOWTIE, SQUARE, 0, 0, 0, 20),
     "face_protrusion: the object is not a simple polygon: Self-intersection[5 5]"),
    (lambda: geometry.face_protrusion(SQUARE, [(0, 0), (1, 1)], 0, 0, 0, 20),
     "face_protrusion: the faces: a polygon needs 3 or more vertices, got 2"),
    (lambda: geometry.face_protrusion(SQUARE, SQUARE, 0, 0, 0, -1), "`band_mm` must be positive, got -1"),
    (lambda: geometry.neighbour_side([BOWTIE], 0, 0, 0, 20),
     "neighbour_side: neighbour 1 of 1 is not a simple polygon: Self-intersection[5 5]"),
    (lambda: geometry.neighbour_side([], 0, 0, NAN, 20), "`angle_deg` must be finite, got nan"),
    (lambda: geometry.clear_shift([SQUARE], 0, 0, 0, 20, 2, 3, 10), "clear_shift: `sv` must be 1 or -1, got 2"),
    (lambda: geometry.clear_shift([BOWTIE], 0, 0, 0, 20, 1, 3, 10),
     "clear_shift: neighbour 1 of 1 is not a simple polygon: Self-intersection[5 5]"),
    (lambda: geometry.clear_shift([], 0, 0, 0, 20, 1, NAN, 10), "`margin_mm` must be finite, got nan"),
    (lambda: geometry.clear_shift([], 0, 0, 0, 20, 1, 3, "x"), "`max_shift_mm` must be a number, got 'x'"),
    (lambda: geometry.face_pairs(BOWTIE), "face_pairs: the object is not a simple polygon: Self-intersection[5 5]"),
    (lambda: geometry.face_pairs(SQUARE[::-1]), "face_pairs: the object's vertices are clockwise (CCW expected)"),
    (lambda: geometry.face_pairs([(0, 0), (10, 0), (10, 0), (0, 10)]),
     "face_pairs: the object's face 2 has zero length at (10.0, 0.0)"),
])
def test_bad_input_is_a_geometry_error_saying_what_is_wrong(call: Any, message: str) -> None:
    with pytest.raises(GeometryError) as info:
        call()
    assert str(info.value) == message
    assert isinstance(info.value, PlanningError)  # so a planner that meets it refuses


@pytest.mark.parametrize(("vertices", "problem"), [
    (SQUARE, "ok"), (SQUARE[::-1], "clockwise"), (BOWTIE, "self-intersecting"),
    (SQUARE[:2], "a polygon needs 3 or more vertices, got 2"),
    ([(0, 0), (1, math.inf), (0, 1)], "a vertex is not finite"),
])
def test_polygon_problem_names_the_problem_and_never_raises(vertices: Any, problem: str) -> None:
    assert geometry.polygon_problem(vertices) == problem


_coord = st.floats(-40.0, 40.0, allow_nan=False)


@SEEDED
@given(st.lists(st.tuples(_coord, _coord), min_size=3, max_size=12),
       st.lists(st.lists(st.tuples(_coord, _coord), min_size=3, max_size=8), max_size=3),
       st.floats(-20, 20), st.floats(-20, 20), st.floats(-180, 180), st.floats(0.5, 30))
def test_no_geos_exception_escapes_whatever_the_polygons(target: list[tuple[float, float]],
                                                         others: list[list[tuple[float, float]]],
                                                         x: float, y: float, angle: float, band: float) -> None:
    for call in (lambda: geometry.min_span(target, x, y, angle, band),
                 lambda: geometry.closest_distance(others, x, y, angle, band),
                 lambda: geometry.neighbour_side(others, x, y, angle, band),
                 lambda: geometry.grasp_site(target, others, x, y, angle, band, 1, -1, x / 4, y / 4),
                 lambda: geometry.grasp_site(target, others, x, y, angle, band, -1, 1, 0, 0),
                 lambda: geometry.clear_shift(others, x, y, angle, band, 1, 3.0, band),
                 lambda: geometry.clear_shift(others, x, y, angle, band, -1, 0.0, 1.0),
                 lambda: geometry.face_pairs(target),
                 lambda: geometry.polygon_problem(target)):
        try:
            call()
        except GeometryError as err:
            assert str(err)
        except GEOSException as err:  # pragma: no cover - what the checks exist to prevent
            pytest.fail(f"a GEOS exception escaped: {err}")


def test_valid_input_gives_the_same_answers_as_before() -> None:
    assert geometry.min_span(SQUARE, 5, 5, 0, 4) == (5.0, 5.0)
    assert geometry.closest_distance([[(30, -5), (40, -5), (40, 5), (30, 5)]], 0, 0, 0, 20) == 30.0
    assert geometry.face_pairs([(0, 0), (40, 0), (40, 20), (0, 20)])[0][:5] == (1, 3, 0.0, 40.0, 20.0)


def test_doctests() -> None:
    result = doctest.testmod(geometry, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and result.attempted > 0


# -- through Prolog: the knowledge base refuses, with the reason -------------------------------

class _Obj:
    def __init__(self, name: str, vertices: list[tuple[float, float]]) -> None:
        self.name, self.vertices_mm = name, vertices


@pytest.fixture(scope="module")
def kb() -> Any:
    from grasper.kb import KnowledgeBase

    return KnowledgeBase(Path(tempfile.mkdtemp(prefix="grasper-geometry-")), fresh=True)


TARGET = [(310.0, -12.0), (350.0, -12.0), (350.0, 12.0), (310.0, 12.0)]


def test_a_polygon_prolog_cannot_take_is_a_planning_error_with_the_reason(kb: Any) -> None:
    bad = [(360.0, -5.0), (380.0, 5.0), (380.0, -5.0), (360.0, 5.0)]
    with pytest.raises(PlanningError) as info:
        kb.assert_scene([_Obj("o1", TARGET), _Obj("o2", bad)], "o1", 10.0)
    assert str(info.value) == ("No grasp exists for o1 in the current scene: "
                               "o2's polygon is not a simple CCW one: self-intersecting")


def test_a_geometry_error_while_planning_is_a_refusal_with_its_message(kb: Any,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*_args: Any) -> Any:
        raise GeometryError("grasp_site: the object is not a simple polygon: Self-intersection[1 2]")

    monkeypatch.setattr(geometry, "grasp_site", refuse)
    kb.assert_scene([_Obj("o1", [(x - 7.0, y) for x, y in TARGET])], "o1", 10.0)  # a new scene: no memo
    with pytest.raises(PlanningError) as info:
        kb.plan("o1")
    assert str(info.value) == ("No grasp exists for o1 in the current scene: the geometry refused the scene: "
                               "grasp_site: the object is not a simple polygon: Self-intersection[1 2]")
    monkeypatch.undo()
    kb.assert_scene([_Obj("o1", TARGET)], "o1", 10.0)
    assert kb.plan("o1").params["face_pair"] == "f1-f3", "the next scene plans as usual"
