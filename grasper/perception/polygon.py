"""Sensed contour -> a *valid simple* n-gon within the limit, or a refusal with the reason.

What the planner's geometry (shapely/GEOS, ``grasper/geometry.py``) needs of every object
polygon perception emits, checked by :func:`ngon_problem`:

* at least 3 vertices, all finite;
* counter-clockwise (positive signed area);
* no duplicate vertices: no two closer than ``MIN_CLEARANCE_MM``;
* no collinear vertices: none within ``COLLINEAR_MM`` of the line through its two
  neighbours (that also catches zero-width spikes, which turn back on their line);
* no self-intersection (a simple ring, GEOS's validity), and no vertex within
  ``MIN_CLEARANCE_MM`` of an edge it is not on (a ring that nearly touches itself
  is one rounding error from an invalid one).

:func:`simple_ngon` gets there from a contour.  The fitter's n-gon (:func:`.ngon.fit_ngon`,
smallest n within the Hausdorff limit) is valid almost always, and is then kept as it is
(with the contour as sensed).  Thin slits and spiral turns closer than about twice the
limit can make its chords cross.  Then, in order, until one is valid:

1. a contour that crosses itself (two edges of the sensed outline swapped in a pinch,
   spiral turns closer than the sensing noise) is made valid (GEOS ``make_valid``); if
   one part holds ``_MAIN_PART`` of its area, that part's outline is the contour (a hole
   it encloses is filled, as perception's outer contours always leave holes), else the
   object is refused;
2. duplicate and collinear vertices are dropped from each candidate below (each moves
   the boundary by less than ``COLLINEAR_MM``; the error is measured again);
3. the fitter's n-gon, then fits at tighter limits (``_TIGHTER`` x the limit): chords
   that hug the contour closer cross less;
4. the contour simplified with topology preserved (GEOS's ``TopologyPreservingSimplifier``
   at ``_SIMPLIFY`` x the limit), which keeps its rings from crossing.

Every candidate's vertices are contour points, and its Hausdorff error is measured on the
contour as the fitter measures it, so the emitted n-gon is within the limit whatever step
produced it; n is then the smallest the *valid* candidates tried reach, not necessarily
the smallest of all valid n-gons.  If none is valid the object is refused, saying what
was wrong with the fitter's n-gon and with the last repair tried.

Cost (2-core machine, complex pieces): a few microseconds a contour for the check on top
of the fit: a compiled check (:func:`plainly_simple`) first, with thresholds twice
``ngon_problem``'s, passes every n-gon that is valid by a wide margin (all the fitted
ones of the piece sets); only the others go through shapely.  A repair, needed by none
of 447 objects in 90 simulated high-clutter scenes of the complex set, costs a few fits
more.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from numba import njit
from shapely.geometry import Polygon

from grasper.perception import chords
from grasper.perception.geometry import ccw, signed_area
from grasper.perception.ngon import NgonFit, fit_ngon

__all__ = [
    "COLLINEAR_MM", "MIN_CLEARANCE_MM", "SimpleNgon", "NgonRefusal", "ngon_problem", "plainly_simple", "simple_ngon",
]

COLLINEAR_MM = 0.01  # mm: a vertex this close to the line through its neighbours is collinear
MIN_CLEARANCE_MM = 0.01  # mm: smallest distance between two vertices, or a vertex and another edge
_TIGHTER = (0.7, 0.5, 0.35)  # re-fit limits, as fractions of the limit
_SIMPLIFY = (1.0, 0.7, 0.5, 0.35, 0.25)  # topology-preserving simplification tolerances, fractions
_MAIN_PART = 0.98  # a repaired contour's largest part must hold this share of the area
_MARGIN = 2.0  # plainly_simple's thresholds, as multiples of ngon_problem's


@dataclass(frozen=True, slots=True)
class SimpleNgon:
    """A valid simple n-gon approximating a contour.

    Attributes:
        vertices_mm: (n,2) float64 vertices, CCW, table frame, mm (contour points).
        contour_mm: (M,2) float64 the contour it approximates, CCW, mm (the sensed one,
            or its repaired outline if that crossed itself).
        hausdorff_mm: Symmetric Hausdorff distance n-gon <-> contour, mm.
        repair: ``""`` if the fitter's n-gon was valid as it came, else what made it so.
    """

    vertices_mm: npt.NDArray[np.float64]
    contour_mm: npt.NDArray[np.float64]
    hausdorff_mm: float
    repair: str = ""

    @property
    def n(self) -> int:
        """Number of vertices."""
        return len(self.vertices_mm)


@dataclass(frozen=True, slots=True)
class NgonRefusal:
    """No valid simple n-gon within the limit could be made; ``reason`` says why."""

    reason: str

    def __post_init__(self) -> None:
        if not self.reason:
            raise ValueError("a refusal needs a reason")


def _at(p: npt.NDArray[np.float64]) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f}) mm"


def ngon_problem(vertices_mm: npt.ArrayLike) -> str | None:
    """The first thing that keeps `vertices_mm` from being a valid simple CCW n-gon, or None.

    >>> ngon_problem([(0, 0), (10, 0), (0, 10)]) is None
    True
    >>> ngon_problem([(0, 0), (0, 10), (10, 0)])
    'clockwise'
    >>> ngon_problem([(0, 0), (5, 0), (10, 0), (0, 10)])
    'collinear vertex 2 at (5.00, 0.00) mm'
    >>> ngon_problem([(0, 0), (10, 0), (10, 0), (0, 10)])
    'duplicate vertices 2 and 3 at (10.00, 0.00) mm'
    >>> ngon_problem([(0, 0), (10, 10), (10, 0), (0, 10)])
    'self-intersection at (5.00, 5.00) mm'
    >>> ngon_problem([(0, 0), (1, float("nan")), (0, 1)])
    'non-finite coordinate'
    """
    v = np.asarray(vertices_mm, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        return f"fewer than 3 vertices (shape {v.shape})"
    if plainly_simple(v, _MARGIN * MIN_CLEARANCE_MM, _MARGIN * COLLINEAR_MM):
        return None  # the common case, clear of every threshold: the checks below would pass
    return _exact_problem(v)


def _exact_problem(v: npt.NDArray[np.float64]) -> str | None:
    """:func:`ngon_problem`'s checks in full (shapely/GEOS for validity and clearance)."""
    if not np.isfinite(v).all():
        return "non-finite coordinate"
    n = len(v)
    gap = np.linalg.norm(v[:, None, :] - v[None, :, :], axis=2)
    np.fill_diagonal(gap, math.inf)
    i, j = np.unravel_index(int(np.argmin(gap)), gap.shape)
    if gap[i, j] < MIN_CLEARANCE_MM:
        i, j = sorted((int(i), int(j)))
        return f"duplicate vertices {i + 1} and {j + 1} at {_at(v[i])}"
    k = np.arange(n)
    prev, nxt = v[k - 1], v[(k + 1) % n]
    base, side = nxt - prev, v - prev
    cross = base[:, 0] * side[:, 1] - base[:, 1] * side[:, 0]
    off = np.abs(cross) / np.hypot(base[:, 0], base[:, 1])  # distance from the neighbours' line
    worst = int(np.argmin(off))
    if off[worst] < COLLINEAR_MM:
        return f"collinear vertex {worst + 1} at {_at(v[worst])}"
    poly = shapely.polygons(v)
    if not shapely.is_valid(poly):
        why = shapely.is_valid_reason(poly)
        kind, _, where = why.partition("[")
        xy = [float(c) for c in where.rstrip("]").split()[:2]] if where else []
        place = f" at {_at(np.asarray(xy))}" if len(xy) == 2 else ""
        return f"{kind.strip().lower()}{place}"
    x, y = v[:, 0], v[:, 1]
    if float(np.dot(x, y[(k + 1) % n]) - np.dot(x[(k + 1) % n], y)) <= 0.0:
        return "clockwise"
    clearance = float(shapely.minimum_clearance(poly))
    if clearance < MIN_CLEARANCE_MM:
        return f"near self-touch ({clearance:.4f} mm apart)"
    return None


