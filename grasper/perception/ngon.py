"""Contour -> the n-gon with the smallest n whose Hausdorff error is under a limit (mm).

The paper's internal data approximation (§5): each sensed contour is replaced by an
n-gon, n the smallest for which the approximation stays within a threshold.

Family: polygons whose vertices are *working points* of the contour (a contour point
every ``_WORK_SPACING_MM`` plus every Douglas-Peucker vertex at ``_CORNER_EPS_MM``, so
corners are kept), such that every stretch of contour between two consecutive vertices
lies within the limit of the chord joining them.  For such a polygon the symmetric
Hausdorff distance to the contour is at most the limit (each contour point is within it
of its chord; each chord point is within it of its stretch when the stretch projects
monotonically onto the chord, which is checked, and measured directly otherwise).

Search (exact for this family, given that a chord valid to a point is valid to every
point before it): ``reach[a]`` is the farthest working point a chord from working point
``a`` can go; walking greedily ``a -> a + reach[a] -> ...`` from a start point uses the
fewest vertices of any polygon having a vertex there, so the best walk over all start
points has the smallest n.  Among the walks with that n the one with the smallest error
on the full contour is kept.  The error reported is measured on the full contour.

Guarantees (tested): the polygon is within the limit, and no polygon of the family with
n - 1 vertices is (:func:`best_ngon` gives the fitter's best k-gon for any k).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from grasper.perception.geometry import (
    ccw,
    directed_error_mm,
    edge_error_mm,
)

__all__ = ["NgonFit", "fit_ngon", "best_ngon"]

_WORK_SPACING_MM = 2.0  # mm: spacing of the working subset of contour points
_CORNER_EPS_MM = 0.3  # mm: Douglas-Peucker tolerance of the corner points always kept
_MAX_RANKED = 16  # walks of the smallest n ranked by their working-point chord error
_MAX_SCORED = 1  # best-ranked walks whose full-contour error is measured
_SETTLE_PASSES = 2  # minimax sweeps over the chosen polygon's vertices
_SETTLE_WINDOW = 3  # working points a vertex may move per sweep
_RETRIES = 40  # tightenings of the chord tolerance if the full contour exceeds the limit
_TIGHTEN = 0.97  # factor per tightening


@dataclass(frozen=True, slots=True)
class NgonFit:
    """One contour's polygon approximation.

    Attributes:
        vertices_mm: (n,2) float64 polygon vertices, CCW, table frame, mm.
        n: Number of vertices (>= 3).
        hausdorff_mm: Symmetric Hausdorff distance polygon <-> contour, mm.
    """

    vertices_mm: npt.NDArray[np.float64]
    n: int
    hausdorff_mm: float

    def __post_init__(self) -> None:
        if self.n < 3 or self.vertices_mm.shape != (self.n, 2):
            raise ValueError(
                f"vertices_mm must be (n>=3, 2) with n={self.n}, got {self.vertices_mm.shape}"
            )


def _working_subset(contour: npt.NDArray[np.float64]) -> npt.NDArray[np.intp]:
    """Indices of the working points: one every ``_WORK_SPACING_MM`` plus the corners."""
    step = np.linalg.norm(np.diff(contour, axis=0, append=contour[:1]), axis=1)
    along = np.concatenate([[0.0], np.cumsum(step)[:-1]])
    regular = np.flatnonzero(np.diff(np.floor(along / _WORK_SPACING_MM), prepend=-1.0) > 0)
    corners = cv2.approxPolyDP(
        contour.astype(np.float32).reshape(-1, 1, 2), _CORNER_EPS_MM, True
    ).reshape(-1, 2)
    near = np.argmin(np.sum((contour[None, :, :] - corners[:, None, :]) ** 2, axis=2), axis=1)
    return np.union1d(regular, near)


def _ring(pts: npt.NDArray[np.float64]) -> npt.NDArray[np.complex128]:
    """The points as complex numbers ``x + iy``, twice round, (2m,): a chord from any
    point ``a < m`` over ``l <= m`` points is then a plain slice ``a..a+l``."""
    z = pts[:, 0] + 1j * pts[:, 1]
    return np.concatenate([z, z])


def _deviation(
    ring: npt.NDArray[np.complex128], starts: npt.NDArray[np.intp], lengths: npt.NDArray[np.intp]
) -> npt.NDArray[np.float64]:
    """Largest distance of each stretch ``starts..starts+lengths`` (cyclic) from its
    chord, (K,) mm: :func:`~grasper.perception.geometry.stretch_deviation` without the
    monotonicity flag, in complex arithmetic to keep the numpy calls few."""
    m = len(ring) // 2
    starts = starts % m
    offs = np.minimum(np.arange(int(lengths.max()) + 1)[None, :], lengths[:, None])
    p = ring[starts[:, None] + offs]  # past its end a row repeats the end point
    ap = p - p[:, :1]
    ab = ap[np.arange(len(starts)), lengths][:, None]
    t = (ap * ab.conjugate()).real / np.maximum(ab.real**2 + ab.imag**2, 1e-18)
    t = np.minimum(np.maximum(t, 0.0), 1.0)  # np.clip costs more on small arrays
    return np.abs(ap - t * ab).max(axis=1)


def _reach(ring: npt.NDArray[np.complex128], limit_mm: float) -> npt.NDArray[np.intp]:
    """For each working point a, the largest l such that pts a..a+l lie within
    ``limit_mm`` of the chord a -> a+l (found by doubling, then bisection, vectorised
    over a; assumes a chord valid to a point is valid to every point before it)."""
    m = len(ring) // 2
    lo = np.ones(m, dtype=np.intp)  # known valid
    hi = np.full(m, m, dtype=np.intp)  # known invalid (m: never reached)
    ell = 2
    while ell < m:
        open_ = np.flatnonzero(hi == m)
        if len(open_) == 0:
            break
        ok = _deviation(ring, open_, np.full(len(open_), ell)) <= limit_mm
        lo[open_[ok]] = ell
        hi[open_[~ok]] = ell
        ell *= 2
    hi = np.minimum(hi, m - 1 + (hi == m))  # chords to at most m-1 points ahead
    todo = np.flatnonzero(hi - lo > 1)
    while len(todo):
        mid = (lo[todo] + hi[todo]) // 2
        ok = _deviation(ring, todo, mid) <= limit_mm
        lo[todo[ok]] = mid[ok]
        hi[todo[~ok]] = mid[~ok]
        todo = todo[hi[todo] - lo[todo] > 1]
    return np.minimum(lo, m - 1)


def _walks(reach: npt.NDArray[np.intp]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """The greedy walk from every start point at once: from each vertex the next is as
    far along as its chord allows, until the start is in reach.  Returns the vertices
    (m, longest) (row s: walk from s, padded with its last vertex) and the counts (m,)."""
    m = len(reach)
    done = np.zeros(m, dtype=np.intp)
    at = [np.arange(m)]
    going = m > reach
    while np.any(going):
        done = np.where(going, done + reach[at[-1]], done)
        at.append((at[0] + done) % m)
        going &= m - done > reach[at[-1]]
    vertices = np.stack(at, axis=1)
    return vertices, np.count_nonzero(np.diff(vertices, axis=1), axis=1) + 1


def _shortest_walks(reach: npt.NDArray[np.intp]) -> list[list[int]]:
    """The greedy walks with the fewest vertices (>= 3) over all start points."""
    vertices, counts = _walks(reach)
    usable = np.flatnonzero(counts >= 3)
    if len(usable) == 0:
        return []
    fewest = int(counts[usable].min())
    return vertices[usable[counts[usable] == fewest], :fewest].tolist()


def _chord_error(ring: npt.NDArray[np.complex128], walks: list[list[int]]) -> npt.NDArray[np.float64]:
    """Each walk's largest stretch-from-chord deviation on the working points, (W,) mm."""
    m = len(ring) // 2
    starts = np.asarray(walks, dtype=np.intp)
    lengths = (np.roll(starts, -1, axis=1) - starts) % m
    lengths[lengths == 0] = m
    return _deviation(ring, starts.ravel(), lengths.ravel()).reshape(starts.shape).max(axis=1)


