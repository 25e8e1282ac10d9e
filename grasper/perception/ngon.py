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

The loops over chords, walks and vertices run in numba-compiled kernels
(:mod:`.chords`) that compute numpy's numbers bit for bit, so the fit gives the vertices
it gave as numpy code (``tests/perception/test_ngon_reference.py``), in about a tenth of
the time; the search after the working points is one kernel call (``chords.fit``).  The kernels compile once per checkout (numba's on-disk cache in
``__pycache__``); a process then loads them in a fraction of a second.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from grasper.perception import chords
from grasper.perception.geometry import ccw

__all__ = ["NgonFit", "fit_ngon", "best_ngon"]

_WORK_SPACING_MM = 2.0  # mm: spacing of the working subset of contour points
_CORNER_EPS_MM = 0.3  # mm: Douglas-Peucker tolerance of the corner points always kept
_MAX_RANKED = 16  # walks of the smallest n ranked by their working-point chord error
_MAX_SCORED = 1  # best-ranked walks whose full-contour error is measured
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
    corners = cv2.approxPolyDP(
        contour.astype(np.float32).reshape(-1, 1, 2), _CORNER_EPS_MM, True
    ).reshape(-1, 2)
    return chords.working_points(contour, corners, _WORK_SPACING_MM)


def _ring(pts: npt.NDArray[np.float64]) -> npt.NDArray[np.complex128]:
    """The points as complex numbers ``x + iy``, twice round, (2m,): a chord from any
    point ``a < m`` over ``l <= m`` points is then a plain slice ``a..a+l``."""
    return chords.ring(np.ascontiguousarray(pts, dtype=np.float64))


def _checked(contour_mm: npt.ArrayLike) -> npt.NDArray[np.float64]:
    contour = np.asarray(contour_mm, dtype=np.float64)
    if contour.ndim != 2 or contour.shape[1] != 2 or len(contour) < 3:
        raise ValueError(f"contour_mm must be (M>=3, 2), got {contour.shape}")
    return contour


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
        walks = chords.shortest_walks(chords.reach(ring, mid))
        if len(walks) and walks.shape[1] <= n:
            hi = mid
        else:
            lo = mid
    walks = chords.shortest_walks(chords.reach(ring, hi))
    best, _ = chords.best_of(contour, work, ring, walks, _MAX_RANKED, _MAX_SCORED)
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
    best, err = chords.fit(contour, work, _ring(contour[work]), float(limit_mm), _RETRIES, _TIGHTEN,
                           _MAX_RANKED, _MAX_SCORED)
    return NgonFit(vertices_mm=ccw(contour[best]), n=len(best), hausdorff_mm=float(err))
