"""The rig a run drives: a camera and an arm line, simulated or real (design.md section 1).

Two rigs give the trial loop the same three things, and nothing else:

* ``camera.capture() -> (image, calibration)``: an overhead picture and the *nominal*
  calibration the planner believes;
* ``arm``: an :class:`~grasper.rtx.host.arm.RtxArm` on a serial line (a real port, or the
  line to the emulated controller: in-process, or its pseudo-terminal);
* ``score()``: on the simulated workcell only, the simulator's verdict on the trial, used
  to *score* it, never fed to learning (``None`` on a real arm: only the monitors tell).

This module is planner side: it defines the rig and the rest state and opens a real arm
(:func:`open_real_rig`), and never imports the simulator (design.md, "the wall").  The
simulated rig is built by :mod:`grasper.sim.rig`, the only place that makes the MuJoCo
workcell, the simulated camera and the emulated controller; the trial loop chooses one
(:func:`grasper.experiment.open_rig`).

The rest state
--------------
Every trial starts from the same **rest state**, the one a real cell leaves between
grasps: *the arm parked out of the camera's view with the gripper closed* (nothing
held).  :meth:`Rig.to_rest` brings the arm there after every trial, whatever happened
(a success, a violated expectation, an error), for every planner:

1. rise to the safe height if below it (never lower: a lifted piece is dropped from
   where it is),
2. open fully (release whatever is held),
3. park out of the camera's view (``RtxArm.park``, just above the safe height),
4. close the gripper fully.

So nothing a trial does after a violation (the back-off, the recovery from an error)
reaches the next plan: the next plan reads the gripper encoder at rest (closed,
``REST_OPENING_MM`` within the encoder's noise), which is the paper's Figure 6 case
(the gripper open less than the minimum the surround goal needs).  With learning off,
a scene's plan is therefore the initial theory's plan for that scene, whatever came
before.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import cv2
import numpy as np

from grasper.calibration import CameraCalibration
from grasper.errors import PerceptionError
from grasper.rtx.host.arm import RtxArm
from grasper.workcell import GRIPPER_MAX_OPENING_MM, SAFE_HEIGHT_MM

__all__ = ["Camera", "ImageFolderCamera", "Rig", "RigConfig", "Outcome", "open_real_rig", "REST_OPENING_MM"]

logger = logging.getLogger(__name__)

REST_OPENING_MM = 0.0  # the gripper at rest: fully closed (see the module doc)


class Camera(Protocol):
    """An overhead camera: a picture and the nominal calibration the planner uses.

    A camera may also have ``new_scene(index)``, told which scene it looks at next, and
    ``look_again()``, another picture of the scene as it is now (a live camera; frames
    recorded for the trials have none).
    """

    def capture(self) -> tuple[np.ndarray, CameraCalibration]: ...


@dataclass(frozen=True, slots=True)
class Outcome:
    """The simulator's score of one trial (design.md section 3, "Scoring")."""

    success: bool
    reason: str


@dataclass(frozen=True, slots=True)
class RigConfig:
    """What a rig is built from: a real port and image folder, or a simulated workcell."""

    seed: int = 1
    pieces: str = "train"
    piece_size_mm: float = 60.0
    clutter: str = "none"
    port: str | None = None
    images: Path | None = None
    first_trial: int = 0
    serial_spacing_s: float = 0.008  # command spacing on a real port (the RTX's 8 ms rule)

    @property
    def workcell(self) -> str:
        """The workcell's name in what it learns about itself (:mod:`grasper.hand_eye`): its
        arm's port, or the simulated workcell's seed."""
        return f"rtx {self.port}" if self.port is not None else f"simulated workcell {self.seed}"


class ImageFolderCamera:
    """A real camera stand-in: frames from a folder, in name order (a frame grabber writes them)."""

    def __init__(self, folder: Path) -> None:
        folder = Path(folder)
        if not folder.is_dir():
            raise PerceptionError(f"camera image folder {folder} does not exist")
        self.frames = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".png", ".pgm", ".jpg"))
        if not self.frames:
            raise PerceptionError(f"no camera images (.png/.pgm/.jpg) in {folder}")
        self.i = 0

    def capture(self) -> tuple[np.ndarray, CameraCalibration]:
        path = self.frames[self.i % len(self.frames)]
        self.i += 1
        img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        if img is None:
            raise PerceptionError(f"cannot read camera image {path}")
        return img, CameraCalibration.nominal()


