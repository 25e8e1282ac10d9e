"""The complex piece set (issue 16): hard shapes that are still valid pieces MuJoCo can build."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from grasper.perception import perceive
from grasper.sim import Workcell, heldout_set, load_pieces, piece_set, training_set
from grasper.sim.camera import OverheadCamera
from grasper.sim.complex_shapes import COMPLEX_KINDS, complex_set, generate_complex_piece
from grasper.sim.pieces import MAX_SIZE_MM, MIN_SIZE_MM, convex_parts, min_width_mm
from grasper.workcell import GRIPPER_MAX_OPENING_MM
from tests.perception.test_polygon import assert_valid_ngon

from .helpers import warnings

COMPLEX = complex_set()
NEAR_TOUCHING = ("spiral", "cee", "tongs", "meander")
THIN_LIMBS = ("octopus", "antler", "dumbbell")


def _kind(name: str) -> str:
    return name.split("-")[2]


def _narrowest_gap_mm(poly: Polygon, apart_mm: float = 15.0) -> float:
    """Smallest distance between two outline points at least `apart_mm` apart along it."""
    ring = shapely.segmentize(poly.exterior, 0.5)
    pts = np.asarray(ring.coords)[:-1]
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    along = np.abs(s[:, None] - s[None, :])
    along = np.minimum(along, ring.length - along)
    planar = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    return float(planar[along >= apart_mm].min())


def _deepest_pocket_mm(poly: Polygon) -> float:
    """Depth of the deepest concavity: how far a pocket (convex hull minus the piece)
    reaches from its lid (where it meets the hull's outline)."""
    hull = poly.convex_hull
    pockets = hull.difference(poly)
    deepest = 0.0
    for pocket in getattr(pockets, "geoms", [pockets]):
        lid = pocket.boundary.intersection(hull.exterior.buffer(1e-6))
        if not lid.is_empty:
            deepest = max(deepest, max(lid.distance(shapely.Point(xy)) for xy in pocket.exterior.coords))
    return deepest


def test_the_set_has_two_of_every_kind_and_is_disjoint_from_the_others() -> None:
    kinds = [_kind(p.name) for p in COMPLEX]
    assert sorted(kinds) == sorted(list(COMPLEX_KINDS) * 2)
    names = {p.name for p in training_set() + heldout_set()}
    assert not names & {p.name for p in COMPLEX}
    assert piece_set("complex") == COMPLEX and load_pieces("complex") == COMPLEX


@pytest.mark.parametrize("piece", COMPLEX, ids=lambda p: p.name)
def test_complex_piece_is_a_valid_laminar_piece(piece) -> None:  # type: ignore[no-untyped-def]
    poly = piece.polygon
    assert poly.is_valid and poly.exterior.is_ccw and len(piece.outline_mm) <= 64
    assert MIN_SIZE_MM <= piece.size_mm <= MAX_SIZE_MM
    assert min_width_mm(poly) < GRIPPER_MAX_OPENING_MM
    assert 0.5e-3 < piece.mass_kg < 40e-3
    c = poly.centroid
    assert math.hypot(c.x, c.y) < 1e-6
    parts = [Polygon(p) for p in convex_parts(piece)]
    assert all(p.convex_hull.area - p.area <= 1e-6 * p.area for p in parts)
    assert shapely.union_all(parts).symmetric_difference(poly).area < 1e-6 * poly.area + 1e-6
    if _kind(piece.name) != "dumbbell":  # a dumbbell's hard part is its neck (a thin limb)
        assert _deepest_pocket_mm(poly) >= 10.0, "no deep concavity"


@pytest.mark.parametrize("piece", [p for p in COMPLEX if _kind(p.name) in NEAR_TOUCHING], ids=lambda p: p.name)
def test_near_touching_kinds_have_parts_a_few_mm_apart(piece) -> None:  # type: ignore[no-untyped-def]
    assert _narrowest_gap_mm(piece.polygon) <= 3.6


@pytest.mark.parametrize("piece", [p for p in COMPLEX if _kind(p.name) in THIN_LIMBS], ids=lambda p: p.name)
def test_thin_limb_kinds_lose_their_limbs_to_a_6_mm_opening(piece) -> None:  # type: ignore[no-untyped-def]
    poly = piece.polygon
    opened = poly.buffer(-3.0).buffer(3.0)  # removes every part narrower than 6 mm
    assert opened.geom_type == "MultiPolygon" or opened.area <= 0.9 * poly.area


def test_generator_is_reproducible_and_checks_its_kind() -> None:
    for kind in COMPLEX_KINDS:
        assert generate_complex_piece(kind, 5) == generate_complex_piece(kind, 5)
        assert generate_complex_piece(kind, 5).outline_mm != generate_complex_piece(kind, 6).outline_mm
    with pytest.raises(ValueError, match="`kind`"):
        generate_complex_piece("dragon", 1)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_high_clutter_scenes_of_complex_pieces_settle_and_perceive_as_valid_polygons(seed: int) -> None:
    wc = Workcell(seed, pieces="complex", clutter="high")
    camera = OverheadCamera(seed)
    for trial in range(3):
        if trial:
            wc.reset(trial)
        for name in wc.piece_names:
            pose = wc.piece_pose(name)
            assert pose.z_mm == pytest.approx(3.0, abs=0.2) and pose.tilt_deg < 1.0, name
        assert warnings(wc) == {}
        seen = perceive(*camera.capture(wc.piece_outlines_mm(), frame=trial))
        assert len(seen.objects) + len(seen.refused) >= 1
        for obj in seen.objects:
            assert_valid_ngon(np.asarray(obj.vertices_mm))


def test_an_intricate_outline_keeps_its_shape_when_cut_to_64_vertices() -> None:
    from shapely.geometry import LineString

    from grasper.sim.pieces import make_piece

    t = np.linspace(0.0, 2.0 * math.pi * 2.2, 150)
    r = 5.0 + 6.5 * t / (2.0 * math.pi)  # a 5 mm strip, 1.5 mm between turns
    strip = LineString(np.c_[r * np.cos(t), r * np.sin(t)]).buffer(2.5, 2, cap_style="flat")
    assert len(strip.exterior.coords) - 1 > 64
    piece = make_piece("spiral", np.asarray(strip.exterior.coords)[:-1])
    assert len(piece.outline_mm) <= 64 and piece.polygon.is_valid
    moved = shapely.affinity.translate(strip, -strip.centroid.x, -strip.centroid.y)
    assert piece.polygon.exterior.hausdorff_distance(moved.exterior) <= 1.0  # even resampling: 1.9 mm


def test_the_command_line_takes_the_complex_set() -> None:
    from grasper import cli_types

    assert cli_types.pieces("complex") == "complex"
    assert cli_types.piece_sets("train,complex") == ("train", "complex")
