"""Perception emits only valid simple polygons, or refuses the object with the reason (issue 16).

The oracle below checks each emitted n-gon with shapely's own predicates (a simple,
counter-clockwise ring, a valid polygon of positive area), distances computed apart from
the module under test (no duplicate or collinear vertex), a Hausdorff distance measured
by shapely, and the planner's geometry itself: ``grasper.geometry`` must take it without
an error.  Contours come from hypothesis, seeded (``derandomize``): random star-shaped
ones, random point clouds in any order, and adversarial families (near-touching spiral
turns and slits down to a few micrometres, duplicated points, exactly collinear runs,
zero-width spikes, figure-eights, no area, NaN).
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import numpy.typing as npt
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LinearRing, LineString, Point, Polygon, box

import grasper.perception.facts
import grasper.perception.polygon
from grasper import geometry
from grasper.perception.geometry import hausdorff_mm
from grasper.perception.ngon import fit_ngon
from grasper.perception.polygon import (
    COLLINEAR_MM,
    MIN_CLEARANCE_MM,
    NgonRefusal,
    SimpleNgon,
    ngon_problem,
    simple_ngon,
)

LIMIT_MM = 1.5  # the pipeline's Hausdorff limit
SEEDED = settings(derandomize=True, database=None, deadline=None, max_examples=60,
                  suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def assert_valid_ngon(v: npt.NDArray[np.float64]) -> None:
    """The oracle: what the planner's geometry needs of a polygon, checked independently."""
    v = np.asarray(v, dtype=np.float64)
    assert v.ndim == 2 and v.shape[1] == 2 and len(v) >= 3 and np.isfinite(v).all()
    ring = LinearRing(v)
    assert ring.is_simple, "the ring crosses or touches itself"
    assert ring.is_ccw, "not counter-clockwise"
    poly = Polygon(v)
    assert poly.is_valid and poly.area > 0.0
    n = len(v)
    for i in range(n):
        for j in range(i + 1, n):
            assert math.dist(v[i], v[j]) >= MIN_CLEARANCE_MM, f"duplicate vertices {i}, {j}"
        a, b, c = v[i - 1], v[i], v[(i + 1) % n]
        height = 2.0 * Polygon([a, b, c]).area / math.dist(a, c)  # from the neighbours' line
        assert height >= COLLINEAR_MM, f"collinear vertex {i}"
    assert shapely.minimum_clearance(poly) >= MIN_CLEARANCE_MM
    cx, cy = poly.centroid.x, poly.centroid.y
    for angle in (0.0, 37.0, 90.0, 151.0):  # the foreign predicates take it, GEOS raises nothing
        geometry.min_span(v.tolist(), cx, cy, angle, 20.0)
        geometry.closest_distance([v.tolist()], cx + 100.0, cy, angle, 20.0)
    geometry.face_pairs(v.tolist())


def assert_good_answer(contour: npt.ArrayLike, result: SimpleNgon | NgonRefusal) -> None:
    """A valid n-gon within the limit of the contour it reports, or a refusal with a reason."""
    if isinstance(result, NgonRefusal):
        assert result.reason.strip()
        return
    assert_valid_ngon(result.vertices_mm)
    assert hausdorff_mm(result.contour_mm, result.vertices_mm) <= LIMIT_MM + 1e-9
    assert result.hausdorff_mm <= LIMIT_MM
    given = np.asarray(contour, dtype=np.float64)
    if not result.repair.startswith("the contour"):  # the contour as sensed, counter-clockwise
        assert np.array_equal(result.contour_mm, given) or np.array_equal(result.contour_mm, given[::-1])
    else:  # made one valid outline that keeps nearly all the contour enclosed
        assert Polygon(result.contour_mm).is_valid
        enclosed = shapely.make_valid(Polygon(given))
        assert enclosed.difference(Polygon(result.contour_mm)).area <= 0.02 * enclosed.area + 1e-9


def _noisy_ring(poly: Polygon, step: float, noise: float, seed: int) -> npt.NDArray[np.float64]:
    """The outline sampled every `step` mm with Gaussian jitter, as a sensed contour."""
    xy = np.asarray(shapely.segmentize(poly.exterior, step).coords)[:-1]
    return xy + np.random.default_rng(seed).normal(0.0, noise, xy.shape)


# -- random contours ----------------------------------------------------------------------

@SEEDED
@given(st.integers(12, 160), st.floats(8.0, 40.0), st.floats(0.0, 0.6), st.integers(0, 2**31),
       st.booleans())
