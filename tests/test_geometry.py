"""grasper.geometry's span and distance give exactly what the per-polygon shapely forms gave.

The reference forms below are min_span and closest_distance as they were before issue 11
(verbatim from grasper/geometry.py at 21f3245): one Polygon, translate, rotate,
intersection and distance per object.  The new ones transform every object at once with
shapely's own affine arithmetic; the results must be equal, not merely close.
"""

from __future__ import annotations

import numpy as np
import pytest
from shapely import affinity
from shapely.geometry import LineString, Polygon, box

from grasper import geometry

_FAR_MM = 1.0e5


def _in_grasp_frame_ref(vertices, x, y, angle_deg):  # type: ignore[no-untyped-def]
    poly = Polygon([(float(px), float(py)) for px, py in vertices])
    moved = affinity.translate(poly, -x, -y)
    return affinity.rotate(moved, -angle_deg, origin=(0.0, 0.0))


def _band_ref(band_mm):  # type: ignore[no-untyped-def]
    return box(-_FAR_MM, -band_mm / 2.0, _FAR_MM, band_mm / 2.0)


def min_span_ref(vertices, x, y, angle_deg, band_mm):  # type: ignore[no-untyped-def]
    clipped = _in_grasp_frame_ref(vertices, x, y, angle_deg).intersection(_band_ref(band_mm))
    if clipped.is_empty:
        return (0.0, 0.0)
    minu, _, maxu, _ = clipped.bounds
    return (round(max(0.0, -minu), 6), round(max(0.0, maxu), 6))


def closest_distance_ref(others, x, y, angle_deg, band_mm):  # type: ignore[no-untyped-def]
    axis = LineString([(0.0, -band_mm / 2.0), (0.0, band_mm / 2.0)])
    best = geometry.NO_NEIGHBOUR_MM
    for vertices in others:
        clipped = _in_grasp_frame_ref(vertices, x, y, angle_deg).intersection(_band_ref(band_mm))
        if not clipped.is_empty:
            best = min(best, float(clipped.distance(axis)))
    return round(best, 6)


def _blob(rng: np.random.Generator, cx: float, cy: float) -> list[tuple[float, float]]:
    """A simple CCW polygon (star-shaped about its centre), as the scene facts hold them."""
    while True:
        n = int(rng.integers(3, 14))
        t = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
        r = rng.uniform(5.0, 25.0, n)
        pts = [(float(cx + a * np.cos(b)), float(cy + a * np.sin(b))) for a, b in zip(r, t, strict=True)]
        if geometry.polygon_problem(pts) == "ok":
            return pts


@pytest.mark.parametrize("seed", range(6))
def test_span_and_distance_equal_the_per_polygon_forms(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(60):
        target = _blob(rng, 330.0, 0.0)
        others = [_blob(rng, 330.0 + rng.uniform(-70, 70), rng.uniform(-70, 70)) for _ in range(int(rng.integers(0, 7)))]
        x, y = 330.0 + rng.uniform(-10, 10), rng.uniform(-10, 10)
        angle = float(rng.choice([0.0, 90.0, -90.0, 45.0, rng.uniform(-90, 90)]))
        band = float(rng.choice([20.0, rng.uniform(2, 30)]))
        assert geometry.min_span(target, x, y, angle, band) == min_span_ref(target, x, y, angle, band)
        assert geometry.closest_distance(others, x, y, angle, band) == closest_distance_ref(others, x, y, angle, band)


def test_integer_arguments_as_prolog_may_send_them() -> None:
    square = [(310, -10), (350, -10), (350, 10), (310, 10)]
    assert geometry.min_span(square, 330, 0, 0, 20) == min_span_ref(square, 330, 0, 0, 20) == (20.0, 20.0)
    assert geometry.closest_distance([square], 290, 0, 0, 20) == closest_distance_ref([square], 290, 0, 0, 20)
