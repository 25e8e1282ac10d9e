"""The hand-eye offset: its fit, the put-back measurement, the shift, and its file in the KB."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from grasper.errors import TheoryError
from grasper.hand_eye import (
    GATE_MM,
    WINDOW_LOOKS,
    Fit,
    HandEye,
    Look,
    fit_offset,
    put_back_offset,
    shifted,
)
from grasper.kb import KnowledgeBase
from grasper.perception.facts import ObjectFacts, PerceptionResult


@dataclass(frozen=True)
class Obj:
    name: str
    vertices_mm: tuple[tuple[float, float], ...]


def _rect(cx: float, cy: float, w: float = 40.0, h: float = 30.0) -> tuple[tuple[float, float], ...]:
    return ((cx - w / 2, cy - h / 2), (cx + w / 2, cy - h / 2), (cx + w / 2, cy + h / 2), (cx - w / 2, cy + h / 2))


def _looks(d: tuple[float, float], n: int, rng: np.random.Generator, noise: float = 0.4) -> list[Look]:
    out = []
    for i in range(n):
        a = float(rng.uniform(-90.0, 90.0))
        u = (math.cos(math.radians(a)), math.sin(math.radians(a)))
        out.append(Look(i, a, -(d[0] * u[0] + d[1] * u[1]) + float(rng.normal(0.0, noise))))
    return out


def test_no_look_is_no_offset() -> None:
    assert fit_offset([]) == Fit(0.0, 0.0, 0)


@pytest.mark.parametrize("d", [(3.9, 1.0), (-1.2, 2.5), (0.0, -4.0)])
def test_looks_along_several_axes_give_the_offset(d: tuple[float, float]) -> None:
    rng = np.random.default_rng(7)
    fit = fit_offset(_looks(d, 30, rng))
    assert math.hypot(fit.dx_mm - d[0], fit.dy_mm - d[1]) < 0.4
    assert fit.used == 30


def test_a_look_far_from_the_others_is_left_out() -> None:
    rng = np.random.default_rng(3)
    looks = _looks((2.0, -1.0), 20, rng)
    looks.insert(10, Look(99, 30.0, looks[0].offset_mm + 4 * GATE_MM))  # a piece that slid when released
    fit = fit_offset(looks)
    assert fit.used == 20
    assert math.hypot(fit.dx_mm - 2.0, fit.dy_mm + 1.0) < 0.4


def test_one_look_moves_only_its_own_axis() -> None:
    fit = fit_offset([Look(0, 0.0, -3.0)])
    assert fit.dx_mm > 2.0 and fit.dy_mm == pytest.approx(0.0, abs=1e-12)


def test_a_bad_look_is_refused() -> None:
    with pytest.raises(ValueError, match="finite"):
        Look(0, math.nan, 1.0)


def test_put_back_offset_is_the_band_centre_along_the_axis() -> None:
    piece = Obj("o1", _rect(102.0, 5.0))  # x from 82 to 122: centred 2 mm past x = 100
    assert put_back_offset([piece], 100.0, 5.0, 0.0) == pytest.approx(2.0)
    assert put_back_offset([piece], 100.0, 5.0, 180.0) == pytest.approx(-2.0)  # the axis the other way
    assert put_back_offset([piece], 102.0, 0.0, 90.0) == pytest.approx(5.0)     # along y: 5 mm up
    assert put_back_offset([piece], 300.0, 5.0, 0.0) is None                    # nothing there
    assert put_back_offset([piece], 102.0, 40.0, 0.0) is None                   # the band misses it
    assert put_back_offset([piece], 102.0, 25.0, 0.0) == pytest.approx(0.0)     # 5 mm off it, the band on it
    twin = Obj("o2", _rect(102.0, 20.0))                                        # two in the band: which?
    assert put_back_offset([piece, twin], 100.0, 12.5, 0.0) is None


def _seen(*verts: tuple[tuple[float, float], ...]) -> PerceptionResult:
    objs = tuple(ObjectFacts(f"o{i + 1}", v, np.array(v, dtype=float), 0.0, len(v)) for i, v in enumerate(verts))
    return PerceptionResult(objects=objs)


def test_shifted_moves_every_outline_and_contour() -> None:
    seen = _seen(_rect(0.0, 0.0), _rect(80.0, 0.0))
    moved = shifted(seen, 1.5, -2.0)
    for a, b in zip(seen.objects, moved.objects, strict=True):
        assert np.allclose(np.subtract(b.vertices_mm, a.vertices_mm), [1.5, -2.0])
        assert np.allclose(b.contour_mm - a.contour_mm, [1.5, -2.0])
        assert b.name == a.name
    assert shifted(seen, 0.0, 0.0) is seen


def test_looks_are_kept_in_the_kb_and_read_back(tmp_path: Path) -> None:
    kb = KnowledgeBase(tmp_path, fresh=True)
    eye = HandEye(kb, "cell A")
    rng = np.random.default_rng(1)
    for k in _looks((3.0, 1.0), 6, rng):
        a = math.radians(k.axis_deg)
        # a piece seen put back centred where the looks say, around the grasp point (200, 0)
        piece = _rect(200.0 + k.offset_mm * math.cos(a), k.offset_mm * math.sin(a))
        kept = eye.observe(k.trial, _seen(piece), 200.0, 0.0, k.axis_deg)
        assert kept["look_mm"] == pytest.approx(k.offset_mm, abs=0.05)
    text = (tmp_path / "hand_eye.pl").read_text(encoding="utf-8")
    assert "hand_eye_offset('cell A'" in text and text.count("hand_eye_look('cell A'") == 6
    again = HandEye(KnowledgeBase(tmp_path), "cell A")
    assert again.looks == eye.looks and again.fit == eye.fit
    assert again.fit.dx_mm > 2.0
    assert HandEye(KnowledgeBase(tmp_path), "cell B").fit == Fit()  # another workcell learned nothing


def test_the_window_keeps_the_latest_looks(tmp_path: Path) -> None:
    kb = KnowledgeBase(tmp_path, fresh=True)
    eye = HandEye(kb, "w")
    for i in range(WINDOW_LOOKS + 3):
        eye.observe(i, _seen(_rect(201.0, 0.0)), 200.0, 0.0, 0.0)
    assert len(eye.looks) == WINDOW_LOOKS and eye.looks[0].trial == 3
    assert HandEye(KnowledgeBase(tmp_path), "w").looks == eye.looks


def test_fresh_sets_the_hand_eye_file_aside(tmp_path: Path) -> None:
    kb = KnowledgeBase(tmp_path, fresh=True)
    HandEye(kb, "w").observe(0, _seen(_rect(201.0, 0.0)), 200.0, 0.0, 0.0)
    KnowledgeBase(tmp_path, fresh=True)
    assert list(tmp_path.glob("hand_eye.pl.bak-*"))
    assert HandEye(KnowledgeBase(tmp_path), "w").looks == []


@pytest.mark.parametrize("text", ["hand_eye_look(w, 1, 0.0, [).\n",          # not Prolog
                                  "hand_eye_look(w, one, 0.0, 1.0).\n",      # not a look
                                  "halt.\n"])                                 # not a hand-eye clause
def test_a_corrupt_hand_eye_file_is_a_clear_error_and_kept(tmp_path: Path, text: str) -> None:
    (tmp_path / "hand_eye.pl").write_text(text, encoding="utf-8")
    with pytest.raises(TheoryError, match="hand_eye.pl"):
        KnowledgeBase(tmp_path)
    kept = list(tmp_path.glob("hand_eye.pl.corrupt-*"))
    assert kept and kept[0].read_text(encoding="utf-8") == text
    assert HandEye(KnowledgeBase(tmp_path), "w").looks == []  # the next run starts without it


def test_doctests() -> None:
    import doctest

    from grasper import hand_eye

    assert doctest.testmod(hand_eye).failed == 0


def test_recorded_frames_cannot_look_again(tmp_path: Path) -> None:
    import cv2

    from grasper.rig import ImageFolderCamera, Rig

    cv2.imwrite(str(tmp_path / "0001.png"), np.full((40, 40), 200, dtype=np.uint8))
    rig = Rig(arm=None, camera=ImageFolderCamera(tmp_path))  # type: ignore[arg-type]
    assert not rig.can_look_again and rig.look_again() is None


def test_a_live_camera_looks_again() -> None:
    from grasper.rig import Rig
    from grasper.sim.rig import SimCamera, simulated_world

    class Cam:
        def capture(self, outlines, *, frame=None, view=0):  # type: ignore[no-untyped-def]
            return (frame, view), None

    world = simulated_world(seed=1, trial=0)
    rig = Rig(arm=None, camera=SimCamera(Cam(), world, 7))  # type: ignore[arg-type]
    assert rig.can_look_again and rig.look_again() == ((7, 1), None)  # the scene's second view
