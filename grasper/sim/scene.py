"""Seeded scenes: one target near the workspace centre, optionally with clutter around it.

Clutter presets (``ClutterPreset``): the number of pieces and the *minimum* edge-to-edge
gap between any two outlines.  Neighbours are placed at a gap to the target drawn from
[min_gap, min_gap + spread], in a random direction, so the spacing is controlled, not
left to chance; every outline stays inside the camera's view with a margin.

=========  ========  ============  ===========
preset     pieces    min gap (mm)  spread (mm)
=========  ========  ============  ===========
``none``   1         -             -
``low``    2-3       25            30
``high``   4-6       4             16
=========  ========  ============  ===========
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from shapely import affinity
from shapely.geometry import Polygon, box

from grasper.sim.pieces import PieceShape
from grasper.sim.uncertainty import draw_piece_friction
from grasper.sim.world import Placement
from grasper.workcell import WORKSPACE_CENTER_MM, WORKSPACE_HALF_SIZE_MM

__all__ = ["ClutterPreset", "CLUTTER", "Scene", "make_scene", "placed_outline", "gap_mm"]

TARGET_JITTER_MM = 10.0  # target centroid within this of the workspace centre, per axis
VIEW_MARGIN_MM = 8.0  # outlines keep this far inside the camera's view
_TRIES = 400  # rejection-sampling budget per neighbour


@dataclass(frozen=True, slots=True)
class ClutterPreset:
    name: str
    min_pieces: int
    max_pieces: int
    min_gap_mm: float
    spread_mm: float

    def __post_init__(self) -> None:
        if not 1 <= self.min_pieces <= self.max_pieces <= 6:
            raise ValueError(f"piece counts must satisfy 1 <= min <= max <= 6, got {self}")


CLUTTER: dict[str, ClutterPreset] = {
    "none": ClutterPreset("none", 1, 1, 0.0, 0.0),
    "low": ClutterPreset("low", 2, 3, 25.0, 30.0),
    "high": ClutterPreset("high", 4, 6, 4.0, 16.0),
}


@dataclass(frozen=True, slots=True)
class Scene:
    """Placed pieces; ``placements[target]`` is the one the trial is about."""

    placements: tuple[Placement, ...]
    target: int

    def __post_init__(self) -> None:
        if not 0 <= self.target < len(self.placements):
            raise ValueError(f"`target` must index `placements`, got {self.target}")


def placed_outline(pl: Placement) -> Polygon:
    """The placement's outline in the table frame (mm)."""
    rotated = affinity.rotate(pl.piece.polygon, pl.yaw_deg, origin=(0, 0))
    return affinity.translate(rotated, pl.x_mm, pl.y_mm)


def gap_mm(a: Placement, b: Placement) -> float:
    """Edge-to-edge distance between two placed outlines (0 if they overlap)."""
    return float(placed_outline(a).distance(placed_outline(b)))


def _view() -> Polygon:
    cx, cy = WORKSPACE_CENTER_MM
    h = WORKSPACE_HALF_SIZE_MM - VIEW_MARGIN_MM
    return box(cx - h, cy - h, cx + h, cy + h)


def _at_gap(rng: np.random.Generator, piece: PieceShape, target: Polygon, gap: float, seed: int) -> Placement:
    """`piece` at a random yaw and direction, pushed out until its gap to `target` is `gap`."""
    theta, yaw = rng.uniform(0, 2 * math.pi), float(rng.uniform(0, 360))
    shape = affinity.rotate(piece.polygon, yaw, origin=(0, 0))
    c = target.centroid
    ux, uy = math.cos(theta), math.sin(theta)
    lo, hi = 0.0, 300.0
    for _ in range(24):  # bisection on the centre distance, to ~0.02 mm
        r = (lo + hi) / 2
        if affinity.translate(shape, c.x + r * ux, c.y + r * uy).distance(target) < gap:
            lo = r
        else:
            hi = r
    return Placement(piece, c.x + hi * ux, c.y + hi * uy, yaw, draw_piece_friction(seed, piece.name))


def make_scene(
    seed: int,
    pieces: Sequence[PieceShape],
    clutter: str = "none",
    target: PieceShape | None = None,
) -> Scene:
    """A seeded scene drawn from `pieces`.

    Args:
        seed: scene seed (poses, which pieces, how many) and workcell seed for friction.
        pieces: the pool to draw from (at least one).
        clutter: a key of :data:`CLUTTER`.
        target: the piece to put at the centre; default drawn from `pieces`.
    """
    if clutter not in CLUTTER:
        raise ValueError(f"`clutter` must be one of {sorted(CLUTTER)}, got {clutter!r}")
    if not pieces:
        raise ValueError("`pieces` must not be empty")
    preset = CLUTTER[clutter]
    rng = np.random.default_rng([seed, 0x5C])
    tgt = target if target is not None else pieces[int(rng.integers(len(pieces)))]
    cx, cy = WORKSPACE_CENTER_MM
    j = rng.uniform(-TARGET_JITTER_MM, TARGET_JITTER_MM, size=2)
    placed = [Placement(tgt, cx + j[0], cy + j[1], float(rng.uniform(0, 360)), draw_piece_friction(seed, tgt.name))]
    n = int(rng.integers(preset.min_pieces, preset.max_pieces + 1))
    others = [p for p in pieces if p.name != tgt.name] or list(pieces)
    view = _view()
    target_outline = placed_outline(placed[0])
    for _ in range(n - 1):
        for _ in range(_TRIES):
            piece = others[int(rng.integers(len(others)))]
            gap = preset.min_gap_mm + float(rng.uniform(0, preset.spread_mm))
            pl = _at_gap(rng, piece, target_outline, gap, seed)
            if view.contains(placed_outline(pl)) and all(
                gap_mm(pl, q) >= preset.min_gap_mm for q in placed
            ):
                placed.append(pl)
                break
    return Scene(tuple(_unique_names(placed)), 0)


def _unique_names(placed: list[Placement]) -> list[Placement]:
    """Rename repeated pieces ``name#2``, ``name#3`` so every body has its own name."""
    seen: dict[str, int] = {}
    out = []
    for pl in placed:
        k = seen.get(pl.piece.name, 0) + 1
        seen[pl.piece.name] = k
        piece = pl.piece if k == 1 else PieceShape(f"{pl.piece.name}#{k}", pl.piece.outline_mm, pl.piece.thickness_mm)
        out.append(Placement(piece, pl.x_mm, pl.y_mm, pl.yaw_deg, pl.friction))
    return out
