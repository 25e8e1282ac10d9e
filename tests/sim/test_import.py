"""Test (g): PNG silhouettes (either polarity) and JSON polygons become pieces; oversized is rejected."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from grasper.sim import (
    PieceRejectedError,
    SimError,
    load_piece_dir,
    piece_from_json,
    piece_from_png,
)
from grasper.sim.pieces import min_width_mm


def _l_png(path: Path, dark_on_light: bool) -> None:
    img = np.full((200, 300), 255 if dark_on_light else 0, np.uint8)
    fg = 0 if dark_on_light else 255
    cv2.rectangle(img, (40, 40), (240, 90), fg, -1)  # 200 x 50 px bar
    cv2.rectangle(img, (40, 40), (90, 170), fg, -1)  # 50 x 130 px leg: an L
    cv2.imwrite(str(path), img)


@pytest.mark.parametrize("dark_on_light", [True, False])
def test_g_png_silhouette_becomes_a_scaled_piece(tmp_path: Path, dark_on_light: bool) -> None:
    f = tmp_path / "ell.png"
    _l_png(f, dark_on_light)
    piece = piece_from_png(f, size_mm=60.0)
    assert piece.name == "ell"
    assert piece.size_mm == pytest.approx(60.0, abs=0.5)
    assert not piece.is_convex
    # the L covers 200*50 + 50*80 = 14000 px^2 of a 200-px-long box: scale 60/200 mm/px
    assert piece.polygon.area == pytest.approx(14000 * 0.3**2, rel=0.05)


def test_g_json_polygon_becomes_a_scaled_piece(tmp_path: Path) -> None:
    f = tmp_path / "tri.json"
    f.write_text(json.dumps({"name": "triangle", "outline": [[0, 0], [4, 0], [0, 3]]}))
    piece = piece_from_json(f, size_mm=50.0)
    assert piece.name == "triangle"
    assert piece.size_mm == pytest.approx(50.0, abs=0.01)
    assert piece.is_convex


def test_g_oversized_piece_is_rejected_with_its_name(tmp_path: Path) -> None:
    f = tmp_path / "disc.json"
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    f.write_text(json.dumps({"name": "big-disc", "outline": np.c_[np.cos(t), np.sin(t)].tolist()}))
    with pytest.raises(PieceRejectedError, match="big-disc") as err:
        piece_from_json(f, size_mm=100.0)
    assert isinstance(err.value, SimError) and isinstance(err.value, ValueError)
    assert "90 mm gripper" in str(err.value)
    assert min_width_mm(piece_from_json(f, size_mm=80.0).polygon) < 90.0  # same shape, fits


def test_g_long_thin_piece_fits_across_its_narrow_side(tmp_path: Path) -> None:
    f = tmp_path / "stick.json"
    f.write_text(json.dumps([[0, 0], [10, 0], [10, 1], [0, 1]]))
    piece = piece_from_json(f, size_mm=120.0)  # 120 mm long, 12 mm wide: fits crosswise
    assert piece.name == "stick"


def test_g_directory_loads_png_and_json_sorted(tmp_path: Path) -> None:
    _l_png(tmp_path / "b.png", True)
    (tmp_path / "a.json").write_text(json.dumps([[0, 0], [1, 0], [1, 1], [0, 1]]))
    (tmp_path / "notes.txt").write_text("ignored")
    assert [p.name for p in load_piece_dir(tmp_path)] == ["a", "b"]


def test_g_blank_image_is_rejected(tmp_path: Path) -> None:
    f = tmp_path / "blank.png"
    cv2.imwrite(str(f), np.zeros((50, 50), np.uint8))
    with pytest.raises(PieceRejectedError, match="blank"):
        piece_from_png(f)
