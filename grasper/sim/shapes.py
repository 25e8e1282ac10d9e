"""Procedural children's-puzzle-like pieces and the named training / held-out sets.

Kinds: ``blob`` (smooth radial noise; convex or not), ``star`` (4-7 points), ``ell``,
``tee``, ``you`` (L/T/U with random arm widths), ``heart``, ``oval`` and ``hexagon``
(convex), and animal-like outlines built from unions of discs, ellipses and triangles:
``fish``, ``cat``, ``bear``, ``rabbit``, ``duck``, ``turtle``.  Every piece is scaled so
that its longest side is drawn uniformly from ``SIZE_RANGE_MM`` (inside the 25-85 mm
library range, and narrow enough that every piece also leaves room to open around it).

The training set and the held-out set use the same kinds with different seeds, so the
held-out pieces are new shapes of familiar families.  The ``complex`` set
(:mod:`grasper.sim.complex_shapes`: thin limbs, deep concavities, spirals, near-touching
parts) is of kinds neither of them has.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon, box

from grasper.sim.complex_shapes import complex_set
from grasper.sim.pieces import PieceShape, scale_to_size

__all__ = ["KINDS", "PIECE_SETS", "SIZE_RANGE_MM", "generate_piece", "training_set", "heldout_set", "piece_set"]

SIZE_RANGE_MM = (32.0, 72.0)  # longest side of a procedural piece
TRAIN_SEED = 1001  # seeds of the two named sets
HELDOUT_SEED = 2002
SET_SIZE = 14  # pieces per named set
PIECE_SETS = ("train", "heldout", "complex")  # the named sets
Rng = np.random.Generator
Array = npt.NDArray[np.float64]


def _ellipse(x: float, y: float, a: float, b: float, angle: float = 0.0) -> Polygon:
    e = affinity.scale(Point(0, 0).buffer(1.0, 24), a, b)
    return affinity.translate(affinity.rotate(e, angle), x, y)


def _blob(rng: Rng) -> Polygon:
    t = np.linspace(0, 2 * math.pi, 72, endpoint=False)
    r = np.ones_like(t)
    for k in (2, 3, 4, 5):
        r += rng.uniform(0.0, 0.16) * np.cos(k * t + rng.uniform(0, 2 * math.pi))
    return Polygon(np.c_[r * np.cos(t) * rng.uniform(0.8, 1.2), r * np.sin(t)])


def _star(rng: Rng) -> Polygon:
    n, inner = int(rng.integers(4, 8)), rng.uniform(0.45, 0.65)
    t = np.arange(2 * n) * math.pi / n
    r = np.where(np.arange(2 * n) % 2 == 0, 1.0, inner)
    return Polygon(np.c_[r * np.cos(t), r * np.sin(t)])


def _ell(rng: Rng) -> Polygon:
    a, b = rng.uniform(0.3, 0.5, size=2)
    return shapely.union(box(0, 0, 1, a), box(0, 0, b, rng.uniform(0.8, 1.1)))


def _tee(rng: Rng) -> Polygon:
    bar, stem = rng.uniform(0.25, 0.4), rng.uniform(0.25, 0.4)
    return shapely.union(box(0, 1 - bar, 1, 1), box(0.5 - stem / 2, 0, 0.5 + stem / 2, 1))


def _you(rng: Rng) -> Polygon:
    w, base = rng.uniform(0.22, 0.32), rng.uniform(0.25, 0.35)
    h = rng.uniform(0.7, 1.0)
    return shapely.union_all([box(0, 0, 1, base), box(0, 0, w, h), box(1 - w, 0, 1, h)])


def _heart(rng: Rng) -> Polygon:
    t = np.linspace(0, 2 * math.pi, 80, endpoint=False)
    x = 16 * np.sin(t) ** 3 * rng.uniform(0.9, 1.1)
    y = 13 * np.cos(t) - 5 * np.cos(2 * t) - 2 * np.cos(3 * t) - np.cos(4 * t)
    return Polygon(np.c_[x, y])


def _oval(rng: Rng) -> Polygon:
    return _ellipse(0, 0, 1.0, rng.uniform(0.55, 0.85))


def _hexagon(rng: Rng) -> Polygon:
    n = int(rng.integers(5, 9))
    t = np.arange(n) * 2 * math.pi / n + rng.uniform(0, 1)
    return Polygon(np.c_[np.cos(t) * rng.uniform(0.8, 1.0), np.sin(t)])


def _fish(rng: Rng) -> Polygon:
    body = _ellipse(0, 0, 1.0, rng.uniform(0.45, 0.6))
    tail = Polygon([(0.8, 0), (1.5, rng.uniform(0.4, 0.55)), (1.5, -rng.uniform(0.4, 0.55))])
    return shapely.union(body, tail)


def _cat(rng: Rng) -> Polygon:
    ear = rng.uniform(0.5, 0.8)
    head = Point(0, 0).buffer(1.0, 24)
    ears = [Polygon([(s * 0.2, 0.7), (s * 0.9, 0.45), (s * 0.75, 0.7 + ear)]) for s in (-1, 1)]
    return shapely.union_all([head, *ears])


def _bear(rng: Rng) -> Polygon:
    r = rng.uniform(0.3, 0.42)
    ears = [Point(s * 0.75, 0.75).buffer(r, 16) for s in (-1, 1)]
    return shapely.union_all([Point(0, 0).buffer(1.0, 24), *ears])


def _rabbit(rng: Rng) -> Polygon:
    ln = rng.uniform(0.8, 1.1)
    ears = [_ellipse(s * 0.35, 0.8 + ln * 0.6, 0.2, ln * 0.7, s * -10) for s in (-1, 1)]
    return shapely.union_all([_ellipse(0, 0, 0.85, 0.75), *ears])


def _duck(rng: Rng) -> Polygon:
    body = _ellipse(0, 0, 1.0, 0.6)
    head = Point(0.7, 0.65).buffer(rng.uniform(0.35, 0.45), 16)
    beak = Polygon([(0.95, 0.75), (1.45, 0.62), (0.95, 0.5)])
    return shapely.union_all([body, head, beak])


def _turtle(rng: Rng) -> Polygon:
    shell = _ellipse(0, 0, 1.0, 0.75)
    legs = [Point(sx * 0.75, sy * 0.6).buffer(0.25, 12) for sx in (-1, 1) for sy in (-1, 1)]
    head = Point(1.1, 0).buffer(rng.uniform(0.25, 0.32), 12)
    return shapely.union_all([shell, head, *legs])


KINDS: dict[str, Callable[[Rng], Polygon]] = {
    "blob": _blob, "star": _star, "ell": _ell, "tee": _tee, "you": _you, "heart": _heart,
    "oval": _oval, "hexagon": _hexagon, "fish": _fish, "cat": _cat, "bear": _bear,
    "rabbit": _rabbit, "duck": _duck, "turtle": _turtle,
}


def generate_piece(kind: str, seed: int, name: str | None = None, size_mm: float | None = None) -> PieceShape:
    """One procedural piece of `kind`, reproducible from `seed`.

    Args:
        kind: one of :data:`KINDS`.
        seed: generator seed.
        name: piece name; default ``f"{kind}-{seed}"``.
        size_mm: longest side; default drawn from :data:`SIZE_RANGE_MM`.
    """
    if kind not in KINDS:
        raise ValueError(f"`kind` must be one of {sorted(KINDS)}, got {kind!r}")
    rng = np.random.default_rng([seed, sum(map(ord, kind))])
    poly = _connected(KINDS[kind](rng))
    poly = affinity.rotate(poly, float(rng.uniform(0, 360)), origin="centroid")
    size = float(rng.uniform(*SIZE_RANGE_MM)) if size_mm is None else size_mm
    outline = np.asarray(poly.exterior.coords)[:-1]
    return scale_to_size(name or f"{kind}-{seed}", outline, size)


def _connected(poly: Polygon) -> Polygon:
    """`poly` as one simple polygon: parts closer than 0.1 unit are bridged, holes dropped."""
    if poly.geom_type != "Polygon":
        poly = poly.buffer(0.1, 8).buffer(-0.1, 8)
    if poly.geom_type != "Polygon":
        poly = max(poly.geoms, key=lambda g: g.area)
    return Polygon(poly.exterior)


def _named_set(prefix: str, seed: int) -> tuple[PieceShape, ...]:
    kinds = list(KINDS)
    return tuple(
        generate_piece(kinds[i % len(kinds)], seed + i, f"{prefix}-{i:02d}-{kinds[i % len(kinds)]}")
        for i in range(SET_SIZE)
    )


_CACHE: dict[str, tuple[PieceShape, ...]] = {}


def training_set() -> tuple[PieceShape, ...]:
    """The named training set (``train-00-blob`` ... ), fixed across runs."""
    if "train" not in _CACHE:
        _CACHE["train"] = _named_set("train", TRAIN_SEED)
    return _CACHE["train"]


def heldout_set() -> tuple[PieceShape, ...]:
    """The named held-out set (``heldout-00-blob`` ... ), disjoint from the training set."""
    if "heldout" not in _CACHE:
        _CACHE["heldout"] = _named_set("heldout", HELDOUT_SEED)
    return _CACHE["heldout"]


def piece_set(name: str) -> tuple[PieceShape, ...]:
    """``"train"``, ``"heldout"`` or ``"complex"``."""
    if name == "train":
        return training_set()
    if name == "heldout":
        return heldout_set()
    if name == "complex":
        return complex_set()
    raise ValueError(f"`name` must be 'train', 'heldout' or 'complex', got {name!r}")
