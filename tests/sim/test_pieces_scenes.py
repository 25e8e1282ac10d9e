"""Piece library, convex decomposition, scenes and settling."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from grasper.sim import CLUTTER, Workcell, generate_piece, heldout_set, make_scene, training_set
from grasper.sim.pieces import MAX_SIZE_MM, MIN_SIZE_MM, convex_parts, min_width_mm
from grasper.sim.scene import gap_mm, placed_outline
from grasper.sim.shapes import KINDS
from grasper.workcell import GRIPPER_MAX_OPENING_MM, WORKSPACE_CENTER_MM, WORKSPACE_HALF_SIZE_MM


def test_named_sets_are_large_disjoint_and_mixed() -> None:
    train, held = training_set(), heldout_set()
    assert len(train) >= 12 and len(held) >= 12
    names = [p.name for p in train + held]
    assert len(set(names)) == len(names)
    outlines = {p.outline_mm for p in train}
    assert not any(p.outline_mm in outlines for p in held)
    for s in (train, held):
        assert any(p.is_convex for p in s) and sum(not p.is_convex for p in s) >= len(s) // 2


@pytest.mark.parametrize("piece", training_set() + heldout_set(), ids=lambda p: p.name)
def test_piece_is_a_valid_laminar_puzzle_piece(piece) -> None:  # type: ignore[no-untyped-def]
    assert MIN_SIZE_MM <= piece.size_mm <= MAX_SIZE_MM
    assert min_width_mm(piece.polygon) < GRIPPER_MAX_OPENING_MM
    assert piece.thickness_mm == pytest.approx(6.0)
    assert 0.5e-3 < piece.mass_kg < 40e-3
    c = piece.polygon.centroid
    assert math.hypot(c.x, c.y) < 1e-6
    parts = [Polygon(p) for p in convex_parts(piece)]
    for p in parts:
        assert p.convex_hull.area - p.area <= 1e-6 * p.area
    union = shapely.union_all(parts)
    assert union.symmetric_difference(piece.polygon).area < 1e-6 * piece.polygon.area + 1e-6


def test_generator_is_reproducible_and_covers_every_kind() -> None:
    for kind in KINDS:
        assert generate_piece(kind, 5) == generate_piece(kind, 5)
        assert generate_piece(kind, 5).outline_mm != generate_piece(kind, 6).outline_mm
    with pytest.raises(ValueError, match="`kind`"):
        generate_piece("dragon", 1)


@pytest.mark.parametrize("clutter", ["none", "low", "high"])
def test_scene_respects_count_spacing_and_view(clutter: str) -> None:
    preset = CLUTTER[clutter]
    cx, cy = WORKSPACE_CENTER_MM
    for seed in range(4):
        scene = make_scene(seed, training_set(), clutter)
        pls = scene.placements
        assert preset.min_pieces <= len(pls) <= preset.max_pieces
        t = pls[scene.target]
        assert abs(t.x_mm - cx) <= 10.0 and abs(t.y_mm - cy) <= 10.0
        for i, a in enumerate(pls):
            b = placed_outline(a).bounds
            assert b[0] >= cx - WORKSPACE_HALF_SIZE_MM and b[2] <= cx + WORKSPACE_HALF_SIZE_MM
            assert b[1] >= cy - WORKSPACE_HALF_SIZE_MM and b[3] <= cy + WORKSPACE_HALF_SIZE_MM
            for c in pls[i + 1 :]:
                assert gap_mm(a, c) >= preset.min_gap_mm - 0.05
        assert len({p.piece.name for p in pls}) == len(pls)


def test_workcell_settles_pieces_at_rest_and_reports_true_outlines() -> None:
    wc = Workcell(3, pieces="heldout", clutter="high")
    assert wc.target_name in wc.piece_names
    assert np.abs(wc.data.qvel).max() < 1e-2
    outlines = wc.piece_outlines_mm()
    assert len(outlines) == len(wc.piece_names)
    for name, outline in zip(wc.piece_names, outlines, strict=True):
        pose = wc.piece_pose(name)
        assert pose.z_mm == pytest.approx(3.0, abs=0.2) and pose.tilt_deg < 1.0
        assert outline.shape[1] == 2
        assert Polygon(outline).centroid.distance(shapely.Point(pose.x_mm, pose.y_mm)) < 0.01
    assert wc.gripper_opening_m() == pytest.approx(0.090, abs=1e-3)  # parked open
    out = wc.score()
    assert not out.success and not out.held and out.reason


def test_reset_keeps_the_workcell_errors_and_changes_the_scene() -> None:
    wc = Workcell(4, pieces="train", clutter="low")
    errors, scene, backend = wc.errors, wc.scene, wc.backend
    wc.reset(1)
    assert wc.errors == errors and wc.scene != scene and wc.backend is not backend
    a, b = Workcell(4, clutter="low").piece_friction, Workcell(9, clutter="low").piece_friction
    assert a is not b
