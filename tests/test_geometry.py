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

from grasper import geometry, geometry_kernels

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


def grasp_site_ref(vertices, others, x, y, angle_deg, band_mm, su, sv, shift, offset):  # type: ignore[no-untyped-def]
    """grasp_site by its definition: each polygon moved so the pads' centre is the origin,
    clipped to the band one by one."""
    du, dv = -su * offset, -sv * shift

    def span(vs):  # type: ignore[no-untyped-def]
        part = affinity.translate(_in_grasp_frame_ref(vs, x, y, angle_deg), -du, -dv).intersection(_band_ref(band_mm))
        return None if part.is_empty else (part.bounds[0], part.bounds[2])

    body = span(vertices)
    plus, minus = (max(0.0, body[1]), max(0.0, -body[0])) if body else (0.0, 0.0)
    gap_plus = gap_minus = geometry.NO_NEIGHBOUR_MM
    for lo, hi in filter(None, map(span, others)):
        if lo >= 0.0:
            gap_plus = min(gap_plus, lo)
        elif hi <= 0.0:
            gap_minus = min(gap_minus, -hi)
        else:
            gap_plus = gap_minus = 0.0
    near, far = (plus, minus) if su == 1 else (minus, plus)
    ng, fg = (gap_plus, gap_minus) if su == 1 else (gap_minus, gap_plus)
    return tuple(round(v, 6) for v in (near, far, ng, fg))