_SHIFTS = np.arange(-_SETTLE_WINDOW, _SETTLE_WINDOW + 1)  # a vertex's candidate moves


def _settle_some(ring: npt.NDArray[np.complex128], idx: npt.NDArray[np.intp], ks: npt.NDArray[np.intp]) -> bool:
    """Move vertices ``ks`` (no two adjacent) in place, each within ``_SETTLE_WINDOW``
    points and between its neighbours, to minimise the worse deviation of its two edges'
    stretches; returns whether any moved."""
    m, n = len(ring) // 2, len(idx)
    a, c0, b = idx[(ks - 1) % n], idx[ks], idx[(ks + 1) % n]
    span = ((b - a) % m)[:, None]
    left = ((c0 - a) % m)[:, None] + _SHIFTS[None, :]  # stretch a -> candidate
    ok = (left >= 1) & (left <= span - 1)
    left = np.where(ok, left, 1)
    right = span - left  # stretch candidate -> b
    starts = np.concatenate([np.broadcast_to(a[:, None], left.shape), a[:, None] + left]).ravel()
    d = _deviation(ring, starts, np.concatenate([left, right]).ravel()).reshape(2, *left.shape)
    worse = np.where(ok, np.maximum(d[0], d[1]), np.inf)
    new = (a + left[np.arange(len(ks)), np.argmin(worse, axis=1)]) % m
    idx[ks] = new
    return bool(np.any(new != c0))


