"""The put-back look on the simulated workcell: physics centres the piece, the looks agree.

Seed 4's camera sits 2.5 mm off along x (its drawn calibration error, at the 2.5-sigma
clip), so the offset the looks fit must point the same way; the arm's own offsets add to
it, so only the sign and a loose size are checked against the camera's truth.  A run
with learning off takes no look and writes nothing.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from grasper.experiment import RunConfig, run_trials
from grasper.hand_eye import LOOK_SD_MM, HandEye
from grasper.kb import KnowledgeBase

SEED = 4
TRIALS = 10


@pytest.fixture(scope="module")
def learned(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    kb_dir = tmp_path_factory.mktemp("hand_eye") / "kb"
    kb_dir.mkdir()
    cfg = RunConfig(trials=TRIALS, seed=SEED, kb_dir=kb_dir, fresh=True, clutter="high", progress=False)
    return cfg, run_trials(cfg)


def test_every_grasp_that_held_is_followed_by_a_look(learned) -> None:  # type: ignore[no-untyped-def]
    _, result = learned
    held = [r for r in result.records if r.plan and r.violation is None]
    assert held, "the seeded run should hold at least one grasp"
    assert all(r.hand_eye is not None for r in held)
    assert all(r.hand_eye is None for r in result.records if r.violation is not None or not r.plan)
    seen = [r.hand_eye for r in held if r.hand_eye.get("look_mm") is not None]
    assert len(seen) >= 0.8 * len(held), "the piece put back should be seen where it was grasped"


def test_the_looks_agree_and_point_where_the_camera_is_off(learned) -> None:  # type: ignore[no-untyped-def]
    from grasper.sim.camera import OverheadCamera

    cfg, _ = learned
    eye = HandEye(KnowledgeBase(cfg.kb_dir), cfg.rig().workcell)
    assert eye.fit.used >= 4
    u = np.array([(math.cos(math.radians(k.axis_deg)), math.sin(math.radians(k.axis_deg))) for k in eye.looks])
    residual = np.array([k.offset_mm for k in eye.looks]) + u @ [eye.fit.dx_mm, eye.fit.dy_mm]
    assert float(np.sqrt(np.mean(residual**2))) < 2 * LOOK_SD_MM  # the pads really centre the piece
    cam = OverheadCamera(SEED).errors
    assert cam.dx_mm > 2.0  # what the docstring says of this seed
    fit = np.array([eye.fit.dx_mm, eye.fit.dy_mm])
    assert fit @ [cam.dx_mm, cam.dy_mm] > 0 and np.linalg.norm(fit - [cam.dx_mm, cam.dy_mm]) < 3.0


def test_later_scenes_are_planned_in_the_arm_frame(learned) -> None:  # type: ignore[no-untyped-def]
    _, result = learned
    applied = [r.hand_eye["applied_mm"] for r in result.records if r.hand_eye and "applied_mm" in r.hand_eye]
    assert applied[0] == [0.0, 0.0]  # a fresh KB knows no offset
    assert any(a != [0.0, 0.0] for a in applied[1:])


def test_learning_off_takes_no_look(tmp_path: Path) -> None:
    cfg = RunConfig(trials=3, seed=SEED, kb_dir=tmp_path, fresh=True, learn=False, clutter="high", progress=False)
    result = run_trials(cfg)
    assert all(r.hand_eye is None for r in result.records)
    assert not (tmp_path / "hand_eye.pl").exists()


def test_explain_plans_the_scene_as_a_trial_would(learned) -> None:  # type: ignore[no-untyped-def]
    from grasper.experiment import explain_scene

    cfg, _ = learned
    eye = HandEye(KnowledgeBase(cfg.kb_dir), cfg.rig().workcell)
    text = explain_scene(seed=SEED, trial=TRIALS, kb_dir=cfg.kb_dir, clutter="high")
    assert f"hand-eye offset of {cfg.rig().workcell}: ({eye.fit.dx_mm:.2f}, {eye.fit.dy_mm:.2f}) mm" in text