def test_star_shaped_contours_give_a_valid_ngon_within_the_limit(m: int, radius: float, roughness: float,
                                                                 seed: int, clockwise: bool) -> None:
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 2.0 * math.pi, m))
    r = radius * (1.0 + roughness * rng.uniform(-0.5, 0.5, m))
    contour = np.c_[r * np.cos(t), r * np.sin(t)]
    contour = contour[::-1] if clockwise else contour
    result = simple_ngon(contour, LIMIT_MM)
    assume_simple = Polygon(contour).is_valid and shapely.minimum_clearance(Polygon(contour)) > 0.05
    if assume_simple:  # a simple contour with room always has an answer: the check can fail
        assert isinstance(result, SimpleNgon), result
    assert_good_answer(contour, result)


@settings(SEEDED, max_examples=30)
@given(st.lists(st.tuples(st.floats(-30, 30), st.floats(-30, 30)), min_size=3, max_size=24))
def test_point_clouds_in_any_order_give_a_valid_ngon_or_a_reason(points: list[tuple[float, float]]) -> None:
    assert_good_answer(points, simple_ngon(np.asarray(points), LIMIT_MM))


# -- adversarial contours ---------------------------------------------------------------------

@SEEDED
@given(st.floats(2.0, 6.0), st.floats(0.005, 2.5), st.floats(1.2, 2.2), st.floats(0.0, 0.15),
       st.integers(0, 2**31))
def test_spirals_with_near_touching_turns(width: float, gap: float, turns: float, noise: float,
                                          seed: int) -> None:
    t = np.linspace(0.0, 2.0 * math.pi * turns, 48)
    r = width + (width + gap) * t / (2.0 * math.pi)
    strip = LineString(np.c_[r * np.cos(t), r * np.sin(t)]).buffer(width / 2.0, 2, cap_style="flat")
    if strip.geom_type != "Polygon":
        return
    contour = _noisy_ring(strip, 0.6, noise, seed)
    assert_good_answer(contour, simple_ngon(contour, LIMIT_MM))


@SEEDED
@given(st.floats(4.0, 10.0), st.floats(0.002, 3.0), st.floats(0.0, 0.1), st.integers(0, 2**31))
def test_rings_with_a_slit_down_to_micrometres(width: float, slit: float, noise: float, seed: int) -> None:
    ring = Point(0, 0).buffer(25.0, 12).difference(Point(0, 0).buffer(25.0 - width, 12))
    cee = ring.difference(box(0.0, -slit / 2.0, 30.0, slit / 2.0))
    contour = _noisy_ring(cee, 0.6, noise, seed)
    result = simple_ngon(contour, LIMIT_MM)
    if slit > 2.0 * LIMIT_MM + 0.5 and noise < 0.05:  # the slit is wider than any chord bridges
        assert isinstance(result, SimpleNgon), result
    assert_good_answer(contour, result)


@SEEDED
@given(st.integers(0, 2**31), st.integers(1, 6), st.integers(1, 6), st.integers(0, 3))
def test_duplicates_collinear_runs_and_zero_width_spikes(seed: int, dups: int, runs: int, spikes: int) -> None:
    rng = np.random.default_rng(seed)
    pts = [list(p) for p in np.asarray(Point(0, 0).buffer(20.0, 4).exterior.coords)[:-1]]
    for _ in range(runs):  # exactly collinear points along an edge
        k = int(rng.integers(len(pts)))
        a, b = np.asarray(pts[k]), np.asarray(pts[(k + 1) % len(pts)])
        pts[k + 1:k + 1] = [list(a + s * (b - a)) for s in sorted(rng.uniform(0.05, 0.95, 3))]
    for _ in range(spikes):  # out and back along one line: zero width
        k = int(rng.integers(len(pts)))
        tip = np.asarray(pts[k]) * float(rng.uniform(1.1, 1.6))
        pts[k + 1:k + 1] = [list(tip), list(pts[k])]
    for _ in range(dups):
        k = int(rng.integers(len(pts)))
        pts.insert(k, list(pts[k]))
    contour = np.asarray(pts)
    result = simple_ngon(contour, LIMIT_MM)
    assert isinstance(result, SimpleNgon), result  # an octagon is in there, within the limit
    assert_good_answer(contour, result)


