"""The simulated rig: the MuJoCo workcell, its overhead camera and the emulated RTX controller.

The only place the simulated rig is built (:func:`open_simulated_rig`); the trial loop
drives it through :class:`grasper.rig.Rig` exactly as it drives a real arm, so the
planner side sees only the image and the serial line.  :func:`simulated_picture` is one
scene's picture without moving anything (``grasper explain``).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from grasper.calibration import CameraCalibration
from grasper.rig import Rig, RigConfig
from grasper.rtx.host.arm import RtxArm

__all__ = ["SimCamera", "Picture", "open_simulated_rig", "simulated_picture", "simulated_world", "SIM_REPLY_TIMEOUT_S"]

SIM_REPLY_TIMEOUT_S = 2.0  # s: the emulated controller's replies are never late


class SimCamera:
    """The simulated overhead camera looking at the current scene of the workcell.

    A scene's pixel noise is fixed by the workcell seed and the scene's index, so the
    same seeded scene gives the same picture in every run, whatever ran before it.
    """

    def __init__(self, camera: Any, world: Any, frame: int) -> None:
        self.camera, self.world, self.frame = camera, world, frame

    def new_scene(self, index: int) -> None:
        self.frame = index

    def capture(self) -> tuple[np.ndarray, CameraCalibration]:
        return self.camera.capture(self.world.piece_outlines_mm(), frame=self.frame)

    def look_again(self) -> tuple[np.ndarray, CameraCalibration]:
        """The scene as it lies now (after a grasp put its piece back), with its own pixel noise."""
        return self.camera.capture(self.world.piece_outlines_mm(), frame=self.frame, view=1)


def _piece_pool(pieces: str, piece_size_mm: float) -> Any:
    from grasper.sim import load_pieces

    return pieces if pieces in ("train", "heldout", "complex") else load_pieces(pieces, size_mm=piece_size_mm)


@contextmanager
def open_simulated_rig(cfg: RigConfig, *, line: str = "in-process") -> Iterator[Rig]:
    """The simulated workcell of `cfg.seed`, homed and at rest.

    The arm's serial line is `line`: ``"in-process"`` (the emulated controller in this
    process; the default) or ``"pty"`` (the same controller behind a pseudo-terminal, as
    ``grasper emulator --deterministic`` serves it).  Both carry the same bytes
    (tests/rtx/test_in_process.py); the pty costs two system calls and two thread
    hand-overs per command.
    """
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
            rig = Rig(arm, SimCamera(OverheadCamera(cfg.seed), world, cfg.first_trial), world, emulator,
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


def simulated_world(*, seed: int, trial: int, pieces: str = "train", clutter: str = "none",
                    piece_size_mm: float = 60.0) -> Any:
    """The simulated workcell `seed` with scene `trial` laid out (a ``grasper.sim.Workcell``;
    the simulator's truth, for scoring and analysis)."""
    from grasper.sim import Workcell

    return Workcell(seed, pieces=_piece_pool(pieces, piece_size_mm), clutter=clutter, trial=trial)


def simulated_picture(*, seed: int, trial: int, pieces: str = "train", clutter: str = "none",
                      piece_size_mm: float = 60.0) -> Picture:
    """The overhead picture of scene `trial` of simulated workcell `seed` (nothing moves)."""
    from grasper.sim.camera import OverheadCamera

    world = simulated_world(seed=seed, trial=trial, pieces=pieces, clutter=clutter, piece_size_mm=piece_size_mm)
    image, calibration = OverheadCamera(seed).capture(world.piece_outlines_mm(), frame=trial)
    return Picture(image, calibration, tuple(world.piece_names), world.target_name)