@pytest.mark.parametrize("seed", range(4))
def test_grasp_site_equals_its_per_polygon_form_with_vertices_or_scene_shapes(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    for _ in range(40):
        scene = [_blob(rng, 330.0, 0.0)] + [_blob(rng, 330.0 + rng.uniform(-60, 60), rng.uniform(-60, 60))
                                            for _ in range(int(rng.integers(0, 7)))]
        target, others = scene[0], scene[1:]
        self_shape, other_shapes = geometry.scene_shapes(scene)[0]
        x, y = 330.0 + rng.uniform(-10, 10), rng.uniform(-10, 10)
        angle = float(rng.choice([0.0, 90.0, rng.uniform(-180, 180)]))
        band = float(rng.choice([20.0, rng.uniform(2, 30)]))
        for _ in range(3):
            su, sv = int(rng.choice([1, -1])), int(rng.choice([1, -1]))
            shift, offset = float(rng.choice([0.0, rng.uniform(0, 15)])), float(rng.choice([0.0, rng.uniform(0, 6)]))
            ref = grasp_site_ref(target, others, x, y, angle, band, su, sv, shift, offset)
            got = geometry.grasp_site(target, others, x, y, angle, band, su, sv, shift, offset)
            by_shapes = geometry.grasp_site(self_shape, other_shapes, x, y, angle, band, su, sv, shift, offset)
            assert got == by_shapes
            assert got == pytest.approx(ref, abs=2e-6)


def neighbour_side_ref(others, x, y, angle_deg, band_mm):  # type: ignore[no-untyped-def]
    """neighbour_side by its definition: each neighbour intersected with the band, one by one."""
    axis = LineString([(0.0, -band_mm / 2.0), (0.0, band_mm / 2.0)])
    parts = [p for p in (_in_grasp_frame_ref(vs, x, y, angle_deg).intersection(_band_ref(band_mm)) for vs in others)
             if not p.is_empty]
    if not parts:
        return (1, 1)
    nearest = min(parts, key=lambda p: p.distance(axis))  # the first of the nearest, as argmin
    minu, _, maxu, _ = nearest.bounds
    return (1 if minu + maxu >= 0.0 else -1, 1 if nearest.centroid.y >= -1e-9 else -1)  # on the axis: +1


def clear_shift_ref(others, x, y, angle_deg, band_mm, sv, margin, cap):  # type: ignore[no-untyped-def]
    axis = LineString([(0.0, -band_mm / 2.0), (0.0, band_mm / 2.0)])
    moved = [_in_grasp_frame_ref(vs, x, y, angle_deg) for vs in others]
    inside = [(m.intersection(_band_ref(band_mm)).distance(axis), k) for k, m in enumerate(moved)
              if not m.intersection(_band_ref(band_mm)).is_empty]
    if not inside:
        return 0.0
    _, vmin, _, vmax = moved[min(inside)[1]].bounds
    need = max(0.0, band_mm / 2.0 - vmin if sv == 1 else band_mm / 2.0 + vmax)
    return 0.0 if need > cap else round(min(cap, need + margin), 6)


@pytest.mark.parametrize("seed", range(4))
def test_neighbour_side_and_clear_shift_equal_their_per_polygon_forms(seed: int) -> None:
    """The band is clipped with GEOS's rectangle clip, only where the bounds reach it."""
    rng = np.random.default_rng(200 + seed)
    for _ in range(60):
        others = [_blob(rng, 330.0 + rng.uniform(-60, 60), rng.uniform(-60, 60)) for _ in range(int(rng.integers(0, 7)))]
        shapes = geometry.scene_shapes([[(0, 0), (1, 0), (0, 1)], *others])[0][1]
        x, y = 330.0 + rng.uniform(-10, 10), rng.uniform(-10, 10)
        angle = float(rng.choice([0.0, 90.0, rng.uniform(-180, 180)]))
        band = float(rng.choice([20.0, rng.uniform(2, 30)]))
        side = geometry.neighbour_side(shapes, x, y, angle, band)
        assert side == geometry.neighbour_side(others, x, y, angle, band) == neighbour_side_ref(others, x, y, angle, band)
        sv, margin, cap = side[1], float(rng.uniform(0, 5)), float(rng.choice([5.0, 30.0]))
        assert geometry.clear_shift(shapes, x, y, angle, band, sv, margin, cap) == pytest.approx(
            clear_shift_ref(others, x, y, angle, band, sv, margin, cap), abs=2e-6)


def _notched(rng: np.random.Generator, cx: float, cy: float) -> list[tuple[float, float]]:
    """A U-shaped CCW piece around (cx, cy): two arms along y joined beyond +y, so that a
    band across its arms holds two parts, one on each side of the centre."""
    w, gap, reach, base = rng.uniform(3, 8), rng.uniform(4, 15), rng.uniform(15, 40), rng.uniform(4, 10)
    return [(cx - gap - w, cy - reach), (cx - gap, cy - reach), (cx - gap, cy + reach), (cx + gap, cy + reach),
            (cx + gap, cy - reach), (cx + gap + w, cy - reach), (cx + gap + w, cy + reach + base),
            (cx - gap - w, cy + reach + base)]


@pytest.mark.parametrize("seed", range(3))
def test_a_neighbour_around_the_grasp_point_is_measured_by_its_parts(seed: int) -> None:
    """A neighbour whose band part lies on both sides of the grasp point (a U around it)
    is as far as its nearer arm, not 0: its distance is GEOS's, and the nearest is the
    per-polygon forms' nearest."""
    rng = np.random.default_rng(400 + seed)
    for _ in range(40):
        others = [_notched(rng, 330.0 + rng.uniform(-3, 3), rng.uniform(-3, 3))]
        others += [_blob(rng, 330.0 + rng.uniform(-60, 60), rng.uniform(-60, 60)) for _ in range(int(rng.integers(0, 4)))]
        x, y, band = 330.0, 0.0, float(rng.uniform(2, 20))
        angle = float(rng.choice([0.0, rng.uniform(-20, 20)]))
        side = geometry.neighbour_side(others, x, y, angle, band)
        assert side == neighbour_side_ref(others, x, y, angle, band)
        assert geometry.clear_shift(others, x, y, angle, band, side[1], 2.0, 30.0) == pytest.approx(
            clear_shift_ref(others, x, y, angle, band, side[1], 2.0, 30.0), abs=2e-6)


def test_band_moment_gives_the_centroid_of_the_part_in_the_band() -> None:
    """The kernels' clip, moments and extents against shapely's, on convex and concave pieces."""
    rng = np.random.default_rng(500)
    for k in range(200):
        vs = _notched(rng, 0.0, 0.0) if k % 2 else _blob(rng, 0.0, 0.0)
        x, y, angle = rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-180, 180)
        lo = rng.uniform(-20, 10)
        hi = lo + rng.uniform(1, 25)
        part = _in_grasp_frame_ref(vs, x, y, angle).intersection(box(-_FAR_MM, lo, _FAR_MM, hi))
        ring = np.array([*vs, vs[0]], dtype=float)
        cosp, sinp = geometry._rotation(angle)
        area2, moment6 = geometry_kernels.band_moment(ring, x, y, cosp, sinp, lo, hi)
        assert area2 / 2.0 == pytest.approx(part.area, rel=1e-9, abs=1e-9)
        if part.area > 1e-6:
            assert moment6 / (3.0 * area2) == pytest.approx(part.centroid.y, rel=1e-7, abs=1e-7)
        row = geometry_kernels.band_extents(ring, np.array([0, len(ring)]), x, y, cosp, sinp, lo, hi)[0]
        assert bool(row[geometry_kernels.HIT]) == (part.area > 0.0)
        if part.area > 0.0:
            assert (row[geometry_kernels.U_MIN], row[geometry_kernels.U_MAX]) == pytest.approx((part.bounds[0], part.bounds[2]), abs=1e-9)


