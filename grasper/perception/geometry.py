"""Distances between a sensed contour and a polygon (table frame, mm).

All closed boundaries are (M,2) arrays with the first point not repeated.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import shapely

__all__ = ["seg_dist", "arc", "stretch_deviation", "directed_error_mm", "edge_error_mm", "hausdorff_mm", "ccw"]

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
    x, y = points[:, 0], points[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return points if area > 0.0 else points[::-1].copy()
