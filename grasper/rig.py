"""The rig a run drives: a camera and an arm line, simulated or real (design.md section 1).

Two rigs give the trial loop the same three things, and nothing else:

* ``camera.capture() -> (image, calibration)``: an overhead picture and the *nominal*
  calibration the planner believes;
* ``arm``: an :class:`~grasper.rtx.host.arm.RtxArm` on a serial line (a real port, or the
  line to the emulated controller: in-process, or its pseudo-terminal);
* ``score()``: on the simulated workcell only, the simulator's verdict on the trial, used
  to *score* it, never fed to learning (``None`` on a real arm: only the monitors tell).

The simulated rig is the only place that builds the MuJoCo workcell, the simulated
camera and the emulator; the planner side never sees them.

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

__all__ = ["Camera", "ImageFolderCamera", "Rig", "RigConfig", "Outcome", "Picture", "open_rig",
           "simulated_picture", "REST_OPENING_MM"]

logger = logging.getLogger(__name__)

REST_OPENING_MM = 0.0  # the gripper at rest: fully closed (see the module doc)
SIM_REPLY_TIMEOUT_S = 2.0  # s: the emulated controller's replies are never late


class Camera(Protocol):
    """An overhead camera: a picture and the nominal calibration the planner uses."""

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


class _SimCamera:
    """The simulated overhead camera looking at the current scene of the workcell.

    A scene's pixel noise is fixed by the workcell seed and the scene's index, so the
    same seeded scene gives the same picture in every run, whatever ran before it.
    """

    def __init__(self, camera: Any, world: Any, frame: int) -> None:
        self.camera, self.world, self.frame = camera, world, frame

    def capture(self) -> tuple[np.ndarray, CameraCalibration]:
        return self.camera.capture(self.world.piece_outlines_mm(), frame=self.frame)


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
        if isinstance(self.camera, _SimCamera):
            self.camera.frame = index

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


def _piece_pool(pieces: str, piece_size_mm: float) -> Any:
    from grasper.sim import load_pieces

    return pieces if pieces in ("train", "heldout", "complex") else load_pieces(pieces, size_mm=piece_size_mm)


@contextmanager
def open_rig(cfg: RigConfig, *, line: str = "in-process") -> Iterator[Rig]:
    """A real arm on `cfg.port` with an image folder, or the simulated workcell; at rest.

    On the simulated workcell the arm's serial line is `line`: ``"in-process"`` (the
    emulated controller in this process; the default) or ``"pty"`` (the same controller
    behind a pseudo-terminal, as ``grasper emulator --deterministic`` serves it).  Both
    carry the same bytes (tests/rtx/test_in_process.py); the pty costs two system calls
    and two thread hand-overs per command.
    """
    if cfg.port is not None:
        if cfg.images is None:
            raise ValueError("a real arm (`port`) needs camera images (`images` folder)")
        camera = ImageFolderCamera(cfg.images)
        with RtxArm.open(cfg.port, spacing_s=cfg.serial_spacing_s) as arm:
            arm.home()
            rig = Rig(arm, camera)
            rig.to_rest()
            yield rig
        return
    if line not in ("in-process", "pty"):
        raise ValueError(f"`line` must be 'in-process' or 'pty', got {line!r}")
    from grasper.rtx.emulator.in_process import InProcessLine
    from grasper.rtx.emulator.pty_port import RtxEmulator
    from grasper.sim import Workcell
    from grasper.sim.camera import OverheadCamera

    world = Workcell(cfg.seed, pieces=_piece_pool(cfg.pieces, cfg.piece_size_mm), clutter=cfg.clutter,
                     trial=cfg.first_trial)
    # the deterministic controller clock: one 8 ms frame of controller time per command, so
    # no wall-clock spacing is needed and the host counts time in commands (reproducible);
    # a reply is never late, so a long reply timeout only guards against a stalled machine
    emulator = InProcessLine(world.backend) if line == "in-process" else RtxEmulator(world.backend)
    with emulator:
        port = emulator if isinstance(emulator, InProcessLine) else emulator.port
        with RtxArm.open(port, spacing_s=0.0, clock="commands", reply_timeout_s=SIM_REPLY_TIMEOUT_S) as arm:
            arm.home()
            rig = Rig(arm, _SimCamera(OverheadCamera(cfg.seed), world, cfg.first_trial), world, emulator,
                      first_scene=cfg.first_trial)
            rig.to_rest()
            yield rig


@dataclass(frozen=True, slots=True)
class Picture:
    """One camera picture of a simulated scene, with what the scene was (for reports)."""

    image: np.ndarray
    calibration: CameraCalibration
    piece_names: tuple[str, ...]
    target_name: str


def simulated_picture(*, seed: int, trial: int, pieces: str = "train", clutter: str = "none",
                      piece_size_mm: float = 60.0) -> Picture:
    """The overhead picture of scene `trial` of simulated workcell `seed` (nothing moves)."""
    from grasper.sim import Workcell
    from grasper.sim.camera import OverheadCamera

    world = Workcell(seed, pieces=_piece_pool(pieces, piece_size_mm), clutter=clutter, trial=trial)
    image, calibration = OverheadCamera(seed).capture(world.piece_outlines_mm(), frame=trial)
    return Picture(image, calibration, tuple(world.piece_names), world.target_name)
