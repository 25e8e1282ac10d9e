"""The ``complex`` piece set: shapes never seen in training (issue 16).

Procedural laminar pieces built to be hard for perception and planning alike, in mm
(drawn at their final size, so the narrow features below are physical widths):

=============  ==================================================================
kind           what makes it hard
=============  ==================================================================
``octopus``    3-8 thin bent arms (3.5-6 mm wide) round a small body: thin limbs
``antler``     a two-level branching tree of 3.5-5.5 mm limbs: thin limbs
``dumbbell``   two lobes joined by a 3.5-5.5 mm neck: a thin limb
``comb``       3-5 tines between 2-4 mm slots reaching 75-95 % of the length:
               deep concavities
``spiral``     a 5-8 mm strip wound 1.2-2 turns, 1.5-3.5 mm between turns:
               a spiral with near-touching turns
``cee``        a ring whose mouth is a 1-2.5 mm slit: near-touching parts
``tongs``      two long jaws 1.2-3 mm apart: near-touching parts, a deep slot
``meander``    a 5-7 mm strip folded 3-4 times, 1.5-3 mm between folds:
               deep concavities, near-touching parts
=============  ==================================================================

The gaps are narrower than the overhead camera resolves well (0.6 mm a pixel, blurred),
so perception may see a slit closed or open; the n-gon's chords may bridge them.  Every
piece is a valid :class:`~grasper.sim.pieces.PieceShape` (a simple outline of at most 64
vertices, decomposed into convex parts for MuJoCo) that the 90 mm gripper can close
around along some direction.  The set is fixed by ``COMPLEX_SEED``: two pieces of each
kind, with seeds of their own, disjoint from the training and held-out sets.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import LineString, Point, Polygon, box

from grasper.sim.pieces import PieceShape, make_piece, scale_to_size

__all__ = ["COMPLEX_KINDS", "COMPLEX_SIZE_RANGE_MM", "COMPLEX_LIBRARY_SIZE_MM", "COMPLEX_SEED", "generate_complex_piece", "complex_set"]

COMPLEX_SIZE_RANGE_MM = (48.0, 72.0)  # mm: nominal size a shape is drawn at (room for the features)
COMPLEX_LIBRARY_SIZE_MM = (36.0, 80.0)  # mm: longest side kept within this (library range 25-85)
COMPLEX_SEED = 3003  # seed of the named complex set
_PER_KIND = 2  # pieces of each kind in the named set
SPIRAL_GAP_MM = (1.5, 3.5)  # mm: between the turns of a spiral
SLIT_GAP_MM = (1.0, 2.5)  # mm: the mouth of a cee
JAW_GAP_MM = (1.2, 3.0)  # mm: between the jaws of tongs
FOLD_GAP_MM = (1.5, 3.0)  # mm: between the folds of a meander
Rng = np.random.Generator


def _strip(points: list[tuple[float, float]] | np.ndarray, width_mm: float) -> Polygon:
    """A strip of `width_mm` along the polyline (flat ends, mitred bends)."""
    return LineString(points).buffer(width_mm / 2.0, cap_style="flat", join_style="mitre", mitre_limit=3.0)


def _disc(x: float, y: float, r: float, segments: int = 8) -> Polygon:
    return Point(x, y).buffer(r, segments)


def _octopus(rng: Rng, size: float) -> Polygon:
    arms, body = int(rng.integers(3, 9)), size * rng.uniform(0.14, 0.2)
    t0 = rng.uniform(0.0, 2.0 * math.pi)
    parts = [_disc(0.0, 0.0, body)]
    for k in range(arms):
        a = t0 + 2.0 * math.pi * k / arms + rng.uniform(-0.2, 0.2)
        length, bend = size * rng.uniform(0.45, 0.58), rng.uniform(-0.6, 0.6)
        pts = [(0.0, 0.0)] + [(length * s * math.cos(a + bend * s), length * s * math.sin(a + bend * s))
                              for s in (0.4, 0.7, 1.0)]
        parts.append(_strip(pts, rng.uniform(3.5, 6.0)))
    return shapely.union_all(parts)


def _antler(rng: Rng, size: float) -> Polygon:
    width = rng.uniform(3.5, 5.5)
    parts: list[Polygon] = []

    def branch(x: float, y: float, a: float, length: float, depth: int) -> None:
        x2, y2 = x + length * math.cos(a), y + length * math.sin(a)
        parts.extend([_strip([(x, y), (x2, y2)], width), _disc(x2, y2, width / 2.0, 4)])
        if depth > 0:
            for s in (-1.0, 1.0):
                branch(x2, y2, a + s * rng.uniform(0.35, 0.7), length * rng.uniform(0.55, 0.75), depth - 1)

    branch(0.0, 0.0, math.pi / 2.0, size * 0.45, 2)
    return shapely.union_all(parts)


def _dumbbell(rng: Rng, size: float) -> Polygon:
    r1, r2, neck = size * rng.uniform(0.18, 0.26), size * rng.uniform(0.14, 0.22), rng.uniform(3.5, 5.5)
    d = size - r1 - r2
    return shapely.union_all([_disc(0.0, 0.0, r1, 12), _disc(d, 0.0, r2, 12), box(0.0, -neck / 2, d, neck / 2)])


def _comb(rng: Rng, size: float) -> Polygon:
    tines, slot = int(rng.integers(3, 6)), rng.uniform(2.0, 4.0)
    width = size * rng.uniform(0.55, 0.8)
    back = size * rng.uniform(0.12, 0.2)
    tine = (width - (tines - 1) * slot) / tines
    parts = [box(0.0, 0.0, width, back)]
    for k in range(tines):
        x = k * (tine + slot)
        parts.append(box(x, 0.0, x + tine, back + (size - back) * rng.uniform(0.8, 1.0)))
    return shapely.union_all(parts)


def _spiral(rng: Rng, size: float) -> Polygon:
    width, gap = rng.uniform(5.0, 8.0), rng.uniform(*SPIRAL_GAP_MM)
    turns = min(max((size / 2.0 - 1.5 * width) / (width + gap), 1.2), 2.0)  # outer radius ~ size / 2
    t = np.linspace(0.0, 2.0 * math.pi * turns, int(turns * 16) + 1)
    r = width + (width + gap) * t / (2.0 * math.pi)
    core = _disc(0.0, 0.0, width * 1.2, 8)
    return shapely.union(_strip(np.c_[r * np.cos(t), r * np.sin(t)], width), core)


def _cee(rng: Rng, size: float) -> Polygon:
    r, width, gap = size / 2.0, rng.uniform(6.0, 10.0), rng.uniform(*SLIT_GAP_MM)
    ring = _disc(0.0, 0.0, r, 16).difference(_disc(0.0, 0.0, r - width, 16))
    return ring.difference(box(0.0, -gap / 2.0, r + 1.0, gap / 2.0))


def _tongs(rng: Rng, size: float) -> Polygon:
    width, gap = rng.uniform(5.0, 8.0), rng.uniform(*JAW_GAP_MM)
    head = size * rng.uniform(0.15, 0.25)
    return shapely.union_all([box(0.0, 0.0, head, 2 * width + gap), box(0.0, 0.0, size, width),
                              box(0.0, width + gap, size * rng.uniform(0.85, 1.0), 2 * width + gap)])


def _meander(rng: Rng, size: float) -> Polygon:
    width, gap, folds = rng.uniform(5.0, 7.0), rng.uniform(*FOLD_GAP_MM), int(rng.integers(3, 5))
    length = size * 0.8
    pts: list[tuple[float, float]] = []
    for k in range(folds):
        x = k * (width + gap)
        pts += [(x, 0.0), (x, length)] if k % 2 == 0 else [(x, length), (x, 0.0)]
    return _strip(pts, width)


COMPLEX_KINDS: dict[str, Callable[[Rng, float], Polygon]] = {
    "octopus": _octopus, "antler": _antler, "dumbbell": _dumbbell, "comb": _comb,
    "spiral": _spiral, "cee": _cee, "tongs": _tongs, "meander": _meander,
}


def generate_complex_piece(kind: str, seed: int, name: str | None = None) -> PieceShape:
    """One complex piece of `kind`, reproducible from `seed`.

    The shape is drawn in mm from a nominal size out of :data:`COMPLEX_SIZE_RANGE_MM`
    and kept at the size it came out (so widths and gaps are as drawn) unless its
    longest side falls outside :data:`COMPLEX_LIBRARY_SIZE_MM`; then it is scaled to the
    nearest end of that range.

    Raises:
        ValueError: `kind` is not one of :data:`COMPLEX_KINDS`.
        PieceRejectedError: the shape came out unusable (see ``make_piece``).
    """
    if kind not in COMPLEX_KINDS:
        raise ValueError(f"`kind` must be one of {sorted(COMPLEX_KINDS)}, got {kind!r}")
    rng = np.random.default_rng([seed, sum(map(ord, kind)), 16])
    size = float(rng.uniform(*COMPLEX_SIZE_RANGE_MM))
    poly = COMPLEX_KINDS[kind](rng, size)
    if poly.geom_type != "Polygon":  # a feature cut off: keep the largest part
        poly = max(poly.geoms, key=lambda g: g.area)
    poly = affinity.rotate(Polygon(poly.exterior), float(rng.uniform(0.0, 360.0)), origin="centroid")
    outline, name = np.asarray(poly.exterior.coords)[:-1], name or f"{kind}-{seed}"
    piece = make_piece(name, outline)
    lo, hi = COMPLEX_LIBRARY_SIZE_MM
    if lo <= piece.size_mm <= hi:
        return piece
    return scale_to_size(name, outline, min(max(piece.size_mm, lo), hi))


_CACHE: list[tuple[PieceShape, ...]] = []


def complex_set() -> tuple[PieceShape, ...]:
    """The named complex set (``complex-00-octopus`` ...), fixed across runs."""
    if not _CACHE:
        kinds = list(COMPLEX_KINDS)
        _CACHE.append(tuple(
            generate_complex_piece(kinds[i % len(kinds)], COMPLEX_SEED + i,
                                   f"complex-{i:02d}-{kinds[i % len(kinds)]}")
            for i in range(_PER_KIND * len(kinds))
        ))
    return _CACHE[0]
