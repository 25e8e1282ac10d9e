"""Compiled kernels of the n-gon fit (:mod:`.ngon`): chord deviations, reaches, walks, settling.

Each function is the loop form of one numpy step the fitter used to take (the numpy
forms are kept, as references, in ``tests/perception/test_chords.py``), compiled with
numba.  They compute *the same numbers*, bit for bit: numpy's complex arithmetic is
reproduced exactly as its SIMD loops do it on x86 with FMA (the real part of ``a *
conj(b)`` is ``fma(a.re, b.re, a.im * b.im)``, and ``|z|`` is ``max * sqrt(fma(r, r,
1))`` with ``r = min / max`` of ``|re|``, ``|im|``), so every comparison against the
limit and every ``argmin`` goes the same way and the fit keeps its vertices.

A *ring* is the working points as complex numbers ``x + iy``, twice round, (2m,): the
stretch from point ``a < m`` over ``l <= m`` points is then ``ring[a..a+l]``.

:func:`fit` is the fitter's whole search (tolerance retries, ranking the walks, settling,
dropping vertices) in one call, so a contour costs no Python round trips between the
kernels; ``tests/perception/test_ngon_reference.py`` holds it to the recorded vertices.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numba import njit, types
from numba.core.extending import intrinsic

__all__ = [
    "ring",
    "working_points",
    "deviation",
    "reach",
    "walks",
    "chord_error",
    "settle",
    "without_cheapest",
    "polygon_error",
    "shortest_walks",
    "best_of",
    "fewer",
    "fit",
]

_TINY = 1e-18  # floor of a squared chord length (mm^2), as in the numpy form
_SETTLE_PASSES = 2  # minimax sweeps over the chosen polygon's vertices
_SETTLE_WINDOW = 3  # working points a vertex may move per sweep
_SEGMENT_MM = 0.25  # mm: sampling of an edge whose stretch doubles back (geometry.py)


@intrinsic
def _fma(typingctx, a, b, c):  # type: ignore[no-untyped-def]
    """``a * b + c`` rounded once (LLVM's fma), as numpy's SIMD loops compute it."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.fma(*args)

    return sig, codegen


@njit(cache=True)
def _cabs(re: float, im: float) -> float:
    """numpy's ``np.abs`` of a complex number (its SIMD hypot)."""
    re, im = abs(re), abs(im)
    larger, smaller = max(re, im), min(im, re)
    ratio = 0.0 if larger == 0.0 else smaller / larger
    return np.sqrt(_fma(ratio, ratio, 1.0)) * larger


@njit(cache=True)
def working_points(
    contour: npt.NDArray[np.float64], corners: npt.NDArray[np.float32], spacing_mm: float
) -> npt.NDArray[np.intp]:
    """Indices (sorted) of the contour points that start each ``spacing_mm`` of arc
    length, together with the contour point nearest each of ``corners`` (float32
    points, as cv2 returns them)."""
    m = len(contour)
    keep = np.zeros(m, dtype=np.bool_)
    along, prev = 0.0, -1.0
    for k in range(m):
        f = np.floor(along / spacing_mm)
        if f - prev > 0:
            keep[k] = True
        prev = f
        nxt = (k + 1) % m
        dx, dy = contour[nxt, 0] - contour[k, 0], contour[nxt, 1] - contour[k, 1]
        along += np.sqrt(dx * dx + dy * dy)
    for j in range(len(corners)):
        cx, cy = np.float64(corners[j, 0]), np.float64(corners[j, 1])
        best, at = np.inf, 0
        for k in range(m):
            dx, dy = contour[k, 0] - cx, contour[k, 1] - cy
            d = dx * dx + dy * dy
            if d < best:
                best, at = d, k
        keep[at] = True
    return np.flatnonzero(keep)


@njit(cache=True)
def ring(pts: npt.NDArray[np.float64]) -> npt.NDArray[np.complex128]:
    """``np.concatenate([z, z])`` with ``z = pts[:, 0] + 1j * pts[:, 1]``, the same bits
    (signed zeros too): numpy multiplies ``(0 + 1j) * (y + 0j)`` to ``(0y - 0) + (0 + y)j``
    and adds ``x + 0j`` to it."""
    m = len(pts)
    out = np.empty(2 * m, dtype=np.complex128)
    for k in range(m):
        x, y = pts[k, 0], pts[k, 1]
        z = complex(x + (0.0 * y - 0.0), 0.0 + (0.0 * 0.0 + y))
        out[k] = z
        out[k + m] = z
    return out


@njit(cache=True)
def _dev(ring: npt.NDArray[np.complex128], a: int, ell: int) -> float:
    """Largest distance of the stretch ``ring[a..a+ell]`` from its chord, mm."""
    p0 = ring[a]
    abr, abi = ring[a + ell].real - p0.real, ring[a + ell].imag - p0.imag
    den = max(abr * abr + abi * abi, _TINY)
    worst = 0.0
    for o in range(ell + 1):
        apr, api = ring[a + o].real - p0.real, ring[a + o].imag - p0.imag
        t = min(max(_fma(apr, abr, api * abi) / den, 0.0), 1.0)
        d = _cabs(apr - t * abr, api - t * abi)
        if d > worst:
            worst = d
    return worst


@njit(cache=True)
def deviation(
    ring: npt.NDArray[np.complex128], starts: npt.NDArray[np.intp], lengths: npt.NDArray[np.intp]
) -> npt.NDArray[np.float64]:
    """Largest distance of each stretch ``starts..starts+lengths`` (cyclic) from its chord,
    (K,) mm."""
    m = len(ring) // 2
    out = np.empty(len(starts))
    for k in range(len(starts)):
        out[k] = _dev(ring, starts[k] % m, lengths[k])
    return out


@njit(cache=True)
def reach(ring: npt.NDArray[np.complex128], limit_mm: float) -> npt.NDArray[np.intp]:
    """For each working point a, the largest l such that points a..a+l lie within
    ``limit_mm`` of the chord a -> a+l: doubling, then bisection (a chord valid to a
    point is taken to be valid to every point before it)."""
    m = len(ring) // 2
    out = np.empty(m, dtype=np.intp)
    for a in range(m):
        lo, hi, ell = 1, m, 2  # lo known valid, hi known invalid (m: never reached)
        while ell < m and hi == m:
            if _dev(ring, a, ell) <= limit_mm:
                lo = ell
            else:
                hi = ell
            ell *= 2
        if hi != m:
            hi = min(hi, m - 1)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if _dev(ring, a, mid) <= limit_mm:
                lo = mid
            else:
                hi = mid
        out[a] = min(lo, m - 1)
    return out


@njit(cache=True)
def walks(reach_: npt.NDArray[np.intp]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """The greedy walk from every start point: from each vertex the next is as far along
    as its chord allows, until the start is in reach.  Returns the vertices (m, m) (row
    s: the walk from s, its first ``counts[s]`` entries) and the counts (m,)."""
    m = len(reach_)
    vertices = np.zeros((m, m), dtype=np.intp)
    counts = np.empty(m, dtype=np.intp)
    for s in range(m):
        done, at, c = 0, s, 1
        vertices[s, 0] = s
        going = m > reach_[s]
        while going:
            done += reach_[at]
            at = (s + done) % m
            vertices[s, c] = at
            c += 1
            going = m - done > reach_[at]
        counts[s] = c
    return vertices, counts


@njit(cache=True)
def _cycle_lengths(idx: npt.NDArray[np.intp], m: int) -> npt.NDArray[np.intp]:
    n = len(idx)
    out = np.empty(n, dtype=np.intp)
    for k in range(n):
        ell = (idx[(k + 1) % n] - idx[k]) % m
        out[k] = m if ell == 0 else ell
    return out


@njit(cache=True)
def chord_error(ring: npt.NDArray[np.complex128], walks_: npt.NDArray[np.intp]) -> npt.NDArray[np.float64]:
    """Each walk's (row's) largest stretch-from-chord deviation, (W,) mm."""
    m = len(ring) // 2
    out = np.empty(len(walks_))
    for w in range(len(walks_)):
        lengths = _cycle_lengths(walks_[w], m)
        worst = 0.0
        for k in range(len(lengths)):
            d = _dev(ring, walks_[w, k] % m, lengths[k])
            worst = d if k == 0 or d > worst else worst
        out[w] = worst
    return out


@njit(cache=True)
def _settle_group(ring: npt.NDArray[np.complex128], idx: npt.NDArray[np.intp], ks: npt.NDArray[np.intp]) -> bool:
    """Move vertices ``ks`` (no two adjacent), each within ``_SETTLE_WINDOW`` points and
    between its neighbours, to minimise the worse deviation of its two edges' stretches
    (first best on ties); returns whether any moved."""
    m, n = len(ring) // 2, len(idx)
    new = np.empty(len(ks), dtype=np.intp)
    for j in range(len(ks)):
        k = ks[j]
        a, c0, b = idx[(k - 1) % n], idx[k], idx[(k + 1) % n]
        span, base = (b - a) % m, (c0 - a) % m
        best, best_left = np.inf, 1
        for shift in range(-_SETTLE_WINDOW, _SETTLE_WINDOW + 1):
            left = base + shift
            if left < 1 or left > span - 1:
                continue
            worse = max(_dev(ring, a % m, left), _dev(ring, (a + left) % m, span - left))
            if worse < best:
                best, best_left = worse, left
        if best == np.inf:  # no move allowed: numpy's argmin over all-inf took shift 0 as 1
            best_left = 1
        new[j] = (a + best_left) % m
    moved = False
    for j in range(len(ks)):
        moved = moved or new[j] != idx[ks[j]]
        idx[ks[j]] = new[j]
    return moved


@njit(cache=True)
def settle(ring: npt.NDArray[np.complex128], idx: npt.NDArray[np.intp]) -> npt.NDArray[np.intp]:
    """Minimax coordinate descent on the vertices (alternate vertices at once; with odd n
    the last one on its own), at most ``_SETTLE_PASSES`` sweeps; the vertices sorted."""
    arr = idx.copy()
    n = len(arr)
    colour = np.arange(n) % 2
    if n % 2:
        colour[-1] = 2
    for _ in range(_SETTLE_PASSES):
        moved = False
        for c in range(3):
            ks = np.flatnonzero(colour == c)
            if len(ks):
                moved = _settle_group(ring, arr, ks) or moved
        if not moved:
            break
    return np.sort(arr)


@njit(cache=True)
def without_cheapest(ring: npt.NDArray[np.complex128], idx: npt.NDArray[np.intp]) -> npt.NDArray[np.intp]:
    """The polygon minus the vertex whose removal bridges the least deviating stretch."""
    m, n = len(ring) // 2, len(idx)
    drop, best = 0, np.inf
    for k in range(n):
        prev = idx[(k - 1) % n]
        d = _dev(ring, prev % m, (idx[(k + 1) % n] - prev) % m)
        if d < best:
            drop, best = k, d
    out = np.empty(n - 1, dtype=np.intp)
    out[:drop] = idx[:drop]
    out[drop:] = idx[drop + 1:]
    return out


@njit(cache=True)
def _seg_dist(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from a point to a segment (geometry.seg_dist, same operations)."""
    abx, aby = bx - ax, by - ay
    apx, apy = px - ax, py - ay
    t = min(max((apx * abx + apy * aby) / max(abx * abx + aby * aby, _TINY), 0.0), 1.0)
    dx, dy = apx - t * abx, apy - t * aby
    return np.sqrt(dx * dx + dy * dy)


@njit(cache=True)
def _directed_error(contour: npt.NDArray[np.float64], idx: npt.NDArray[np.intp]) -> float:
    """Largest distance from a contour point to the polygon's boundary (directed_error_mm).

    The max over points of the min over edges, exactly, with two shortcuts that cannot
    change it: a point's own edge (the one whose stretch holds it, when ``idx`` is in
    contour order) is measured first, and a point is left as soon as some edge comes
    within the largest distance found so far (its min cannot raise the max)."""
    n, worst = len(idx), 0.0
    j = 0  # vertices at or before point i
    for i in range(len(contour)):
        while j < n and idx[j] <= i:
            j += 1
        own = j - 1 if j > 0 else n - 1  # before idx[0]: the closing edge's stretch
        px, py = contour[i, 0], contour[i, 1]
        a, b = idx[own], idx[(own + 1) % n]
        near = _seg_dist(px, py, contour[a, 0], contour[a, 1], contour[b, 0], contour[b, 1])
        if near <= worst:
            continue
        for k in range(n):
            if k == own:
                continue
            a, b = idx[k], idx[(k + 1) % n]
            d = _seg_dist(px, py, contour[a, 0], contour[a, 1], contour[b, 0], contour[b, 1])
            near = min(near, d)
            if near <= worst:
                break
        worst = max(worst, near)
    return worst


@njit(cache=True)
def _doubled_back_error(contour: npt.NDArray[np.float64], a: int, b: int) -> float:
    """Edge a -> b sampled every ``_SEGMENT_MM``: the largest distance of a sample from
    the stretch a..b (edge_error_mm's branch for a stretch that doubles back)."""
    m = len(contour)
    count = (b - a) % m + 1
    ax, ay = contour[a, 0], contour[a, 1]
    abx, aby = contour[b, 0] - ax, contour[b, 1] - ay
    num = max(2, int(np.hypot(abx, aby) / _SEGMENT_MM) + 1)
    step, worst = 1.0 / (num - 1), 0.0
    for i in range(num):
        s = 1.0 if i == num - 1 else i * step + 0.0
        qx, qy = ax + s * abx, ay + s * aby
        near = np.inf
        for j in range(count - 1):
            p, q = (a + j) % m, (a + j + 1) % m
            near = min(near, _seg_dist(qx, qy, contour[p, 0], contour[p, 1], contour[q, 0], contour[q, 1]))
        worst = max(worst, near)
    return worst


@njit(cache=True)
def _edge_error(contour: npt.NDArray[np.float64], idx: npt.NDArray[np.intp]) -> float:
    """Largest distance from a point of the polygon's edges to the contour (edge_error_mm)."""
    m, n = len(contour), len(idx)
    lengths = _cycle_lengths(idx, m)
    worst, doubled = 0.0, np.zeros(n, dtype=np.bool_)
    for k in range(n):
        a, ell = idx[k], lengths[k]
        b = (a + ell) % m
        ax, ay, bx, by = contour[a, 0], contour[a, 1], contour[b, 0], contour[b, 1]
        abx, aby = bx - ax, by - ay
        t_prev = 0.0
        for o in range(ell + 1):
            p = (a + o) % m
            px, py = contour[p, 0], contour[p, 1]
            d = _seg_dist(px, py, ax, ay, bx, by)
            worst = d if k == 0 and o == 0 else max(worst, d)
            t = (px - ax) * abx + (py - ay) * aby
            if o > 0 and not t - t_prev >= 0.0:
                doubled[k] = True
            t_prev = t
    for k in range(n):
        if doubled[k]:
            worst = max(worst, _doubled_back_error(contour, idx[k], (idx[k] + lengths[k]) % m))
    return worst


@njit(cache=True)
def polygon_error(contour: npt.NDArray[np.float64], idx: npt.NDArray[np.intp]) -> float:
    """Symmetric Hausdorff error of the polygon on contour points ``idx`` (in contour
    order), mm: the larger of the contour-to-polygon and polygon-to-contour distances."""
    return max(_directed_error(contour, idx), _edge_error(contour, idx))


# -- the fit's search, whole (ngon.fit_ngon): one compiled call a contour --------------------

@njit(cache=True)
def shortest_walks(reach_: npt.NDArray[np.intp]) -> npt.NDArray[np.intp]:
    """The greedy walks with the fewest vertices (>= 3) over all start points, (W, n) in
    start order; (0, 0) if no walk has 3 vertices."""
    vertices, counts = walks(reach_)
    fewest, rows = 0, 0
    for s in range(len(counts)):
        if counts[s] >= 3:
            if fewest == 0 or counts[s] < fewest:
                fewest, rows = counts[s], 0
            if counts[s] == fewest:
                rows += 1
    out = np.empty((rows, fewest), dtype=np.intp)
    r = 0
    for s in range(len(counts)):
        if fewest and counts[s] == fewest:
            out[r] = vertices[s, :fewest]
            r += 1
    return out


@njit(cache=True)
def _before(err_a: float, a: npt.NDArray[np.intp], err_b: float, b: npt.NDArray[np.intp]) -> bool:
    """Python's ``(err_a, list(a)) < (err_b, list(b))``."""
    if err_a != err_b:
        return err_a < err_b
    for i in range(min(len(a), len(b))):
        if a[i] != b[i]:
            return a[i] < b[i]
    return len(a) < len(b)


@njit(cache=True)
def best_of(
    contour: npt.NDArray[np.float64], work: npt.NDArray[np.intp], ring: npt.NDArray[np.complex128],
    walks_: npt.NDArray[np.intp], max_ranked: int, max_scored: int,
) -> tuple[npt.NDArray[np.intp], float]:
    """The walk, settled or not, with the smallest full-contour error (ties: the smaller
    index list), as sorted contour indices, and that error.  Every ``W // max_ranked``-th
    walk is ranked by its chord error on the working points; the best ``max_scored``
    (stable order) are measured on the full contour."""
    chosen = np.ascontiguousarray(walks_[:: max(1, len(walks_) // max_ranked)])
    order = np.argsort(chord_error(ring, chosen), kind="mergesort")[:max_scored]
    best, best_err, first = np.empty(0, dtype=np.intp), np.inf, True
    for k in order:
        for settled in range(2):
            cand = settle(ring, chosen[k]) if settled else chosen[k].copy()
            full = np.sort(work[cand])
            err = polygon_error(contour, full)
            if first or _before(err, full, best_err, best):
                best, best_err, first = full, err, False
    return best, best_err


@njit(cache=True)
def fewer(
    contour: npt.NDArray[np.float64], work: npt.NDArray[np.intp], ring: npt.NDArray[np.complex128],
    best: npt.NDArray[np.intp], err: float, limit_mm: float,
) -> tuple[npt.NDArray[np.intp], float]:
    """Drop the vertex bridging the least deviation and settle the rest, while the
    full-contour error stays within the limit (greedy walks can spend a vertex more than
    needed where the contour wiggles); sorted contour indices and their error."""
    idx = np.searchsorted(work, best)  # positions of the (sorted) vertices among the working points
    while len(idx) > 3:
        trial = settle(ring, without_cheapest(ring, idx))
        full = np.sort(work[trial])
        trial_err = polygon_error(contour, full)
        if trial_err > limit_mm:
            break
        idx, best, err = trial, full, trial_err
    return best, err


@njit(cache=True)
def fit(
    contour: npt.NDArray[np.float64], work: npt.NDArray[np.intp], ring: npt.NDArray[np.complex128],
    limit_mm: float, retries: int, tighten: float, max_ranked: int, max_scored: int,
) -> tuple[npt.NDArray[np.intp], float]:
    """The smallest-n polygon of working points within ``limit_mm`` on the full contour
    (``ngon.fit_ngon``'s search): sorted contour indices of its vertices and its error.

    The chord tolerance starts at the limit and is tightened by ``tighten`` (at most
    ``retries`` times) while the best walk strays further on the full contour, asking
    one vertex more each time; if no tolerance works, every working point is a vertex."""
    tol, at_least = limit_mm, 3
    for _ in range(retries):
        walks_ = shortest_walks(reach(ring, tol))
        if len(walks_) == 0:
            break
        if walks_.shape[1] >= at_least:
            best, err = best_of(contour, work, ring, walks_, max_ranked, max_scored)
            if err <= limit_mm:  # on the full contour, not just the working points
                return fewer(contour, work, ring, best, err, limit_mm)
            at_least = walks_.shape[1] + 1  # the full contour strays further: one more
        tol *= tighten
    full = work.copy()  # every working point: the finest polygon there is
    return full, polygon_error(contour, full)