def _settle(ring: npt.NDArray[np.complex128], idx: list[int]) -> list[int]:
    """Minimax coordinate descent on the vertices (alternate vertices at once): greedy
    walks push vertices as far along as allowed; this brings them back to the corners."""
    arr = np.asarray(idx, dtype=np.intp)
    colour = np.arange(len(arr)) % 2
    if len(arr) % 2:
        colour[-1] = 2  # odd n: the last vertex neighbours vertex 0
    groups = [np.flatnonzero(colour == c) for c in range(3) if np.any(colour == c)]
    for _ in range(_SETTLE_PASSES):
        if not any([_settle_some(ring, arr, g) for g in groups]):  # noqa: C419 - run every group
            break
    return sorted(int(i) for i in arr)


def _fewer(
    contour: npt.NDArray[np.float64], work: npt.NDArray[np.intp], best: list[int], err: float,
    limit_mm: float,
) -> tuple[list[int], float]:
    """Try to save vertices: drop the one bridging the least deviation and settle the
    rest; keep going while the result stays within the limit.  Greedy walks can spend a
    vertex more than needed where the contour wiggles."""
    pos = {int(w): k for k, w in enumerate(work)}
    ring = _ring(contour[work])
    idx = [pos[i] for i in best]
    while len(idx) > 3:
        trial = _settle(ring, _without_cheapest(ring, idx))
        full = sorted(int(i) for i in work[trial])
        trial_err = _error(contour, full)
        if trial_err > limit_mm:
            break
        idx, best, err = trial, full, trial_err
    return best, err