@njit(cache=True)
def _seg_gap(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    abx, aby = bx - ax, by - ay
    apx, apy = px - ax, py - ay
    t = min(max((apx * abx + apy * aby) / max(abx * abx + aby * aby, 1e-300), 0.0), 1.0)
    return math.hypot(apx - t * abx, apy - t * aby)


@njit(cache=True)
def _orient(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> tuple[float, float]:
    """Twice the signed area of a, b, c, and a bound on its rounding error's scale."""
    u, w = (bx - ax) * (cy - ay), (by - ay) * (cx - ax)
    return u - w, abs(u) + abs(w)


@njit(cache=True)
def plainly_simple(v: npt.NDArray[np.float64], clearance_mm: float, collinear_mm: float) -> bool:
    """True only if `v` is, by a wide margin, a valid simple CCW n-gon: finite; positive
    area; every vertex more than `collinear_mm` from the line through its neighbours;
    every vertex more than `clearance_mm` from the next one and from every edge it is not
    on; no two edges crossing (each decided only where rounding cannot flip it).  With
    thresholds above ``ngon_problem``'s, True means its checks would all pass (GEOS's
    minimum clearance is the smallest vertex-to-edge distance, and a ring with none small
    and no crossing is simple, hence valid).  False means only: check in full."""
    n = len(v)
    area2, scale = 0.0, 0.0
    for i in range(n):
        j = (i + 1) % n
        if not (np.isfinite(v[i, 0]) and np.isfinite(v[i, 1])):
            return False
        u, w = v[i, 0] * v[j, 1], v[j, 0] * v[i, 1]
        area2 += u - w
        scale += abs(u) + abs(w)
    if not area2 > 1e-9 * scale:
        return False
    for i in range(n):
        p, q = (i - 1) % n, (i + 1) % n
        bx, by = v[q, 0] - v[p, 0], v[q, 1] - v[p, 1]
        sx, sy = v[i, 0] - v[p, 0], v[i, 1] - v[p, 1]
        if not abs(bx * sy - by * sx) > collinear_mm * math.hypot(bx, by):
            return False
        if not math.hypot(v[q, 0] - v[i, 0], v[q, 1] - v[i, 1]) > clearance_mm:
            return False
        for k in range(n):
            k1 = (k + 1) % n
            if k == i or k1 == i:
                continue
            if not _seg_gap(v[i, 0], v[i, 1], v[k, 0], v[k, 1], v[k1, 0], v[k1, 1]) > clearance_mm:
                return False
    for a in range(n):
        a1 = (a + 1) % n
        for b in range(a + 2, n):
            b1 = (b + 1) % n
            if b1 == a:
                continue  # the closing edge and the first share a vertex
            o1, e1 = _orient(v[a, 0], v[a, 1], v[a1, 0], v[a1, 1], v[b, 0], v[b, 1])
            o2, e2 = _orient(v[a, 0], v[a, 1], v[a1, 0], v[a1, 1], v[b1, 0], v[b1, 1])
            o3, e3 = _orient(v[b, 0], v[b, 1], v[b1, 0], v[b1, 1], v[a, 0], v[a, 1])
            o4, e4 = _orient(v[b, 0], v[b, 1], v[b1, 0], v[b1, 1], v[a1, 0], v[a1, 1])
            if (abs(o1) <= 1e-9 * e1 or abs(o2) <= 1e-9 * e2 or abs(o3) <= 1e-9 * e3
                    or abs(o4) <= 1e-9 * e4):
                return False  # a sign rounding could flip: undecided
            if (o1 > 0.0) != (o2 > 0.0) and (o3 > 0.0) != (o4 > 0.0):
                return False  # the two edges cross
    return True


def _contour_problem(contour: npt.NDArray[np.float64]) -> str | None:
    if contour.ndim != 2 or contour.shape[1] != 2 or len(contour) < 3:
        return f"the contour needs 3 or more points, got shape {contour.shape}"
    if not np.isfinite(contour).all():
        return "the contour has a non-finite coordinate"
    return None


def _usable_contour(contour: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], str] | str:
    """The contour if it is a simple ring, else its outline made valid (GEOS
    ``make_valid``, the largest part, which must hold ``_MAIN_PART`` of the area) and a
    note saying so, or why it cannot be one outline."""
    poly = Polygon(contour)
    if poly.is_valid:
        return contour, ""
    fixed = shapely.make_valid(poly)
    parts = sorted((g for g in getattr(fixed, "geoms", [fixed]) if g.geom_type == "Polygon" and g.area > 0.0),
                   key=lambda g: -g.area)
    if not parts:
        return "the contour encloses no area"
    total = sum(g.area for g in parts)
    if parts[0].area < _MAIN_PART * total:
        return f"the contour crosses itself into {len(parts)} parts"
    return ccw(np.asarray(parts[0].exterior.coords)[:-1]), "the contour crossed itself: made valid"


def _indices(contour: npt.NDArray[np.float64], vertices: npt.NDArray[np.float64]) -> npt.NDArray[np.intp]:
    """Positions of `vertices` (contour points, in contour order) on the contour."""
    where = {(float(x), float(y)): k for k, (x, y) in reversed(list(enumerate(contour)))}
    return np.asarray(sorted(where[(float(x), float(y))] for x, y in vertices), dtype=np.intp)


def _without_degenerate(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """`v` with duplicate and collinear vertices dropped, one at a time (>= 3 kept)."""
    while len(v) > 3:
        gap = np.linalg.norm(v - np.roll(v, -1, axis=0), axis=1)
        prev, nxt = np.roll(v, 1, axis=0), np.roll(v, -1, axis=0)
        base = nxt - prev
        cross = np.abs(base[:, 0] * (v - prev)[:, 1] - base[:, 1] * (v - prev)[:, 0])
        off = cross / np.maximum(np.linalg.norm(base, axis=1), 1e-300)
        bad = np.flatnonzero((gap < MIN_CLEARANCE_MM) | (off < COLLINEAR_MM))
        if len(bad) == 0:
            break
        v = np.delete(v, int(bad[0]), axis=0)
    return v


def _candidates(contour: npt.NDArray[np.float64], limit_mm: float,
                fit: NgonFit | None) -> Iterator[tuple[str, npt.NDArray[np.float64]]]:
    """(repair, vertices) in the order they are tried (module doc, steps 3-4); `fit` is
    the fitter's n-gon of this contour if it was made already."""
    yield "", (fit or fit_ngon(contour, limit_mm)).vertices_mm
    for f in _TIGHTER:
        yield f"re-fitted at {f * limit_mm:.2f} mm", fit_ngon(contour, f * limit_mm).vertices_mm
    poly = Polygon(contour)
    for f in _SIMPLIFY:
        s = poly.simplify(f * limit_mm, preserve_topology=True)
        if s.geom_type == "Polygon" and len(s.exterior.coords) >= 4:
            yield f"simplified at {f * limit_mm:.2f} mm", ccw(np.asarray(s.exterior.coords)[:-1])


def simple_ngon(contour_mm: npt.ArrayLike, limit_mm: float) -> SimpleNgon | NgonRefusal:
    """A valid simple n-gon within `limit_mm` of the contour, or the reason there is none.

    Args:
        contour_mm: (M,2) closed contour (first point not repeated), table frame, mm,
            either orientation.
        limit_mm: Largest allowed symmetric Hausdorff error, mm (> 0).

    Returns:
        :class:`SimpleNgon` (vertices CCW, passing :func:`ngon_problem`, error within
        the limit) or :class:`NgonRefusal` with the reason.

    Raises:
        ValueError: `limit_mm` is not finite and positive.

    >>> sq = np.array([[0.0, 0.0], [5.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    >>> fit = simple_ngon(sq, 1.5)
    >>> fit.n, fit.repair
    (4, '')
    >>> simple_ngon([[0, 0], [1, 1], [2, 2]], 1.5).reason
    'the contour encloses no area'
    """
    if not (math.isfinite(limit_mm) and limit_mm > 0.0):
        raise ValueError(f"limit_mm must be finite and positive, got {limit_mm!r}")
    contour = np.asarray(contour_mm, dtype=np.float64)
    why = _contour_problem(contour)
    if why is not None:
        return NgonRefusal(why)
    area = signed_area(contour)
    contour = contour if area >= 0.0 else contour[::-1].copy()
    fit = fit_ngon(contour, limit_mm) if area != 0.0 else None
    if fit is not None and ngon_problem(fit.vertices_mm) is None:  # the common case: as fitted
        return SimpleNgon(fit.vertices_mm, contour, fit.hausdorff_mm)
    kept = np.any(contour != np.roll(contour, 1, axis=0), axis=1)  # repeated points dropped
    if kept.sum() < 3:
        return NgonRefusal("the contour encloses no area")
    usable = _usable_contour(contour[kept] if not kept.all() else contour)
    if isinstance(usable, str):
        return NgonRefusal(usable)
    fit = fit if kept.all() and not usable[1] else None
    contour, note = usable
    problems: list[str] = []
    for repair, vertices in _candidates(contour, limit_mm, fit):
        v = _without_degenerate(vertices)
        problem = ngon_problem(v)
        if problem is None:
            err = float(chords.polygon_error(contour, _indices(contour, v)))
            if err <= limit_mm:
                dropped = len(vertices) - len(v)
                extra = f"{dropped} degenerate vertices dropped" if dropped else ""
                return SimpleNgon(v, contour, err, "; ".join(t for t in (note, repair, extra) if t))
            problem = f"Hausdorff error of {err:.2f} mm"
        problems.append(problem)
    return NgonRefusal(f"no valid simple n-gon within {limit_mm:g} mm (the fitter's: {problems[0]}; "
                       f"after {len(problems) - 1} repairs: {problems[-1]})")
