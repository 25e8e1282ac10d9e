"""The compiled kernels of the n-gon fit compute numpy's numbers, bit for bit.

The numpy forms below are the fitter's steps as they were before issue 11 (verbatim
from ``grasper/perception/ngon.py`` at 21f3245); each kernel of
:mod:`grasper.perception.chords` is compared with its numpy form on sensed contours of
the piece sets and on noisy synthetic ones, exactly (``==`` on floats and indices).
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt
import pytest

from grasper.perception import chords
from grasper.perception.geometry import directed_error_mm, edge_error_mm
from grasper.perception.ngon import _CORNER_EPS_MM, _WORK_SPACING_MM, _ring, _working_subset

from .ngon_reference import load

_SETTLE_PASSES = 2
_SETTLE_WINDOW = 3


# -- the numpy forms (reference) ------------------------------------------------------------

def _working_subset_numpy(contour: npt.NDArray[np.float64]) -> npt.NDArray[np.intp]:
    """Indices of the working points: one every ``_WORK_SPACING_MM`` plus the corners."""
    step = np.linalg.norm(np.diff(contour, axis=0, append=contour[:1]), axis=1)
    along = np.concatenate([[0.0], np.cumsum(step)[:-1]])
    regular = np.flatnonzero(np.diff(np.floor(along / _WORK_SPACING_MM), prepend=-1.0) > 0)
    corners = cv2.approxPolyDP(
        contour.astype(np.float32).reshape(-1, 1, 2), _CORNER_EPS_MM, True
    ).reshape(-1, 2)
    near = np.argmin(np.sum((contour[None, :, :] - corners[:, None, :]) ** 2, axis=2), axis=1)
    return np.union1d(regular, near)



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

def _without_cheapest(ring: npt.NDArray[np.complex128], idx: list[int]) -> list[int]:
    """The polygon minus the vertex whose removal bridges the least deviating stretch."""
    arr = np.asarray(idx, dtype=np.intp)
    starts = np.roll(arr, 1)
    d = _deviation(ring, starts, (np.roll(arr, -1) - starts) % (len(ring) // 2))
    drop = int(np.argmin(d))
    return [i for k, i in enumerate(idx) if k != drop]



# -- the comparisons --------------------------------------------------------------------------

def _contours() -> list[npt.NDArray[np.float64]]:
    """Every 25th sensed contour of the reference, and noisy ellipses and stars (seeded)."""
    out = load()["contours"][::25]
    rng = np.random.default_rng(11)
    for k in range(6):
        t = np.linspace(0.0, 2.0 * np.pi, 120 + 40 * k, endpoint=False)
        r = 20.0 + (6.0 * (np.arange(len(t)) // 6 % 2) if k % 2 else 0.0)
        c = np.c_[r * np.cos(t) * (1.0 + 0.05 * k), r * np.sin(t)] + rng.normal(0.0, 0.3, (len(t), 2))
        out.append(c + [330.0, 0.0])
    return out


CONTOURS = _contours()
LIMITS = (0.4, 1.5, 1.5 * 0.97**5)


@pytest.fixture(params=range(len(CONTOURS)), ids=lambda k: f"contour{k}")
def ring(request: pytest.FixtureRequest) -> npt.NDArray[np.complex128]:
    contour = CONTOURS[request.param]
    return _ring(contour[_working_subset(contour)])


@pytest.mark.parametrize("k", range(len(CONTOURS)))
def test_working_points_equal_numpy(k: int) -> None:
    np.testing.assert_array_equal(_working_subset(CONTOURS[k]), _working_subset_numpy(CONTOURS[k]))


def test_deviation_equals_numpy(ring: npt.NDArray[np.complex128]) -> None:
    m = len(ring) // 2
    starts = np.repeat(np.arange(m), 7)
    lengths = np.tile([1, 2, 3, 5, 8, m // 3, m - 1], m)
    np.testing.assert_array_equal(chords.deviation(ring, starts, lengths), _deviation(ring, starts, lengths))


@pytest.mark.parametrize("limit_mm", LIMITS)
def test_reach_and_walks_equal_numpy(ring: npt.NDArray[np.complex128], limit_mm: float) -> None:
    reach = chords.reach(ring, limit_mm)
    np.testing.assert_array_equal(reach, _reach(ring, limit_mm))
    vertices, counts = chords.walks(reach)
    ref_vertices, ref_counts = _walks(reach)
    np.testing.assert_array_equal(counts, ref_counts)
    for s in range(len(reach)):
        np.testing.assert_array_equal(vertices[s, : counts[s]], ref_vertices[s, : counts[s]])


def test_chord_error_settle_and_cheapest_equal_numpy(ring: npt.NDArray[np.complex128]) -> None:
    walks = _shortest_walks(_reach(ring, 1.5))
    assert walks
    np.testing.assert_array_equal(chords.chord_error(ring, np.array(walks)), _chord_error(ring, walks))
    for walk in walks[:4]:
        settled = chords.settle(ring, np.array(walk))
        assert settled.tolist() == _settle(ring, walk)
        if len(walk) > 3:
            assert chords.without_cheapest(ring, np.array(walk)).tolist() == _without_cheapest(ring, walk)


@pytest.mark.parametrize("k", range(len(CONTOURS)))
def test_polygon_error_equals_the_geometry_functions(k: int) -> None:
    contour = CONTOURS[k]
    work = _working_subset(contour)
    ring = _ring(contour[work])
    for walk in _shortest_walks(_reach(ring, 1.5))[:3] + [list(range(0, len(work), 5))]:
        idx = sorted(int(i) for i in work[walk])
        expected = max(directed_error_mm(contour, contour[idx]), edge_error_mm(contour, idx))
        assert chords.polygon_error(contour, np.array(idx)) == expected


def test_a_stretch_that_doubles_back_is_measured_by_sampling() -> None:
    # a hairpin: the stretch 0..4 goes out and back, so its chord 0 -> 4 is sampled
    contour = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [10.0, 0.5], [5.0, 0.5], [5.0, 10.0], [0.0, 10.0]])
    idx = [0, 4, 5, 6]
    expected = max(directed_error_mm(contour, contour[idx]), edge_error_mm(contour, idx))
    assert chords.polygon_error(contour, np.array(idx)) == expected
    assert expected > 10.0  # the far end of the hairpin is 15 mm beyond the edge's end