def face_protrusion_ref(vertices, faces, x, y, angle_deg, band_mm):  # type: ignore[no-untyped-def]
    """face_protrusion by intersections with the band (from grasper/geometry.py at 4d7042b)."""
    import shapely

    hull = shapely.convex_hull(shapely.multipoints(faces))
    body = _in_grasp_frame_ref(vertices, x, y, angle_deg).intersection(_band_ref(band_mm))
    if body.is_empty:
        return 0.0
    moved = affinity.rotate(affinity.translate(hull, -x, -y), -angle_deg, origin=(0.0, 0.0))
    reach = moved.intersection(_band_ref(band_mm))
    bmin, _, bmax, _ = body.bounds
    hmin, _, hmax, _ = reach.bounds if not reach.is_empty else (0.0, 0.0, 0.0, 0.0)
    return round(max(0.0, bmax - hmax) + max(0.0, hmin - bmin), 6)


@pytest.mark.parametrize("seed", range(3))
def test_face_protrusion_equals_its_intersection_form(seed: int) -> None:
    """The object's and the faces' hull's extents in the band, on each face pair's grasp."""
    rng = np.random.default_rng(600 + seed)
    for _ in range(40):
        vs = _notched(rng, 330.0, 0.0) if rng.random() < 0.3 else _blob(rng, 330.0, 0.0)
        for fi, fj, _a, _o, _s, gx, gy, gangle in geometry.face_pairs(vs)[:6]:
            n = len(vs)
            faces = [vs[fi - 1], vs[fi % n], vs[fj - 1], vs[fj % n]]
            band = float(rng.choice([20.0, rng.uniform(2, 30)]))
            got = geometry.face_protrusion(vs, faces, gx, gy, gangle, band)
            assert got == pytest.approx(face_protrusion_ref(vs, faces, gx, gy, gangle, band), abs=2e-6)


