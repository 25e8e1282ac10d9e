"""Laminar puzzle pieces: outlines, validation, scaling and convex decomposition.

A piece is a prism: a simple polygon outline (mm, piece frame centred on the area
centroid, counter-clockwise) extruded to ``PIECE_THICKNESS_MM``, of wood density.
MuJoCo collides a mesh as its convex hull, so a non-convex outline is split into convex
parts (constrained Delaunay triangles merged greedily while the union stays convex);
each part becomes one mesh geom of the piece's body (physics.md section 5).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from grasper.sim.errors import PieceRejectedError
from grasper.workcell import GRIPPER_MAX_OPENING_MM, PIECE_THICKNESS_MM

__all__ = [
    "PieceShape",
    "WOOD_DENSITY_KG_M3",
    "MIN_SIZE_MM",
    "MAX_SIZE_MM",
    "make_piece",
    "scale_to_size",
    "min_width_mm",
    "convex_parts",
]

WOOD_DENSITY_KG_M3 = 700.0  # beech/birch plywood
MIN_SIZE_MM = 25.0  # smallest longest-side of a library piece
MAX_SIZE_MM = 85.0  # largest longest-side of a library piece
_SIMPLIFY_MM = 0.05  # vertex clean-up tolerance
_MAX_VERTICES = 64  # outlines are resampled down to at most this many vertices
_RESAMPLE_FAITHFUL_MM = 1.5  # mm: even resampling is kept if it stays this close to the outline
_SIMPLIFIED_MAX_MM = 2.0  # mm: largest simplification tolerance of an intricate outline


@dataclass(frozen=True, slots=True)
class PieceShape:
    """One piece: outline in mm (piece frame, centroid at the origin, CCW)."""

    name: str
    outline_mm: tuple[tuple[float, float], ...]
    thickness_mm: float = PIECE_THICKNESS_MM

    def __post_init__(self) -> None:
        if len(self.outline_mm) < 3:
            raise PieceRejectedError(f"piece {self.name!r}: outline needs >= 3 vertices")
        if self.thickness_mm <= 0:
            raise PieceRejectedError(f"piece {self.name!r}: thickness must be > 0")

    @property
    def polygon(self) -> Polygon:
        return Polygon(self.outline_mm)

    def outline_array(self) -> npt.NDArray[np.float64]:
        """(N, 2) float64 outline in mm, piece frame."""
        return np.asarray(self.outline_mm, dtype=np.float64)

    @property
    def size_mm(self) -> float:
        """Longest side of the minimum rotated bounding rectangle."""
        return _longest_side_mm(self.polygon)

    @property
    def is_convex(self) -> bool:
        p = self.polygon
        return bool(abs(p.convex_hull.area - p.area) <= 1e-6 * p.area)

    @property
    def mass_kg(self) -> float:
        return self.polygon.area * 1e-6 * self.thickness_mm * 1e-3 * WOOD_DENSITY_KG_M3


def _longest_side_mm(poly: Polygon) -> float:
    rect = poly.minimum_rotated_rectangle
    xy = np.asarray(rect.exterior.coords)[:4]
    sides = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
    return float(sides.max())


def min_width_mm(poly: Polygon) -> float:
    """Smallest caliper width of `poly` over all directions (mm).

    >>> round(min_width_mm(Polygon([(0, 0), (40, 0), (40, 30), (0, 30)])), 6)
    30.0
    """
    hull = np.asarray(poly.convex_hull.exterior.coords)[:-1]
    best = math.inf
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        edge = b - a
        n = np.array([-edge[1], edge[0]]) / max(float(np.hypot(*edge)), 1e-12)
        proj = hull @ n
        best = min(best, float(proj.max() - proj.min()))
    return best


def _clean(name: str, xy: npt.ArrayLike) -> Polygon:
    pts = np.asarray(xy, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
        raise PieceRejectedError(f"piece {name!r}: outline must be an (N>=3, 2) array")
    poly = Polygon(pts)
    if not poly.is_valid:
        poly = shapely.make_valid(poly)
        if poly.geom_type != "Polygon":
            parts = [g for g in getattr(poly, "geoms", []) if g.geom_type == "Polygon"]
            if not parts:
                raise PieceRejectedError(f"piece {name!r}: outline is not a simple polygon")
            poly = max(parts, key=lambda g: g.area)
    poly = Polygon(poly.exterior).simplify(_SIMPLIFY_MM, preserve_topology=True)
    if poly.area <= 1e-9:
        raise PieceRejectedError(f"piece {name!r}: outline has no area")
    return orient(poly, sign=1.0)


def make_piece(name: str, outline_mm: npt.ArrayLike) -> PieceShape:
    """A validated piece from an outline in mm (any frame, any orientation).

    Raises:
        PieceRejectedError: the outline is degenerate, or the piece is wider than the
            gripper opens along every direction.
    """
    poly = _clean(name, outline_mm)
    width = min_width_mm(poly)
    if width >= GRIPPER_MAX_OPENING_MM:
        raise PieceRejectedError(
            f"piece {name!r} does not fit the {GRIPPER_MAX_OPENING_MM:.0f} mm gripper along any "
            f"direction (narrowest width {width:.1f} mm)"
        )
    xy = np.asarray(poly.exterior.coords)[:-1]
    if len(xy) > _MAX_VERTICES:
        xy = _fewer_vertices(name, poly, _MAX_VERTICES)
    c = Polygon(xy).centroid
    xy = xy - [c.x, c.y]
    return PieceShape(name, tuple((float(x), float(y)) for x, y in xy))


def _fewer_vertices(name: str, poly: Polygon, n: int) -> npt.NDArray[np.float64]:
    """The outline of `poly` with at most `n` vertices, valid and faithful, (K, 2) mm.

    Evenly spaced resampling is kept when it stays a valid polygon within
    ``_RESAMPLE_FAITHFUL_MM`` of the outline (every built-in training and held-out
    piece: worst 1.3 mm).  Intricate outlines (thin limbs, narrow slots, spirals) are
    cut up by it, so they are simplified instead, topology preserved, with the smallest
    Douglas-Peucker tolerance that leaves at most `n` vertices.

    Raises:
        PieceRejectedError: no valid outline of `n` vertices lies within
            ``_SIMPLIFIED_MAX_MM`` of this one.
    """
    xy = np.asarray(poly.exterior.coords)[:-1]
    even = _resample(xy, n)
    ring = Polygon(even)
    if ring.is_valid and ring.exterior.hausdorff_distance(poly.exterior) <= _RESAMPLE_FAITHFUL_MM:
        return even
    lo, hi = 0.0, _SIMPLIFIED_MAX_MM
    best = poly.simplify(hi, preserve_topology=True)
    if len(best.exterior.coords) - 1 > n or not best.is_valid:
        raise PieceRejectedError(
            f"piece {name!r}: outline too intricate for {n} vertices within {_SIMPLIFIED_MAX_MM} mm"
        )
    for _ in range(20):  # bisection on the tolerance, to ~2 um
        mid = (lo + hi) / 2
        cand = poly.simplify(mid, preserve_topology=True)
        if len(cand.exterior.coords) - 1 <= n and cand.is_valid:
            best, hi = cand, mid
        else:
            lo = mid
    return np.asarray(orient(best, 1.0).exterior.coords)[:-1]


def _resample(xy: npt.NDArray[np.float64], n: int) -> npt.NDArray[np.float64]:
    """`n` points evenly spaced along the closed polyline `xy`."""
    closed = np.vstack([xy, xy[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    t = np.linspace(0.0, s[-1], n, endpoint=False)
    return np.c_[np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])]


def scale_to_size(name: str, outline: npt.ArrayLike, size_mm: float) -> PieceShape:
    """`outline` (any units) scaled so its longest side is `size_mm`, as a validated piece."""
    if not size_mm > 0:
        raise ValueError(f"`size_mm` must be > 0, got {size_mm}")
    pts = np.asarray(outline, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
        raise PieceRejectedError(f"piece {name!r}: outline must be an (N>=3, 2) array")
    raw = Polygon(pts)
    if raw.area <= 0 or not np.isfinite(pts).all():
        raise PieceRejectedError(f"piece {name!r}: outline has no area")
    return make_piece(name, pts * (size_mm / _longest_side_mm(raw)))


def convex_parts(piece: PieceShape) -> list[npt.NDArray[np.float64]]:
    """Convex polygons (each (K, 2) mm, CCW) whose union is the piece outline."""
    poly = piece.polygon
    if piece.is_convex:
        return [np.asarray(poly.exterior.coords)[:-1]]
    tris = [t for t in shapely.constrained_delaunay_triangles(poly).geoms if t.area > 1e-9]
    return [np.asarray(orient(p, 1.0).exterior.coords)[:-1] for p in _merge_convex(tris)]


def _merge_convex(parts: Sequence[Polygon]) -> list[Polygon]:
    """Greedy Hertel-Mehlhorn-style merge of adjacent parts while the union stays convex."""
    pool = list(parts)
    i = 0
    while i < len(pool):
        j = i + 1
        while j < len(pool):
            a, b = pool[i], pool[j]
            if a.intersection(b).length > 1e-6:  # they share an edge
                u = shapely.union(a, b).simplify(1e-6)
                if u.geom_type == "Polygon" and u.convex_hull.area - u.area <= 1e-6 * u.area:
                    pool[i] = u
                    del pool[j]
                    j = i + 1
                    continue
            j += 1
        i += 1
    return pool
