"""Distances between a sensed contour and a polygon (table frame, mm).

All closed boundaries are (M,2) arrays with the first point not repeated.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import shapely
from numba import njit

__all__ = [
    "seg_dist", "arc", "stretch_deviation", "directed_error_mm", "edge_error_mm", "hausdorff_mm", "ccw",
    "signed_area", "shoelace_sums", "pairwise_sum",
]

_SEGMENT_MM = 0.25  # mm: sampling of polygon edges when measuring them against the contour


def seg_dist(p: npt.NDArray[np.floating], a: npt.NDArray[np.floating], b: npt.NDArray[np.floating]) -> npt.NDArray[np.floating]:
    """Distances from points ``p`` (...,2) to segments ``a``-``b`` (broadcast).

    >>> seg_dist(np.array([[0.0, 1.0], [3.0, 0.0]]), np.zeros(2), np.array([2.0, 0.0])).tolist()
    [1.0, 1.0]
    >>> seg_dist(np.array([1.0, 1.0]), np.zeros(2), np.zeros(2)).tolist()  # degenerate segment
    1.4142135623730951
    """
    abx, aby = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    apx, apy = p[..., 0] - a[..., 0], p[..., 1] - a[..., 1]
    denom = np.maximum(abx * abx + aby * aby, 1e-18)
    t = np.clip((apx * abx + apy * aby) / denom, 0.0, 1.0)
    dx, dy = apx - t * abx, apy - t * aby
    return np.sqrt(dx * dx + dy * dy)


def arc(m: int, i: int, j: int) -> npt.NDArray[np.intp]:
    """Indices ``i..j`` inclusive of a closed contour of ``m`` points, going forward.

    >>> arc(5, 3, 1).tolist()
    [3, 4, 0, 1]
    """
    return np.arange(i, i + (j - i) % m + 1) % m


def directed_error_mm(contour: npt.NDArray[np.float64], poly: npt.NDArray[np.float64]) -> float:
    """Largest distance from a contour point to the polygon's boundary, mm.

    >>> sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> directed_error_mm(sq, sq)
    0.0
    >>> directed_error_mm(np.array([[0.5, 0.5]]), sq)
    0.5
    """
    a, b = poly, np.roll(poly, -1, axis=0)
    return float(seg_dist(contour[:, None, :], a[None, :, :], b[None, :, :]).min(axis=1).max())


def stretch_deviation(
    pts: npt.NDArray[np.float64], starts: npt.NDArray[np.intp], lengths: npt.NDArray[np.intp]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """For chords from ``pts[starts]`` to ``pts[starts + lengths]`` (cyclic), the largest
    distance of the stretch between them from the chord, and whether the stretch projects
    monotonically onto it.  Vectorised over chords; (K,) each.

    >>> sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> d, mono = stretch_deviation(sq, np.array([0, 0]), np.array([1, 2]))
    >>> d.round(4).tolist(), mono.tolist()
    ([0.0, 0.7071], [True, True])
    """
    m = len(pts)
    offs = np.arange(int(lengths.max()) + 1)
    valid = offs[None, :] <= lengths[:, None]
    span = (starts[:, None] + np.minimum(offs[None, :], lengths[:, None])) % m
    p = pts[span]
    a = pts[starts][:, None, :]
    b = pts[(starts + lengths) % m][:, None, :]
    d = np.where(valid, seg_dist(p, a, b), 0.0).max(axis=1)
    ab = b - a
    t = np.sum((p - a) * ab, axis=2)
    mono = np.all(np.diff(t, axis=1) >= 0.0, axis=1)
    return d, mono


def edge_error_mm(contour: npt.NDArray[np.float64], idx: list[int]) -> float:
    """Largest distance from a point of a polygon's edges to the contour, mm.

    The polygon's vertices are the contour points ``idx`` (in contour order).  Each edge
    is measured against its own stretch of contour: exact unless another stretch comes
    closer, an upper bound otherwise.  When the stretch projects monotonically onto the
    edge, every edge point has a contour segment crossing its perpendicular, so the
    stretch's largest distance from the edge bounds it; otherwise the edge is sampled
    every ``_SEGMENT_MM``.

    >>> sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> edge_error_mm(sq, [0, 1, 2, 3])
    0.0
    >>> round(edge_error_mm(sq, [0, 1, 2]), 6)  # the hypotenuse passes 0.707 from a corner
    0.707107
    """
    m = len(contour)
    starts = np.asarray(idx, dtype=np.intp)
    lengths = (np.roll(starts, -1) - starts) % m
    lengths[lengths == 0] = m
    d, mono = stretch_deviation(contour, starts, lengths)
    worst = float(d.max())
    for k in np.flatnonzero(~mono):
        a, b = int(starts[k]), int((starts[k] + lengths[k]) % m)
        pts = contour[arc(m, a, b)]
        ab = contour[b] - contour[a]
        s = np.linspace(0.0, 1.0, max(2, int(np.hypot(*ab) / _SEGMENT_MM) + 1))[:, None]
        q = contour[a] + s * ab
        dq = seg_dist(q[:, None, :], pts[None, :-1, :], pts[None, 1:, :]).min(axis=1)
        worst = max(worst, float(dq.max()))
    return worst


def hausdorff_mm(contour: npt.NDArray[np.float64], poly: npt.NDArray[np.float64]) -> float:
    """Symmetric Hausdorff distance between two closed boundaries, mm (shapely reference).

    Both boundaries are segmentised to ``_SEGMENT_MM`` first, so the result is within
    about that of the continuous Hausdorff distance.

    >>> sq = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    >>> round(hausdorff_mm(sq, sq + [0.5, 0.0]), 6)
    0.5
    """
    ring_a = shapely.segmentize(shapely.LinearRing(contour), _SEGMENT_MM)
    ring_b = shapely.segmentize(shapely.LinearRing(poly), _SEGMENT_MM)
    return float(shapely.hausdorff_distance(ring_a, ring_b))


def ccw(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The closed boundary in counter-clockwise order (seen from above, y up).

    >>> ccw(np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])).tolist()
    [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]
    """
    return points if signed_area(points) > 0.0 else points[::-1].copy()