def face_pairs_ref(vertices):  # type: ignore[no-untyped-def]
    """face_pairs one pair at a time (verbatim from grasper/geometry.py at bf2737f)."""
    import math

    def unit(dx, dy):  # type: ignore[no-untyped-def]
        n = math.hypot(dx, dy)
        return (dx / n, dy / n)

    def pair(fi, fj, ni, nj):  # type: ignore[no-untyped-def]
        dot = -(ni[0] * nj[0] + ni[1] * nj[1])
        angle = math.degrees(math.acos(max(-1.0, min(1.0, dot))))
        if angle >= 90.0:
            return None
        ux, uy = unit(nj[0] - ni[0], nj[1] - ni[1])
        vx, vy = -uy, ux
        si = sum(p[0] * ux + p[1] * uy for p in fi) / 2.0
        sj = sum(p[0] * ux + p[1] * uy for p in fj) / 2.0
        sep = sj - si
        if sep <= 0.0:
            return None
        ai = sorted(p[0] * vx + p[1] * vy for p in fi)
        aj = sorted(p[0] * vx + p[1] * vy for p in fj)
        lo, hi = max(ai[0], aj[0]), min(ai[1], aj[1])
        overlap = max(0.0, hi - lo)
        uc, vc = (si + sj) / 2.0, (lo + hi) / 2.0
        gx, gy = uc * ux + vc * vx, uc * uy + vc * vy
        gangle = math.degrees(math.atan2(uy, ux))
        if gangle <= -90.0:
            gangle += 180.0
        elif gangle > 90.0:
            gangle -= 180.0
        return tuple(round(v, 6) for v in (angle, overlap, sep, gx, gy, gangle))

    pts = [(float(px), float(py)) for px, py in vertices]
    n = len(pts)
    faces = [(pts[k], pts[(k + 1) % n]) for k in range(n)]
    normals = [unit(b[1] - a[1], a[0] - b[0]) for a, b in faces]
    return [(i + 1, j + 1, *r) for i in range(n) for j in range(i + 1, n)
            if (r := pair(faces[i], faces[j], normals[i], normals[j])) is not None]


@pytest.mark.parametrize("seed", range(3))
def test_face_pairs_equal_the_pair_at_a_time_form(seed: int) -> None:
    """All pairs at once in numpy: the same rows, equal, not merely close."""
    rng = np.random.default_rng(300 + seed)
    for _ in range(300):
        pts = _blob(rng, 330.0, 0.0)
        if rng.random() < 0.3:  # integer vertices: axis-aligned and exactly parallel faces
            pts = [(round(x), round(y)) for x, y in pts]
            if geometry.polygon_problem(pts) != "ok" or len(set(pts)) < len(pts):
                continue
        assert geometry.face_pairs(pts) == face_pairs_ref(pts)
    for square in ([(0, 0), (40, 0), (40, 20), (0, 20)], [(0, 0), (10, 0), (0, 10)]):
        assert geometry.face_pairs(square) == face_pairs_ref(square)


def test_scene_shapes_are_checked_and_stand_for_their_vertices() -> None:
    square = [(310, -10), (350, -10), (350, 10), (310, 10)]
    near = [(355, -5), (365, -5), (365, 5), (355, 5)]
    far = [(280, 30), (300, 30), (300, 40), (280, 40)]
    (sq, sq_others), (nb, nb_others), _ = geometry.scene_shapes([square, near, far])
    assert geometry.neighbour_side(sq_others, 330, 0, 0, 20) == geometry.neighbour_side([near, far], 330, 0, 0, 20)
    assert geometry.clear_shift(sq_others, 330, 0, 0, 20, 1, 3, 20) == geometry.clear_shift([near, far], 330, 0, 0, 20, 1, 3, 20)
    assert geometry.face_protrusion(nb, near, 360, 0, 0, 20) == 0.0
    with pytest.raises(geometry.GeometryError, match="expected the shapes of one object, got 2"):
        geometry.grasp_site(nb_others, sq, 330, 0, 0, 20, 1, 1, 0, 0)
    with pytest.raises(geometry.GeometryError, match="scene_shapes: object 2 of 2 is not a simple polygon"):
        geometry.scene_shapes([square, [(0, 0), (10, 10), (10, 0), (0, 10)]])