def test_figure_eights_are_made_one_outline_or_refused_with_the_reason() -> None:
    t = np.linspace(0.0, 2.0 * math.pi, 200, endpoint=False)
    balanced = np.c_[20.0 * np.sin(t), 10.0 * np.sin(2.0 * t)]  # two equal loops crossing
    result = simple_ngon(balanced, LIMIT_MM)
    assert isinstance(result, NgonRefusal)
    assert result.reason == "the contour crosses itself into 2 parts"
    # a square whose tab is a bow tie: the fitter's n-gon crosses itself as the contour does
    tab = LineString([(0, 0), (18, 0), (22, -8), (18, -8), (22, 0), (40, 0), (40, 40), (0, 40), (0, 0)])
    contour = np.asarray(tab.segmentize(0.5).coords)[:-1]
    assert ngon_problem(fit_ngon(contour, LIMIT_MM).vertices_mm).startswith("self-intersection")
    result = simple_ngon(contour, LIMIT_MM)
    assert isinstance(result, SimpleNgon) and result.repair == "the contour crossed itself: made valid"
    assert_good_answer(contour, result)
    assert result.n == 7  # the square and the tab's upper triangle; the lower one (0.5 %) is dropped


@pytest.mark.parametrize(("contour", "reason"), [
    ([[0, 0], [1, 1], [2, 2], [3, 3]], "the contour encloses no area"),
    ([[0, 0], [1, 0]], "the contour needs 3 or more points, got shape (2, 2)"),
    ([[0, 0], [10, 0], [float("nan"), 5]], "the contour has a non-finite coordinate"),
    ([[0, 0], [10, 0], [float("inf"), 5]], "the contour has a non-finite coordinate"),
])
def test_unusable_contours_are_refused_with_the_reason(contour: list[list[float]], reason: str) -> None:
    result = simple_ngon(contour, LIMIT_MM)
    assert isinstance(result, NgonRefusal) and result.reason == reason


def test_a_slit_narrower_than_the_clearance_is_refused_saying_why() -> None:
    slit = box(0.0, 0.0, 20.0, 20.0).difference(box(9.998, 8.0, 10.002, 21.0))  # 4 um wide, 12 mm deep
    contour = np.asarray(shapely.segmentize(slit.exterior, 0.5).coords)[:-1]
    result = simple_ngon(contour, LIMIT_MM)
    assert isinstance(result, NgonRefusal)
    assert result.reason == ("no valid simple n-gon within 1.5 mm (the fitter's: duplicate vertices 1 and 3 "
                             "at (10.00, 20.00) mm; after 8 repairs: duplicate vertices 2 and 4 at "
                             "(10.00, 20.00) mm)")
    wider = box(0.0, 0.0, 20.0, 20.0).difference(box(9.996, 8.0, 10.004, 21.0))  # 8 um: an answer
    contour = np.asarray(shapely.segmentize(wider.exterior, 0.5).coords)[:-1]
    result = simple_ngon(contour, LIMIT_MM)
    assert isinstance(result, SimpleNgon)
    assert_good_answer(contour, result)


def test_the_fitters_valid_ngon_is_kept_as_it_is() -> None:
    t = np.linspace(0.0, 2.0 * math.pi, 300, endpoint=False)
    contour = np.c_[30.0 * np.cos(t), 18.0 * np.sin(t)]
    fit, ours = fit_ngon(contour, LIMIT_MM), simple_ngon(contour, LIMIT_MM)
    assert isinstance(ours, SimpleNgon) and ours.repair == ""
    assert np.array_equal(ours.vertices_mm, fit.vertices_mm) and ours.hausdorff_mm == fit.hausdorff_mm


def test_ngon_problem_names_each_defect() -> None:
    assert ngon_problem([(0, 0), (10, 0), (10, 10), (0, 10)]) is None
    assert ngon_problem([(0, 0), (10, 0)]) == "fewer than 3 vertices (shape (2, 2))"
    assert ngon_problem([(0, 0), (10, 0), (10, 10), (5, 0.001), (0, 10)]) == \
        "near self-touch (0.0010 mm apart)"
    assert ngon_problem([(0, 0), (10, 0), (10, 10), (10, 10.001), (0, 10)]) == \
        "duplicate vertices 3 and 4 at (10.00, 10.00) mm"
    assert ngon_problem([(0, 0), (10, 0), (10, 10), (15, 10), (10, 10.5), (0, 10)]) is None
    assert ngon_problem([(0, 0), (10, 0), (10, 10), (15, 10), (10, 10), (0, 10)]).startswith("duplicate")


def test_limit_must_be_positive() -> None:
    with pytest.raises(ValueError, match="limit_mm must be finite and positive, got 0.0"):
        simple_ngon([[0, 0], [1, 0], [0, 1]], 0.0)


@pytest.mark.parametrize("module", [grasper.perception.polygon, grasper.perception.facts])
def test_doctests(module: object) -> None:
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)  # type: ignore[arg-type]
    assert result.failed == 0 and result.attempted > 0