def signed_area(points: npt.NDArray[np.float64]) -> float:
    """Shoelace area of a closed boundary, positive if CCW, mm^2: the number
    ``0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)`` gives, in one compiled call
    for float64 points (:func:`shoelace_sums`).

    >>> signed_area(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]]))
    1.0
    """
    if points.dtype != np.float64:  # e.g. integer points: numpy's own arithmetic
        x, y = points[:, 0], points[:, 1]
        return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return 0.5 * shoelace_sums(points)[0]


@njit(cache=True)
def _block_sum(a: npt.NDArray[np.float64], lo: int, n: int) -> float:
    """numpy's sum of ``a[lo:lo + n]`` for n <= 128: eight partial sums, then the rest."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        r0, r1, r2, r3 = r0 + a[lo + i], r1 + a[lo + i + 1], r2 + a[lo + i + 2], r3 + a[lo + i + 3]
        r4, r5, r6, r7 = r4 + a[lo + i + 4], r5 + a[lo + i + 5], r6 + a[lo + i + 6], r7 + a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def pairwise_sum(a: npt.NDArray[np.float64]) -> float:
    """``np.sum(a)`` of a 1-D float64 array, bit for bit: numpy's pairwise summation
    (blocks of up to 128 summed by :func:`_block_sum`; above that, the sum of the two
    halves, the first a multiple of 8 long), walked with a stack (numba's on-disk cache
    does not take recursive functions)."""
    los, ns, stage = np.empty(64, np.intp), np.empty(64, np.intp), np.empty(64, np.intp)
    partial = np.empty(64)
    los[0], ns[0], stage[0], top, done = 0, len(a), 0, 0, 0
    while top >= 0:
        lo, n = los[top], ns[top]
        if n <= 128:
            partial[done] = _block_sum(a, lo, n)
            done += 1
            top -= 1
            continue
        half = n // 2
        half -= half % 8
        if stage[top] < 2:  # push the first half, then the second
            first = stage[top] == 0
            stage[top] += 1
            top += 1
            los[top], ns[top], stage[top] = (lo, half, 0) if first else (lo + half, n - half, 0)
            continue
        done -= 1  # both halves summed: combine them
        partial[done - 1] = partial[done - 1] + partial[done]
        top -= 1
    return partial[0]


@njit(cache=True)
def shoelace_sums(points: npt.NDArray[np.float64]) -> tuple[float, float, float]:
    """With ``xn, yn = np.roll(x, -1), np.roll(y, -1)`` and ``cross = x * yn - xn * y``:
    ``np.sum(cross)``, ``np.sum((x + xn) * cross)`` and ``np.sum((y + yn) * cross)``,
    the numbers numpy gives (twice the signed area, and six times it times the centroid)."""
    m = len(points)
    cross, wx, wy = np.empty(m), np.empty(m), np.empty(m)
    for i in range(m):
        j = i + 1 if i + 1 < m else 0
        c = points[i, 0] * points[j, 1] - points[j, 0] * points[i, 1]
        cross[i] = c
        wx[i] = (points[i, 0] + points[j, 0]) * c
        wy[i] = (points[i, 1] + points[j, 1]) * c
    return pairwise_sum(cross), pairwise_sum(wx), pairwise_sum(wy)
