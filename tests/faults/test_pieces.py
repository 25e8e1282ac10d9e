"""Requirement 5: a user's pieces: what a piece outline cannot represent is refused by name.

Before, a random-noise PNG became a 48-vertex piece, holes and extra blobs were dropped
without a word, a piece covering most of the border swapped places with the ground, and
JSON coordinates of 1e300 raised a traceback.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import cv2
import numpy as np
import pytest

from grasper.cli import main
from grasper.sim import PieceRejectedError, piece_from_json, piece_from_png
from tests.faults.conftest import learned_bytes


def _canvas(dark_on_light: bool = True) -> tuple[np.ndarray, int]:
    return np.full((200, 200), 255 if dark_on_light else 0, np.uint8), 0 if dark_on_light else 255


def noise(_: Path) -> np.ndarray:
    return np.random.default_rng(5).integers(0, 256, (200, 200), dtype=np.uint8)


def salt(_: Path) -> np.ndarray:
    img = np.full((200, 200), 255, np.uint8)
    img[np.random.default_rng(6).random((200, 200)) < 0.08] = 0
    img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = 255
    return img


def holed(_: Path) -> np.ndarray:
    img, fg = _canvas()
    cv2.rectangle(img, (40, 40), (160, 160), fg, -1)
    cv2.circle(img, (100, 100), 20, 255 - fg, -1)
    return img


def two_blobs(_: Path) -> np.ndarray:
    img, fg = _canvas()
    cv2.rectangle(img, (20, 20), (90, 90), fg, -1)
    cv2.circle(img, (150, 150), 25, fg, -1)
    return img


def covers_the_border(_: Path) -> np.ndarray:
    img = np.zeros((200, 200), np.uint8)  # a dark piece over most of the picture ...
    cv2.rectangle(img, (120, 0), (199, 70), 255, -1)  # ... with light ground in one corner
    return img


def touches_the_edge(_: Path) -> np.ndarray:
    img, fg = _canvas()
    cv2.rectangle(img, (0, 60), (120, 140), fg, -1)
    return img


def uniform(_: Path) -> np.ndarray:
    return np.full((100, 100), 128, np.uint8)


PNG_CASES = [
    ("noise", noise, "border is not the ground"),
    ("salt-noise", salt, "looks like noise"),
    ("holed", holed, "hole(s)"),
    ("two-blobs", two_blobs, "separate blobs"),
    ("covers-the-border", covers_the_border, "border is not the ground"),
    ("touches-the-edge", touches_the_edge, "touches the edge"),
    ("uniform", uniform, "uniform"),
]


@pytest.mark.parametrize(("name", "make", "says"), PNG_CASES, ids=[c[0] for c in PNG_CASES])
def test_a_silhouette_an_outline_cannot_represent_is_refused_by_name(tmp_path: Path, name: str,
                                                                     make: object, says: str) -> None:
    f = tmp_path / f"{name}.png"
    cv2.imwrite(str(f), make(f))  # type: ignore[operator]
    with pytest.raises(PieceRejectedError) as info:
        piece_from_png(f)
    assert str(info.value).startswith(f"piece {name!r}: ") and says in str(info.value), str(info.value)


def test_specks_and_pinholes_are_dropped_with_a_warning_naming_the_piece(
        tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    img, fg = _canvas()
    cv2.rectangle(img, (40, 40), (160, 160), fg, -1)
    img[100, 100] = 255  # a pinhole
    img[10, 180] = fg    # a speck of dust
    f = tmp_path / "dusty.png"
    cv2.imwrite(str(f), img)
    with caplog.at_level(logging.WARNING, logger="grasper.sim.importers"):
        piece = piece_from_png(f, size_mm=60.0)
    assert piece.name == "dusty" and len(piece.outline_mm) == 4
    messages = [r.getMessage() for r in caplog.records]
    assert any("piece 'dusty': dropped 1 speck" in m for m in messages), messages
    assert any("piece 'dusty': filled 1 pinhole" in m for m in messages), messages


def test_a_huge_png_is_refused_from_its_header(tmp_path: Path) -> None:
    f = tmp_path / "bomb.png"
    header = b"\x89PNG\r\n\x1a\n" + b"\x00\x00\x00\rIHDR" + (100_000).to_bytes(4, "big") * 2
    f.write_bytes(header + b"\x08\x00\x00\x00\x00" + b"\x00" * 64)
    with pytest.raises(PieceRejectedError, match=r"piece 'bomb': the image has 10000000000 pixels"):
        piece_from_png(f)


def test_a_file_that_is_not_an_image_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "text.png"
    f.write_text("not a picture")
    with pytest.raises(PieceRejectedError, match="piece 'text': cannot read image"):
        piece_from_png(f)


JSON_CASES = [
    ("huge-coordinates", {"outline": [[0, 0], [1e300, 0], [0, 1e300]]}, "finite and at most 1e+09"),
    ("infinite", '{"outline": [[0, 0], [Infinity, 0], [0, 1]]}', "finite and at most"),
    ("not-a-number", '{"outline": [[0, 0], [NaN, 0], [0, 1]]}', "finite and at most"),
    ("big-integer", '{"outline": [[0, 0], [1' + "0" * 400 + ', 0], [0, 1]]}', "finite and at most"),
    ("two-points", {"outline": [[0, 0], [1, 1]]}, "3 to 10000"),
    ("text-coordinates", {"outline": [["a", "b"], [1, 0], [0, 1]]}, "[x, y] number pairs"),
    ("three-numbers", {"outline": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}, "[x, y] number pairs"),
    ("booleans", {"outline": [[True, False], [1, 0], [0, 1]]}, "[x, y] number pairs"),
    ("no-outline", {"shape": []}, "no 'outline' list"),
    ("outline-not-a-list", {"outline": "square"}, "list of 3 to"),
    ("name-not-text", {"name": ["x"], "outline": [[0, 0], [1, 0], [0, 1]]}, "\"name\" field"),
    ("collinear", {"outline": [[0, 0], [1, 1], [2, 2]]}, "no area"),
    ("deeply-nested", "[" * 100_000 + "]" * 100_000, "cannot read"),
    ("not-json", "{outline: [0, 0]}", "cannot read"),
]


@pytest.mark.parametrize(("name", "doc", "says"), JSON_CASES, ids=[c[0] for c in JSON_CASES])
def test_a_bad_polygon_file_is_refused_by_name(tmp_path: Path, name: str, doc: object, says: str) -> None:
    f = tmp_path / f"{name}.json"
    f.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    with pytest.raises(PieceRejectedError) as info:
        piece_from_json(f)
    assert str(info.value).startswith(f"piece {name!r}: ") and says in str(info.value), str(info.value)


@pytest.mark.parametrize("make", [noise, holed], ids=["noise", "holed"])
def test_trials_with_such_a_piece_stop_before_the_first_trial(learned_kb: Path, tmp_path: Path, make: object,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "pieces"
    folder.mkdir()
    cv2.imwrite(str(folder / "mine.png"), make(folder))  # type: ignore[operator]
    before = learned_bytes(learned_kb)
    code = main(["trials", "--kb", str(learned_kb), "--pieces", str(folder), "--no-progress"])
    out, err = capsys.readouterr()
    assert code == 2 and "grasper: piece 'mine': " in err and "Traceback" not in err
    assert "success by window" not in out
    assert learned_bytes(learned_kb) == before
