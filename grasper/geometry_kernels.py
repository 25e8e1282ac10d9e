"""Compiled kernels (numba) of :mod:`grasper.geometry`'s foreign predicates.

A plan asks the geometry many small questions about one scene: for each grasp frame,
how far each polygon reaches along the closing axis inside the pad band; for each
object, the geometry of every face pair.  Asked of shapely or numpy, each question costs
tens to hundreds of microseconds in object creation and per-call overhead; these
kernels answer it in one pass over the vertex arrays.

**The pad band** (:func:`band_extents`, :func:`band_moment`).  Grasp frame: as in
:mod:`grasper.geometry` (``u`` along the closing axis, ``v`` along the faces).  A vertex
is moved into it with the arithmetic of ``geometry._to_grasp_frame`` (shapely's own
affine), operation for operation, so the moved vertices are bit for bit those shapely
would give.  The part of a polygon inside the band ``lo <= v <= hi`` is bounded by the
polygon's vertices inside the band and the points where its edges cross the band's two
lines, so its extent along ``u`` is theirs: the part itself is never built.  A polygon
is connected, so its part has area exactly when its ``v`` range overlaps the open band
(one that only touches the band's edge has no part, as with GEOS's rectangle clip).

**Face pairs** (:func:`face_pair_rows`): the arithmetic of the pair-at-a-time form,
operation for operation (numpy's ``minimum``, ``maximum`` and ``clip`` semantics, the C
library's ``hypot``, ``acos`` and ``atan2``), so the rows are equal, not merely close.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit

__all__ = ["band_extents", "band_moment", "face_pair_rows", "HIT", "U_MIN", "U_MAX", "V_MIN", "V_MAX"]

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


@njit(cache=True)
def _min(a: float, b: float) -> float:
    """numpy's ``minimum``: the first if not greater (or NaN)."""
    return a if (a <= b or a != a) else b


@njit(cache=True)
def _max(a: float, b: float) -> float:
    """numpy's ``maximum``: the first if not smaller (or NaN)."""
    return a if (a >= b or a != a) else b


_DEG = 180.0 / math.pi  # numpy's and Python's degrees: x * (180 / pi)


@njit(cache=True, error_model="numpy")
def face_pair_rows(p: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]:
    """``(ij, rows)``: for the CCW vertices ``p`` (n, 2), the face pairs ``i < j``
    (0-based, in ``triu`` order) whose faces are opposed (angle below 90 deg, positive
    separation), and for each ``(angle, overlap, separation, grasp x, grasp y, grasp
    angle)`` unrounded, as ``geometry.face_pairs`` documents them.  Face ``i`` runs from
    vertex ``i`` to vertex ``i + 1``."""
    n = len(p)
    nrm = np.empty((n, 2))
    for k in range(n):
        a, b = p[k], p[(k + 1) % n]
        dx, dy = b[1] - a[1], a[0] - b[0]
        h = math.hypot(dx, dy)
        nrm[k, 0], nrm[k, 1] = dx / h, dy / h  # outward unit normal
    ij = np.empty((n * (n - 1) // 2, 2), dtype=np.int64)
    rows = np.empty((n * (n - 1) // 2, 6))
    m = 0
    for i in range(n):
        ai, bi = p[i], p[(i + 1) % n]
        for j in range(i + 1, n):
            aj, bj = p[j], p[(j + 1) % n]
            dot = -(nrm[i, 0] * nrm[j, 0] + nrm[i, 1] * nrm[j, 1])
            angle = math.acos(_min(_max(dot, -1.0), 1.0)) * _DEG
            wx, wy = nrm[j, 0] - nrm[i, 0], nrm[j, 1] - nrm[i, 1]
            wn = math.hypot(wx, wy)
            ux, uy = wx / wn, wy / wn  # antiparallel normals only: angle >= 90, dropped
            vx, vy = -uy, ux
            si = ((ai[0] * ux + ai[1] * uy) + (bi[0] * ux + bi[1] * uy)) / 2.0
            sj = ((aj[0] * ux + aj[1] * uy) + (bj[0] * ux + bj[1] * uy)) / 2.0
            sep = sj - si
            if not (angle < 90.0 and sep > 0.0):
                continue
            pai, pbi = ai[0] * vx + ai[1] * vy, bi[0] * vx + bi[1] * vy
            paj, pbj = aj[0] * vx + aj[1] * vy, bj[0] * vx + bj[1] * vy
            lo = _max(_min(pai, pbi), _min(paj, pbj))
            hi = _min(_max(pai, pbi), _max(paj, pbj))
            overlap = _max(0.0, hi - lo)
            uc, vc = (si + sj) / 2.0, (lo + hi) / 2.0
            gangle = math.atan2(uy, ux) * _DEG
            if gangle <= -90.0:
                gangle += 180.0
            elif gangle > 90.0:
                gangle -= 180.0
            ij[m, 0], ij[m, 1] = i, j
            rows[m, 0], rows[m, 1], rows[m, 2] = angle, overlap, sep
            rows[m, 3], rows[m, 4], rows[m, 5] = uc * ux + vc * vx, uc * uy + vc * vy, gangle
            m += 1
    return ij[:m], rows[:m]
