"""Numeric geometry for the grasping domain theory, called from Prolog with ``py_call``.

These are the *foreign predicates* of ``kb/domain.pl``: plain functions over plain
data (vertex lists in mm, table frame, CCW; angles in degrees) so that janus can
convert arguments and results.  The one exception is :class:`Shapes`: a scene's
polygons, checked once when the scene is asserted (:func:`scene_shapes`), that Prolog
holds as object references and passes where vertex lists would go, so a plan's many
calls neither convert nor check them again.  The Prolog side
declares, for each of them, which outputs are data-approximate and their
qualitative influences; nothing here knows about qualitative reasoning.

Grasp frame: origin at the grasp point ``(x, y)``; ``u`` along the closing axis at
``angle_deg`` (counter-clockwise from the table x axis), ``v`` along the faces
(``u`` turned +90 deg).  A finger pad covers the band ``|v| <= band_mm / 2``.

Inputs are checked where each function is entered: vertices must be 3 or more finite
(x, y) pairs forming a valid (simple) polygon, face_pairs' counter-clockwise without a
zero-length face, and numbers finite (a band positive).  Anything else raises
:class:`~grasper.errors.GeometryError` (a ``PlanningError``) saying what is wrong, and so
does any GEOS error inside; Prolog's planning turns it into a refusal with that reason.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from itertools import chain
from math import cos, pi, sin

import numpy as np
import numpy.typing as npt
import shapely
from shapely.errors import GEOSException
from shapely.geometry import LineString, Polygon, box

from grasper.errors import GeometryError
from grasper.geometry_kernels import (
    HIT,
    U_MAX,
    U_MIN,
    V_MAX,
    V_MIN,
    band_extents,
    band_moment,
    face_pair_rows,
)

__all__ = [
    "NO_NEIGHBOUR_MM",
    "min_span",
    "closest_distance",
    "face_pairs",
    "neighbour_side",
    "grasp_site",
    "clear_shift",
    "face_protrusion",
    "polygon_problem",
    "Shapes",
    "scene_shapes",
]

NO_NEIGHBOUR_MM = 1.0e6  # distance reported when no other object lies in the band (mm)
_FAR_MM = 1.0e5  # half length of the band strip (mm); far beyond the workspace
_CENTRED_MM = 1.0e-9  # a centroid this near the closing axis is on it (rounding decides no side)

Vertices = Sequence[Sequence[float]]


@dataclass(frozen=True, eq=False)
class Shapes:
    """Checked polygons of a scene (one object's, or all its neighbours'), passed from
    Prolog as an object reference in place of vertex lists."""

    polygons: tuple[Polygon, ...]


def scene_shapes(objects: Sequence[Vertices]) -> list[list[Shapes]]:
    """For each object of a scene, in order, ``[itself, the others]`` as :class:`Shapes`
    (the others in the scene's order).

    >>> sq = [(0, 0), (10, 0), (10, 10), (0, 10)]
    >>> [[len(s.polygons) for s in pair] for pair in scene_shapes([sq, sq, sq])]
    [[1, 2], [1, 2], [1, 2]]

    Raises:
        GeometryError: an object is not a valid simple polygon.
    """
    polys = [_polygon(v, f"scene_shapes: object {k + 1} of {len(objects)}") for k, v in enumerate(objects)]
    return [[Shapes((p,)), Shapes(tuple(polys[:k] + polys[k + 1:]))] for k, p in enumerate(polys)]


def _object(vertices: Vertices | Shapes, what: str) -> Polygon:
    """The object's checked polygon: given as :class:`Shapes` of one, or as vertices."""
    if isinstance(vertices, Shapes):
        if len(vertices.polygons) != 1:
            raise GeometryError(f"{what}: expected the shapes of one object, got {len(vertices.polygons)}")
        return vertices.polygons[0]
    return _polygon(vertices, what)


def _others(others: Sequence[Vertices] | Shapes, what: str) -> Sequence[Polygon]:
    """The neighbours' checked polygons: given as :class:`Shapes`, or as vertex lists."""
    if isinstance(others, Shapes):
        return others.polygons
    return [_polygon(v, f"{what}: neighbour {k + 1} of {len(others)}") for k, v in enumerate(others)]


def _rotation(angle_deg: float) -> tuple[float, float]:
    """Cosine and sine of ``-angle_deg`` as shapely's ``rotate`` computes them (each
    below 2.5e-16 in size made 0)."""
    angle = -angle_deg * pi / 180.0
    cosp, sinp = cos(angle), sin(angle)
    if abs(cosp) < 2.5e-16:
        cosp = 0.0
    if abs(sinp) < 2.5e-16:
        sinp = 0.0
    return cosp, sinp


def _to_grasp_frame(coords: npt.NDArray[np.float64], x: float, y: float, angle_deg: float) -> npt.NDArray[np.float64]:
    """Table-frame coordinates (N,2) into the grasp frame: shapely's ``translate(-x, -y)``
    then ``rotate(-angle_deg, origin=(0, 0))``, with the very same arithmetic (their
    affine matrices applied element by element), so the results are shapely's own."""
    cosp, sinp = _rotation(angle_deg)
    # shapely's matrices reduce to these operations, each rounded as there (up to the sign
    # of a zero): 1.0 * c + 0.0 * c' + t is c + t, and the rotation's offset is 0.0
    mx, my = (coords - (x, y)).T
    out = np.empty_like(coords)
    out[:, 0] = cosp * mx - sinp * my
    out[:, 1] = sinp * mx + cosp * my
    return out


def _in_grasp_frame(polygons: Sequence[Polygon], x: float, y: float, angle_deg: float) -> npt.NDArray[np.object_]:
    """The polygons moved into the grasp frame, all at once (shapely.transform)."""
    return shapely.transform(np.asarray(polygons, dtype=object),
                             lambda c: _to_grasp_frame(c, x, y, angle_deg))


@dataclass(frozen=True, eq=False, slots=True)
class _Rings:
    """Polygons' exterior rings as :func:`~grasper.geometry_kernels.band_extents` takes them.

    Attributes:
        polygons: The polygons (held, so the ids that key ``_RINGS`` stay theirs).
        coords: ``(N, 2)``: every ring's vertices, table frame, one ring after the other,
            each closed, as shapely holds them.
        starts: ``(k + 1,)``: where each ring starts in ``coords``, then ``N``.
    """

    polygons: Sequence[Polygon]
    coords: npt.NDArray[np.float64]
    starts: npt.NDArray[np.int64]


_RINGS: dict[tuple[int, ...], _Rings] = {}
_RINGS_MAX = 256  # a scene's objects and their neighbour sets, a few scenes' worth


def _rings(polygons: Sequence[Polygon]) -> _Rings:
    """The polygons' rings, kept per polygons: they are :func:`_validated`'s, and each
    entry holds them, so their ids name them."""
    key = tuple(map(id, polygons))
    rings = _RINGS.get(key)
    if rings is None:
        coords, owner = shapely.get_coordinates(
            shapely.get_exterior_ring(np.asarray(polygons, dtype=object)), return_index=True)
        starts = np.searchsorted(owner, np.arange(len(polygons) + 1)).astype(np.int64)
        rings = _Rings(polygons, np.ascontiguousarray(coords), starts)
        if len(_RINGS) >= _RINGS_MAX:
            _RINGS.clear()
        _RINGS[key] = rings
    return rings


def _extents(polygons: Sequence[Polygon], x: float, y: float, angle_deg: float,
             lo: float, hi: float) -> list[list[float]]:
    """:func:`~grasper.geometry_kernels.band_extents` of the polygons in the grasp frame of
    ``(x, y, angle_deg)`` and the band ``lo <= v <= hi``: a row per polygon."""
    rings = _rings(polygons)
    cosp, sinp = _rotation(angle_deg)
    return band_extents(rings.coords, rings.starts, x, y, cosp, sinp, lo, hi).tolist()  # type: ignore[no-any-return]


def _band_part(poly: Polygon, x: float, y: float, angle_deg: float, band_mm: float) -> Polygon:
    """One polygon's part in the pad band, in the grasp frame (GEOS's rectangle clip)."""
    moved = _in_grasp_frame([poly], x, y, angle_deg)[0]
    return shapely.clip_by_rect(moved, -_FAR_MM, -band_mm / 2.0, _FAR_MM, band_mm / 2.0)


def _nearest(polygons: Sequence[Polygon], x: float, y: float, angle_deg: float,
             band_mm: float) -> tuple[int, list[float]] | None:
    """The index of the polygon whose part in the pad band is nearest the closing axis
    (the first of the nearest) and its :func:`_extents` row; None if no polygon has a
    part in the band.

    A part wholly on one side of the axis is as far from it as its nearest vertex, the
    smaller ``|u|`` of its extent; one whose extent reaches across the axis may still
    miss it (a concave piece around the grasp point), so its distance is GEOS's."""
    best: tuple[int, list[float]] | None = None
    best_d = math.inf
    for k, row in enumerate(_extents(polygons, x, y, angle_deg, -band_mm / 2.0, band_mm / 2.0)):
        if row[HIT]:
            umin, umax = row[U_MIN], row[U_MAX]
            d = umin if umin >= 0.0 else -umax if umax <= 0.0 else float(
                shapely.distance(_band_part(polygons[k], x, y, angle_deg, band_mm), _axis(band_mm)))
            if d < best_d:
                best, best_d = (k, row), d
    return best


def _number(name: str, value: object) -> float:
    """`value` as a finite float, else GeometryError naming it."""
    try:
        f = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise GeometryError(f"`{name}` must be a number, got {value!r}") from None
    if not math.isfinite(f):
        raise GeometryError(f"`{name}` must be finite, got {value!r}")
    return f


def _points(vertices: Vertices, what: str) -> list[tuple[float, float]]:
    """The vertices as 3 or more finite (x, y) floats, else GeometryError saying why."""
    try:
        pts = [(float(px), float(py)) for px, py in vertices]
    except (TypeError, ValueError):
        raise GeometryError(f"{what}: vertices must be (x, y) number pairs, got {str(vertices)[:80]}") from None
    if len(pts) < 3:
        raise GeometryError(f"{what}: a polygon needs 3 or more vertices, got {len(pts)}")
    if not all(map(math.isfinite, chain.from_iterable(pts))):
        raise GeometryError(f"{what}: a vertex is not finite")
    return pts


def _polygon(vertices: Vertices, what: str = "the object") -> Polygon:
    """A valid polygon of the vertices, else GeometryError (GEOS gives wrong answers or
    raises on invalid ones).  Validated polygons are kept by their vertices (shapely's are
    immutable): a scene's neighbours are asked about on every call of a plan."""
    key = _key(vertices)
    known = _KNOWN.get(key) if key is not None else None
    if known is not None:
        return known
    poly, problem = _validated(tuple(_points(vertices, what)))
    if problem:
        raise GeometryError(f"{what} is not a simple polygon: {problem}")
    _know(key, poly)
    return poly


def _key(vertices: Vertices) -> tuple[object, ...] | None:
    try:
        return tuple(map(tuple, vertices))
    except TypeError:
        return None


def _know(key: tuple[object, ...] | None, poly: Polygon) -> None:
    if key is not None:
        if len(_KNOWN) >= 256:
            _KNOWN.clear()
        _KNOWN[key] = poly


_KNOWN: dict[tuple[object, ...], Polygon] = {}  # vertices as given -> their checked polygon


@lru_cache(maxsize=256)
def _validated(points: tuple[tuple[float, float], ...]) -> tuple[Polygon, str]:
    poly = shapely.polygons(np.array(points))  # the same polygon as Polygon(points), in a third less time
    return poly, "" if poly.is_valid else str(shapely.is_valid_reason(poly))


def _band_mm(band_mm: object) -> float:
    band = _number("band_mm", band_mm)
    if band <= 0.0:
        raise GeometryError(f"`band_mm` must be positive, got {band_mm!r}")
    return band


@lru_cache(maxsize=8)
def _band(band_mm: float) -> Polygon:
    return box(-_FAR_MM, -band_mm / 2.0, _FAR_MM, band_mm / 2.0)


@lru_cache(maxsize=8)
def _axis(band_mm: float) -> LineString:
    """The closing axis across the pad band, in the grasp frame."""
    return LineString([(0.0, -band_mm / 2.0), (0.0, band_mm / 2.0)])


def min_span(
    vertices: Vertices, x: float, y: float, angle_deg: float, band_mm: float
) -> tuple[float, float]:
    """Extent of an object on each side of the grasp point within the pad band.

    Returns ``(left, right)``: how far (mm, >= 0) the object reaches along ``-u``
    and ``+u`` inside ``|v| <= band_mm / 2``.  An object that misses the band gives
    ``(0.0, 0.0)``.

    >>> min_span([(-10, -5), (10, -5), (10, 5), (-10, 5)], 0, 0, 0, 20)
    (10.0, 10.0)
    >>> min_span([(-10, -5), (10, -5), (10, 5), (-10, 5)], 0, 0, 90, 4)
    (5.0, 5.0)
    >>> min_span([(100, 100), (110, 100), (110, 110)], 0, 0, 0, 20)
    (0.0, 0.0)
    >>> min_span([(0, 0), (10, 10), (10, 0), (0, 10)], 0, 0, 0, 20)
    Traceback (most recent call last):
    grasper.errors.GeometryError: min_span: the object is not a simple polygon: Self-intersection[5 5]

    Raises:
        GeometryError: the input is not as the module doc says, or GEOS failed on it.
    """
    poly = _polygon(vertices, "min_span: the object")
    x, y, angle_deg = _number("x", x), _number("y", y), _number("angle_deg", angle_deg)
    band_mm = _band_mm(band_mm)
    try:
        clipped = shapely.intersection(_in_grasp_frame([poly], x, y, angle_deg)[0], _band(band_mm))
    except GEOSException as err:
        raise GeometryError(f"min_span: GEOS failed on the object: {err}") from err
    if clipped.is_empty:
        return (0.0, 0.0)
    minu, _, maxu, _ = clipped.bounds
    return (round(max(0.0, -minu), 6), round(max(0.0, maxu), 6))


def closest_distance(
    others: Sequence[Vertices], x: float, y: float, angle_deg: float, band_mm: float
) -> float:
    """Distance (mm) along the closing axis from the grasp point to the nearest
    other object inside the pad band, ``NO_NEIGHBOUR_MM`` if there is none.

    >>> closest_distance([[(30, -5), (40, -5), (40, 5), (30, 5)]], 0, 0, 0, 20)
    30.0
    >>> closest_distance([[(30, 50), (40, 50), (40, 60)]], 0, 0, 0, 20)
    1000000.0
    >>> closest_distance([], 0, 0, 0, 20)
    1000000.0

    Raises:
        GeometryError: the input is not as the module doc says, or GEOS failed on it.
    """
    polygons = [_polygon(v, f"closest_distance: neighbour {k + 1} of {len(others)}")
                for k, v in enumerate(others)]
    x, y, angle_deg = _number("x", x), _number("y", y), _number("angle_deg", angle_deg)
    band_mm = _band_mm(band_mm)
    if not polygons:
        return round(NO_NEIGHBOUR_MM, 6)
    axis = _axis(band_mm)
    try:
        clipped = shapely.intersection(_in_grasp_frame(polygons, x, y, angle_deg), _band(band_mm))
        hits = clipped[~shapely.is_empty(clipped)]
        best = min([NO_NEIGHBOUR_MM, *(float(d) for d in shapely.distance(hits, axis))])
    except GEOSException as err:
        raise GeometryError(f"closest_distance: GEOS failed on the neighbours: {err}") from err
    return round(best, 6)


def neighbour_side(
    others: Sequence[Vertices] | Shapes, x: float, y: float, angle_deg: float, band_mm: float
) -> tuple[int, int]:
    """``(su, sv)``: on which side of the grasp point the nearest other object in the pad
    band lies, along the closing axis (``su``) and along the faces (``sv``), each +1 or -1
    (+1 if no object is in the band, or it lies across the axis: for ``sv``, its part in
    the band is centred on the closing axis to 1e-9 mm).  Moving away from that object is
    moving by ``-su`` along ``u`` and ``-sv`` along ``v``.

    >>> neighbour_side([[(30, 2), (40, 2), (40, 12), (30, 12)]], 0, 0, 0, 20)
    (1, 1)
    >>> neighbour_side([[(-40, -12), (-30, -12), (-30, -2), (-40, -2)]], 0, 0, 0, 20)
    (-1, -1)
    >>> neighbour_side([], 0, 0, 0, 20)
    (1, 1)

    Raises:
        GeometryError: the input is not as the module doc says, or GEOS failed on it.
    """
    polygons = _others(others, "neighbour_side")
    x, y, angle_deg = _number("x", x), _number("y", y), _number("angle_deg", angle_deg)
    band_mm = _band_mm(band_mm)
    if not polygons:
        return (1, 1)
    try:
        nearest = _nearest(polygons, x, y, angle_deg, band_mm)
        if nearest is None:
            return (1, 1)
        k, row = nearest
    except GEOSException as err:
        raise GeometryError(f"neighbour_side: GEOS failed on the neighbours: {err}") from err
    rings = _rings(polygons)
    area2, moment6 = band_moment(rings.coords[rings.starts[k]:rings.starts[k + 1]], x, y,
                                 *_rotation(angle_deg), -band_mm / 2.0, band_mm / 2.0)
    su = 1 if (row[U_MIN] + row[U_MAX]) >= 0.0 else -1
    # the part's centroid's v; a part whose area rounds to 0 (a sliver at the band's edge)
    # has no side either
    sv = 1 if area2 <= 0.0 or moment6 / (3.0 * area2) >= -_CENTRED_MM else -1
    return (su, sv)


def grasp_site(
    vertices: Vertices | Shapes, others: Sequence[Vertices] | Shapes, x: float, y: float,
    angle_deg: float, band_mm: float, su: int, sv: int, shift_mm: float, offset_mm: float,
) -> tuple[float, float, float, float]:
    """Clearances of a grasp moved away from the nearest neighbour (:func:`neighbour_side`'s
    ``su``, ``sv``) by ``shift_mm`` along the faces and ``offset_mm`` along the closing axis.

    The pads' centre is at ``(-su * offset_mm, -sv * shift_mm)`` in the grasp frame of
    ``(x, y, angle_deg)``.  Returns ``(near, far, near_gap, far_gap)`` measured from that
    centre along the closing axis within the pad band: the object's extent toward the
    neighbour's side (``su``) and away from it (mm, >= 0; 0 if the object misses the band),
    and the distance to the nearest other object on each of those sides
    (``NO_NEIGHBOUR_MM`` if none; 0 on both if one lies across the centre).

    >>> sq = [(-10, -5), (10, -5), (10, 5), (-10, 5)]
    >>> nb = [(30, 2), (40, 2), (40, 12), (30, 12)]
    >>> grasp_site(sq, [nb], 0, 0, 0, 20, 1, 1, 0, 0)
    (10.0, 10.0, 30.0, 1000000.0)
    >>> grasp_site(sq, [nb], 0, 0, 0, 20, 1, 1, 0, 4)   # 4 mm away along the closing axis
    (14.0, 6.0, 34.0, 1000000.0)
    >>> grasp_site(sq, [nb], 0, 0, 0, 20, 1, 1, 13, 0)  # 13 mm along the faces: out of band
    (10.0, 10.0, 1000000.0, 1000000.0)

    Raises:
        GeometryError: the input is not as the module doc says, or GEOS failed on it.
    """
    poly = _object(vertices, "grasp_site: the object")
    polygons = _others(others, "grasp_site")
    x, y, angle_deg = _number("x", x), _number("y", y), _number("angle_deg", angle_deg)
    band_mm = _band_mm(band_mm)
    shift, offset = _number("shift_mm", shift_mm), _number("offset_mm", offset_mm)
    if su not in (1, -1) or sv not in (1, -1):
        raise GeometryError(f"grasp_site: `su` and `sv` must be 1 or -1, got {su!r}, {sv!r}")
    du, dv = -su * offset, -sv * shift
    lo, hi = dv - band_mm / 2.0, dv + band_mm / 2.0
    hit, minu, maxu, _, _ = _extents([poly], x, y, angle_deg, lo, hi)[0]
    plus, minus = (max(0.0, maxu - du), max(0.0, du - minu)) if hit else (0.0, 0.0)
    spans = [(row[U_MIN] - du, row[U_MAX] - du)
             for row in (_extents(polygons, x, y, angle_deg, lo, hi) if polygons else []) if row[HIT]]
    gap_plus = gap_minus = NO_NEIGHBOUR_MM
    for lo, hi in spans:
        if lo >= 0.0:
            gap_plus = min(gap_plus, lo)
        elif hi <= 0.0:
            gap_minus = min(gap_minus, -hi)
        else:
            gap_plus = gap_minus = 0.0
    near, far = (plus, minus) if su == 1 else (minus, plus)
    near_gap, far_gap = (gap_plus, gap_minus) if su == 1 else (gap_minus, gap_plus)
    return (round(near, 6), round(far, 6), round(near_gap, 6), round(far_gap, 6))


def clear_shift(
    others: Sequence[Vertices] | Shapes, x: float, y: float, angle_deg: float, band_mm: float,
    sv: int, margin_mm: float, max_shift_mm: float,
) -> float:
    """The shift along the faces, away from the nearest other object in the pad band
    (side ``sv`` of :func:`neighbour_side`), that takes the band off that object with
    ``margin_mm`` to spare, capped at ``max_shift_mm``; 0 if no object is in the band or
    even ``max_shift_mm`` cannot take the band off it.

    >>> nb = [(30, 2), (40, 2), (40, 12), (30, 12)]
    >>> clear_shift([nb], 0, 0, 0, 20, 1, 3, 20)   # band edge at v = 10 -> -2, plus 3
    11.0
    >>> clear_shift([nb], 0, 0, 0, 20, 1, 3, 5)    # 8 mm needed, only 5 allowed
    0.0
    >>> clear_shift([], 0, 0, 0, 20, 1, 3, 20)
    0.0

    Raises:
        GeometryError: the input is not as the module doc says, or GEOS failed on it.
    """
    polygons = _others(others, "clear_shift")
    x, y, angle_deg = _number("x", x), _number("y", y), _number("angle_deg", angle_deg)
    band_mm = _band_mm(band_mm)
    margin, cap = _number("margin_mm", margin_mm), _number("max_shift_mm", max_shift_mm)
    if sv not in (1, -1):
        raise GeometryError(f"clear_shift: `sv` must be 1 or -1, got {sv!r}")
    if not polygons:
        return 0.0
    try:
        nearest = _nearest(polygons, x, y, angle_deg, band_mm)
    except GEOSException as err:
        raise GeometryError(f"clear_shift: GEOS failed on the neighbours: {err}") from err
    if nearest is None:
        return 0.0
    vmin, vmax = nearest[1][V_MIN], nearest[1][V_MAX]
    need = band_mm / 2.0 - vmin if sv == 1 else band_mm / 2.0 + vmax
    need = max(0.0, need)
    if need > cap:
        return 0.0
    return round(min(cap, need + margin), 6)


def _hull_extent(points: Sequence[tuple[float, float]], x: float, y: float, angle_deg: float,
                 lo: float, hi: float) -> tuple[float, float]:
    """``(min u, max u)`` of the part of the points' convex hull in the band
    ``lo <= v <= hi`` of the grasp frame (``(0, 0)`` if none).  That part is the hull of
    the points inside the band and of the points where the hull's edges cross its lines;
    every segment between two points lies in the hull and the edges are among them, so
    the kernel's extents of those segments (each a two-vertex path) bound it."""
    segments = np.array([(p, q) for k, p in enumerate(points) for q in points[k + 1:]], dtype=np.float64)
    coords = np.ascontiguousarray(segments.reshape(-1, 2))
    starts = np.arange(0, len(coords) + 1, 2, dtype=np.int64)
    rows = band_extents(coords, starts, x, y, *_rotation(angle_deg), lo, hi)
    umin, umax = float(rows[:, U_MIN].min()), float(rows[:, U_MAX].max())
    return (umin, umax) if umin <= umax else (0.0, 0.0)


def face_protrusion(
    vertices: Vertices | Shapes, faces: Vertices, x: float, y: float, angle_deg: float, band_mm: float
) -> float:
    """How far (mm, >= 0) the object reaches beyond its grasped faces along the closing
    axis inside the pad band: its extent there past that of the faces' hull (the
    quadrilateral of their four end points ``faces``), on the two sides of ``(x, y)``
    together.  Closing on the band, the pads stop that much wider than on the faces.

    >>> bar = [(-2, -6), (2, -6), (2, 6), (-2, 6)]          # a bar 4 wide, 12 long
    >>> face_protrusion(bar, [(2, -6), (2, 6), (-2, 6), (-2, -6)], 0, 0, 0, 20)
    0.0
    >>> bell = [(-2, -6), (2, -6), (2, 6), (8, 6), (8, 16), (-8, 16), (-8, 6), (-2, 6)]
    >>> face_protrusion(bell, [(2, -6), (2, 6), (-2, 6), (-2, -6)], 0, 0, 0, 20)   # 6 each side
    12.0

    Raises:
        GeometryError: the input is not as the module doc says, or GEOS failed on it.
    """
    poly = _object(vertices, "face_protrusion: the object")
    ends = _points(faces, "face_protrusion: the faces")
    x, y, angle_deg = _number("x", x), _number("y", y), _number("angle_deg", angle_deg)
    band_mm = _band_mm(band_mm)
    lo, hi = -band_mm / 2.0, band_mm / 2.0
    _, bmin, bmax, _, _ = _extents([poly], x, y, angle_deg, lo, hi)[0]
    if bmin > bmax:  # nothing of the object in the band
        return 0.0
    hmin, hmax = _hull_extent(ends, x, y, angle_deg, lo, hi)
    return round(max(0.0, bmax - hmax) + max(0.0, hmin - bmin), 6)


def face_pairs(vertices: Vertices) -> list[tuple[int, int, float, float, float, float, float, float]]:
    """Geometry of every opposed face pair of a CCW n-gon.

    Face ``i`` (1-based) runs from vertex ``i`` to vertex ``i + 1``.  For each pair
    ``i < j`` whose outward normals point apart (angle between the face lines
    below 90 deg, positive separation) returns ``(i, j, angle_deg, overlap_mm,
    separation_mm, grasp_x_mm, grasp_y_mm, grasp_angle_deg)``: the angle between
    the faces (0 = parallel), the overlap of their projections along the faces,
    their distance along the closing axis, the grasp point (midway between the
    faces, centred on the overlap) and the closing-axis direction in (-90, 90].

    >>> face_pairs([(0, 0), (40, 0), (40, 20), (0, 20)])[0][:5]
    (1, 3, 0.0, 40.0, 20.0)
    >>> [p[:3] for p in face_pairs([(0, 0), (10, 0), (0, 10)])]  # legs at 90 deg: no pair
    [(1, 2, 45.0), (2, 3, 45.0)]

    Raises:
        GeometryError: the input is not as the module doc says (clockwise, a zero-length
            face, not a simple polygon).
    """
    poly = _polygon(vertices, "face_pairs: the object")
    if not poly.exterior.is_ccw:
        raise GeometryError("face_pairs: the object's vertices are clockwise (CCW expected)")
    pts = [(float(px), float(py)) for px, py in vertices]
    n = len(pts)
    for k in range(n):
        if pts[k] == pts[(k + 1) % n]:
            raise GeometryError(f"face_pairs: the object's face {k + 1} has zero length at {pts[k]}")
    return _face_pair_rows(np.asarray(pts, dtype=np.float64))


def _face_pair_rows(p: npt.NDArray[np.float64]) -> list[tuple[int, int, float, float, float, float, float, float]]:
    """face_pairs' rows for the CCW vertices ``p`` (n, 2), from the compiled kernel."""
    ij, rows = face_pair_rows(p)
    # np.round scales, rounds half to even and divides back, as round(v, 6) does but for a
    # product within a rounding error of a half (none in 30,000 pieces' n-gons)
    return [(fi + 1, fj + 1, *r) for (fi, fj), r in zip(ij.tolist(), np.round(rows, 6).tolist(), strict=True)]


def polygon_problem(vertices: Vertices) -> str:
    """``"ok"`` for a simple CCW polygon of positive area, else the problem.

    >>> polygon_problem([(0, 0), (10, 0), (0, 10)])
    'ok'
    >>> polygon_problem([(0, 0), (0, 10), (10, 0)])
    'clockwise'
    >>> polygon_problem([(0, 0), (10, 10), (10, 0), (0, 10)])
    'self-intersecting'
    >>> polygon_problem([(0, 0), (1, 1)])
    'a polygon needs 3 or more vertices, got 2'
    """
    try:
        poly, invalid = _validated(tuple(_points(vertices, "polygon_problem")))
    except GeometryError as err:
        return str(err).removeprefix("polygon_problem: ")
    if invalid:
        return "self-intersecting"
    if poly.area <= 0.0:
        return "zero area"
    if not poly.exterior.is_ccw:
        return "clockwise"
    _know(_key(vertices), poly)  # a scene's polygons are checked here first, then framed
    return "ok"