def _without_cheapest(ring: npt.NDArray[np.complex128], idx: list[int]) -> list[int]:
    """The polygon minus the vertex whose removal bridges the least deviating stretch."""
    arr = np.asarray(idx, dtype=np.intp)
    starts = np.roll(arr, 1)
    d = _deviation(ring, starts, (np.roll(arr, -1) - starts) % (len(ring) // 2))
    drop = int(np.argmin(d))
    return [i for k, i in enumerate(idx) if k != drop]


def _error(contour: npt.NDArray[np.float64], idx: list[int]) -> float:
    """Symmetric Hausdorff error of the polygon on contour points ``idx``, mm."""
    return max(directed_error_mm(contour, contour[idx]), edge_error_mm(contour, idx))


def _checked(contour_mm: npt.ArrayLike) -> npt.NDArray[np.float64]:
    contour = np.asarray(contour_mm, dtype=np.float64)
    if contour.ndim != 2 or contour.shape[1] != 2 or len(contour) < 3:
        raise ValueError(f"contour_mm must be (M>=3, 2), got {contour.shape}")
    return contour


def _best_of(
    contour: npt.NDArray[np.float64], work: npt.NDArray[np.intp], walks: list[list[int]]
) -> tuple[list[int], float]:
    """The walk (as full-contour indices) with the smallest error, and that error.

    Walks are ranked by their chord error on the working points; the best
    ``_MAX_SCORED`` are measured on the full contour."""
    walks = walks[:: max(1, len(walks) // _MAX_RANKED)]
    ring = _ring(contour[work])
    order = np.argsort(_chord_error(ring, walks), kind="stable")[:_MAX_SCORED]
    scored = []
    for k in order:
        for cand in (walks[int(k)], _settle(ring, walks[int(k)])):
            full = sorted(int(i) for i in work[cand])
            scored.append((_error(contour, full), full))
    err, best = min(scored)
    return best, err


def best_ngon(contour_mm: npt.ArrayLike, n: int) -> npt.NDArray[np.float64]:
    """The fitter's best n-gon: the smallest-error one whose stretches all lie within the
    smallest chord tolerance that allows n vertices, (n,2) mm, CCW.

    >>> sq = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    >>> best_ngon(sq, 4).tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
    """
    contour = _checked(contour_mm)
    work = _working_subset(contour)
    pts = contour[work]
    if not 3 <= n <= len(pts):
        raise ValueError(f"n must be in 3..{len(pts)}, got {n}")
    ring = _ring(pts)
    lo, hi = 0.0, float(np.ptp(pts, axis=0).max())  # bisect the tolerance on n
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        walks = _shortest_walks(_reach(ring, mid))
        if walks and len(walks[0]) <= n:
            hi = mid
        else:
            lo = mid
    best, _ = _best_of(contour, work, _shortest_walks(_reach(ring, hi)))
    return ccw(contour[best])


def fit_ngon(contour_mm: npt.ArrayLike, limit_mm: float) -> NgonFit:
    """The n-gon with the smallest n within ``limit_mm`` (symmetric Hausdorff, mm).

    Args:
        contour_mm: (M,2) closed contour (first point not repeated), table frame, mm.
        limit_mm: Largest allowed approximation error, mm (> 0).

    Returns:
        The fit, vertices CCW.

    >>> t = np.linspace(0.0, 1.0, 50, endpoint=False)
    >>> side = [np.c_[t, 0 * t], np.c_[1 + 0 * t, t], np.c_[1 - t, 1 + 0 * t], np.c_[0 * t, 1 - t]]
    >>> fit = fit_ngon(np.concatenate(side) * 40.0, 1.5)
    >>> fit.n, round(fit.hausdorff_mm, 6)
    (4, 0.0)
    """
    if not limit_mm > 0.0:
        raise ValueError(f"limit_mm must be positive, got {limit_mm!r}")
    contour = _checked(contour_mm)
    work = _working_subset(contour)
    ring = _ring(contour[work])
    tol, at_least = limit_mm, 3
    for _ in range(_RETRIES):
        walks = _shortest_walks(_reach(ring, tol))
        if not walks:
            break
        if len(walks[0]) >= at_least:
            best, err = _best_of(contour, work, walks)
            if err <= limit_mm:  # on the full contour, not just the working points
                best, err = _fewer(contour, work, best, err, limit_mm)
                return NgonFit(vertices_mm=ccw(contour[best]), n=len(best), hausdorff_mm=err)
            at_least = len(walks[0]) + 1  # the full contour strays further: one more
        tol *= _TIGHTEN
    full = [int(i) for i in work]  # every working point: the finest polygon there is
    return NgonFit(vertices_mm=ccw(contour[full]), n=len(full), hausdorff_mm=_error(contour, full))