@dataclass(slots=True)
class Rig:
    """What a run drives: the arm and the camera, and on the simulated workcell its world."""

    arm: RtxArm
    camera: Camera
    world: Any = None
    emulator: Any = None
    first_scene: int = 0  # the scene the simulated world was built with
    used: bool = False  # a scene was set up since the rig opened

    def new_scene(self, index: int) -> None:
        """Scene `index` of the seeded sequence (the simulated world is set up afresh)."""
        if self.world is not None and (self.used or index != self.first_scene):
            self.world.reset(index)
            self.emulator.attach(self.world.backend)
        self.used = True
        new_scene = getattr(self.camera, "new_scene", None)
        if callable(new_scene):
            new_scene(index)

    def scene(self, index: int) -> tuple[str, dict[str, Any]]:
        """The target's name and the scene's description, for the trial record."""
        if self.world is None:
            return f"frame{index}", {}
        return self.world.target_name, {"pieces": list(self.world.piece_names)}

    def physics_s(self) -> float | None:
        """Wall time the simulator has spent on physics since the rig opened (None on a real arm)."""
        return None if self.emulator is None else float(self.emulator.stats.physics_s)

    def score(self) -> Outcome | None:
        """The simulator's verdict on the trial (None on a real arm)."""
        if self.world is None:
            return None
        o = self.world.score()
        return Outcome(bool(o.success), str(o.reason))

    def put_back(self, z_mm: float, width_mm: float, max_force: int) -> None:
        """Lower what the pads hold back to the table (the tips to ``z_mm``, where it was
        grasped), release it to ``width_mm`` and rise to the safe height: the piece lies
        where the pads centred it.

        Raises:
            ArmError: the arm could not do it (the line or the arm is at fault).
        """
        self.arm.descend(z_mm, max_force=max_force)
        self.arm.open_to(min(max(width_mm, 0.0), GRIPPER_MAX_OPENING_MM))
        self.arm.lift(SAFE_HEIGHT_MM)

    @property
    def can_look_again(self) -> bool:
        """Whether the camera can take another picture of the scene as it is now."""
        return callable(getattr(self.camera, "look_again", None))

    def look_again(self) -> tuple[np.ndarray, CameraCalibration] | None:
        """Another picture of the scene as it is now; None if the camera cannot take one."""
        return self.camera.look_again() if self.can_look_again else None  # type: ignore[attr-defined]

    def to_rest(self) -> None:
        """Bring the arm to the rest state of the module doc (rise, open, park, close).

        Raises:
            ArmError: the arm could not get there (the line or the arm is at fault).
        """
        arm = self.arm
        if arm.pose().z_mm < SAFE_HEIGHT_MM:
            arm.lift(SAFE_HEIGHT_MM)
        arm.open_to(GRIPPER_MAX_OPENING_MM)
        arm.park()
        arm.close()

    def recover(self) -> None:
        """After an error inside a trial: the rest state if the arm can get there.

        Raises:
            GrasperError: only one that ends runs (``ends_run``: the line is gone).
        """
        try:
            self.to_rest()
        except Exception as err:  # noqa: BLE001 - the trial's error is already recorded
            if getattr(err, "ends_run", False):
                raise
            logger.warning("could not bring the arm back to rest: %s: %s", type(err).__name__, err)


@contextmanager
def open_real_rig(cfg: RigConfig) -> Iterator[Rig]:
    """A real arm on `cfg.port` with camera frames from `cfg.images`, homed and at rest."""
    if cfg.port is None or cfg.images is None:
        raise ValueError("a real arm needs its port (`port`) and camera images (`images` folder)")
    camera = ImageFolderCamera(cfg.images)
    with RtxArm.open(cfg.port, spacing_s=cfg.serial_spacing_s) as arm:
        arm.home()
        rig = Rig(arm, camera)
        rig.to_rest()
        yield rig
