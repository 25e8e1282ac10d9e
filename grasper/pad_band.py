"""What the pad band of a grasp frame holds of each polygon: a compiled kernel (numba).

The foreign predicates of :mod:`grasper.geometry` ask, for many grasp frames of one
scene, how far each polygon reaches along the closing axis inside the pad band.  Asked
of shapely, each question moves every polygon into the grasp frame and clips it, which
costs tens of microseconds in object creation alone; :func:`band_extents` answers it
in one pass over the vertex arrays.

Grasp frame: as in :mod:`grasper.geometry` (``u`` along the closing axis, ``v`` along
the faces).  A vertex is moved into it with the arithmetic of
``geometry._to_grasp_frame`` (shapely's own affine), operation for operation, so the
moved vertices are bit for bit those shapely would give.

The part of a polygon inside the band ``lo <= v <= hi`` is bounded by the polygon's
vertices inside the band and the points where its edges cross the band's two lines,
so its extent along ``u`` is theirs: the part itself is never built.  A polygon is
connected, so its part has area exactly when its ``v`` range overlaps the open band
(one that only touches the band's edge has no part, as with GEOS's rectangle clip).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numba import njit

__all__ = ["band_extents", "band_moment", "HIT", "U_MIN", "U_MAX", "V_MIN", "V_MAX"]

HIT, U_MIN, U_MAX, V_MIN, V_MAX = range(5)  # the columns of band_extents' rows


@njit(cache=True)
def band_extents(
    coords: npt.NDArray[np.float64], starts: npt.NDArray[np.int64], x: float, y: float,
    cosp: float, sinp: float, lo: float, hi: float,
) -> npt.NDArray[np.float64]:
    """For each polygon, one row: whether its part in the band ``lo <= v <= hi`` has area
    (``HIT``: 1.0 or 0.0), that part's ``U_MIN`` and ``U_MAX`` (``inf`` and ``-inf`` if it
    has none), and the whole polygon's ``V_MIN`` and ``V_MAX``, in the grasp frame.

    Args:
        coords: ``(N, 2)`` table-frame vertices of closed rings (each ring's first vertex
            repeated at its end), one ring after another.
        starts: ``(k + 1,)``: where each ring starts in ``coords``, then ``N``.
        x, y: The grasp point (table frame, mm).
        cosp, sinp: Cosine and sine of minus the frame's angle, as
            ``geometry._to_grasp_frame`` computes them.
        lo, hi: The band's lines, ``lo < hi``.
    """
    k = len(starts) - 1
    out = np.empty((k, 5))
    for i in range(k):
        a, b = starts[i], starts[i + 1]
        umin, umax, vmin, vmax = np.inf, -np.inf, np.inf, -np.inf
        pu, pv = 0.0, 0.0
        for j in range(a, b):
            mx, my = coords[j, 0] - x, coords[j, 1] - y
            u = cosp * mx - sinp * my
            v = sinp * mx + cosp * my
            vmin, vmax = min(vmin, v), max(vmax, v)
            if lo <= v <= hi:
                umin, umax = min(umin, u), max(umax, u)
            if j > a:  # the edge from the previous vertex
                for c in (lo, hi):
                    if (pv - c) * (v - c) < 0.0:
                        uc = pu + (u - pu) * (c - pv) / (v - pv)
                        umin, umax = min(umin, uc), max(umax, uc)
            pu, pv = u, v
        out[i, HIT] = 1.0 if (vmax > lo and vmin < hi) else 0.0
        out[i, U_MIN], out[i, U_MAX], out[i, V_MIN], out[i, V_MAX] = umin, umax, vmin, vmax
    return out


@njit(cache=True)
def _clip_half(us: npt.NDArray[np.float64], vs: npt.NDArray[np.float64], n: int, c: float,
               above: bool) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], int]:
    """Sutherland-Hodgman: the ring ``us[:n], vs[:n]`` (open) clipped to ``v >= c``
    (``above``) or ``v <= c``.  A concave ring may come out with zero-width bridges along
    the line, which add nothing to its area or moments."""
    ou, ov = np.empty(2 * n), np.empty(2 * n)
    m = 0
    for j in range(n):
        i = j - 1 if j else n - 1  # the arrays may be longer than n
        pu, pv, qu, qv = us[i], vs[i], us[j], vs[j]
        p_in = pv >= c if above else pv <= c
        q_in = qv >= c if above else qv <= c
        if p_in != q_in:
            ou[m], ov[m] = pu + (qu - pu) * (c - pv) / (qv - pv), c
            m += 1
        if q_in:
            ou[m], ov[m] = qu, qv
            m += 1
    return ou, ov, m


@njit(cache=True)
def band_moment(
    ring: npt.NDArray[np.float64], x: float, y: float, cosp: float, sinp: float, lo: float, hi: float,
) -> tuple[float, float]:
    """``(2 A, 6 M)``: twice the area and six times the first moment about ``v = 0`` of
    the part of one polygon (its closed ring, table frame) in the band ``lo <= v <= hi``
    of the grasp frame, so that the part's centroid lies at ``v = 6 M / (3 * 2 A)``.
    Arguments as for :func:`band_extents`."""
    n = len(ring) - 1  # the ring without its closing vertex
    us, vs = np.empty(n), np.empty(n)
    for j in range(n):
        mx, my = ring[j, 0] - x, ring[j, 1] - y
        us[j] = cosp * mx - sinp * my
        vs[j] = sinp * mx + cosp * my
    us, vs, n = _clip_half(us, vs, n, lo, True)
    us, vs, n = _clip_half(us, vs, n, hi, False)
    area2, moment6 = 0.0, 0.0
    for j in range(n):
        i = j - 1 if j else n - 1
        cross = us[i] * vs[j] - us[j] * vs[i]
        area2 += cross
        moment6 += (vs[i] + vs[j]) * cross
    return area2, moment6
