"""``Workcell``: the simulated workcell the experiment runner uses (interfaces.md section 5).

One ``Workcell(seed)`` is one installation: its calibration errors (joint offsets, link
lengths) and its pieces' friction are fixed by `seed`.  Each trial gets a fresh scene
(``reset(trial)``), settled at rest with the arm parked, and a fresh ``backend`` for the
emulator to ``attach``.  Everything here is ground truth, for the camera model and the
scorer only; the planner sees the world through the image and the serial line.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from grasper.sim import probe
from grasper.sim.arm_model import PARK_POSE
from grasper.sim.backend import MujocoArm
from grasper.sim.pieces import PieceShape
from grasper.sim.scene import Scene, make_scene
from grasper.sim.scripted import hold, move
from grasper.sim.shapes import piece_set
from grasper.sim.uncertainty import (
    REALISTIC,
    ArmUncertainty,
    RepeatabilityNoise,
    draw_workcell_errors,
)
from grasper.sim.world import build_world, piece_body_name

__all__ = ["Workcell", "PiecePose", "Outcome", "GripReport"]

Outcome = probe.Outcome
GripReport = probe.GripReport
logger = logging.getLogger(__name__)

SETTLE_S = 0.3  # simulated time for pieces to come to rest before a trial
_PARK_SPEED = {"zed": 150.0, "shoulder": 60.0, "elbow": 60.0, "yaw": 120.0, "gripper": 90.0}


@dataclass(frozen=True, slots=True)
class PiecePose:
    """True pose of a piece's centroid: table frame, mm / deg."""

    x_mm: float
    y_mm: float
    z_mm: float  # height of the body origin (mid-thickness) above the table
    yaw_deg: float
    tilt_deg: float  # angle between the piece normal and vertical


class Workcell:
    """A seeded simulated workcell: true arm errors, a scene, a MuJoCo arm backend."""

    def __init__(
        self,
        seed: int,
        pieces: str | Sequence[PieceShape] = "train",
        clutter: str = "none",
        trial: int = 0,
        uncertainty: ArmUncertainty = REALISTIC,
        scene: Scene | None = None,
    ) -> None:
        """
        Args:
            seed: the workcell (calibration errors, friction of each piece).
            pieces: ``"train"``, ``"heldout"``, ``"complex"`` or a sequence of pieces to draw scenes from.
            clutter: ``"none"``, ``"low"`` or ``"high"`` (grasper.sim.scene.CLUTTER).
            trial: index of the first trial (scene and per-move noise streams).
            uncertainty: arm error magnitudes; ``grasper.sim.uncertainty.NONE`` for a perfect arm.
            scene: an explicit scene instead of a drawn one (tests).
        """
        self.seed = seed
        self.pool = piece_set(pieces) if isinstance(pieces, str) else tuple(pieces)
        self.clutter = clutter
        self.uncertainty = uncertainty
        self.errors = draw_workcell_errors(seed, uncertainty)
        self.reset(trial, scene)

    # -- lifecycle -------------------------------------------------------------------------
    def reset(self, trial: int, scene: Scene | None = None, target: PieceShape | None = None) -> None:
        """New scene for `trial` (same workcell), settled, arm parked; replaces ``backend``."""
        self.trial = trial
        self.scene = scene or make_scene(_mix(self.seed, trial), self.pool, self.clutter, target)
        self.model = build_world(self.scene.placements, self.errors)
        self.data = mujoco.MjData(self.model)
        noise = RepeatabilityNoise(_mix(self.seed, trial), self.uncertainty)
        self._backend = MujocoArm(self.model, self.data, self.errors, noise)
        self._setpoints = {j: v + self.errors.joint_offsets[j] for j, v in PARK_POSE.items()}
        self._backend.teleport(self._setpoints)
        hold(self._backend, SETTLE_S)
        self._names = tuple(pl.piece.name for pl in self.scene.placements)
        self._bodies = [self.model.body(piece_body_name(i)).id for i in range(len(self._names))]
        self._geoms = [
            {g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] == b} for b in self._bodies
        ]
        self._rest_z = [float(self.data.xpos[b][2]) for b in self._bodies]
        self._pads = (self.model.geom("pad_a").id, self.model.geom("pad_b").id)
        logger.info("workcell %d trial %d: %d pieces, target %s", self.seed, trial, len(self._names), self.target_name)

    def park(self) -> None:
        """Drive the arm (ramped, through the backend) up and out of the camera's view."""
        cur = {j: self._backend.setpoint(j) for j in PARK_POSE}
        move(self._backend, cur, {"zed": PARK_POSE["zed"] + self.errors.joint_offsets["zed"]}, _PARK_SPEED)
        rest = {j: v + self.errors.joint_offsets[j] for j, v in PARK_POSE.items() if j != "zed"}
        move(self._backend, cur, rest, _PARK_SPEED)
        hold(self._backend, 0.2)

    # -- interfaces.md section 5 ----------------------------------------------------------
    @property
    def backend(self) -> MujocoArm:
        """The ArmBackend the emulator drives (new after each ``reset``)."""
        return self._backend

    @property
    def target_name(self) -> str:
        """The piece the trial is about (placed nearest the workspace centre)."""
        return self._names[self.scene.target]

    @property
    def piece_names(self) -> tuple[str, ...]:
        return self._names

    def piece_outlines_mm(self) -> list[npt.NDArray[np.float64]]:
        """True outlines of all pieces at their current poses: (N, 2) mm, table frame."""
        out = []
        for i, pl in enumerate(self.scene.placements):
            pose = self.piece_pose(self._names[i])
            a = math.radians(pose.yaw_deg)
            rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
            out.append(pl.piece.outline_array() @ rot.T + [pose.x_mm, pose.y_mm])
        return out

    def score(self) -> Outcome:
        """Success = target >= 20 mm above its rest height and touched by both pads."""
        i = self.scene.target
        lift = (float(self.data.xpos[self._bodies[i]][2]) - self._rest_z[i]) * 1000.0
        touching = [bool(probe.pad_contacts(self.model, self.data, p, self._geoms[i])) for p in self._pads]
        held = all(touching)
        if lift >= probe.SUCCESS_LIFT_MM and held:
            reason = "held"
        elif held:
            reason = f"between the fingers but lifted only {lift:.1f} mm"
        elif lift >= probe.SUCCESS_LIFT_MM:
            reason = f"lifted {lift:.1f} mm but not between the fingers"
        elif any(touching):
            reason = "touched by one pad only (not held)"
        else:
            reason = "not held (dropped, squeezed out or never grasped)"
        return Outcome(lift >= probe.SUCCESS_LIFT_MM and held, lift, held, reason)

    # -- named ground-truth accessors ------------------------------------------------------
    def gripper_opening_m(self) -> float:
        """True distance between the pad inner faces (m)."""
        return self._backend.true_position("gripper") / 1000.0

    def piece_pose(self, name: str) -> PiecePose:
        b = self._bodies[self._index(name)]
        x, y, z = self.data.xpos[b]
        mat = self.data.xmat[b].reshape(3, 3)
        yaw = math.degrees(math.atan2(mat[1, 0], mat[0, 0]))
        tilt = math.degrees(math.acos(min(1.0, abs(float(mat[2, 2])))))
        return PiecePose(float(x) * 1000.0, float(y) * 1000.0, float(z) * 1000.0, yaw, tilt)

    def piece_friction(self, name: str) -> float:
        return self.scene.placements[self._index(name)].friction

    def tip_position_mm(self) -> tuple[float, float, float]:
        """True position of the gripper centre at pad-bottom height: table frame, mm."""
        x, y, z = self.data.body("hand").xpos
        return float(x) * 1000.0, float(y) * 1000.0, float(z) * 1000.0

    def grip_report(self, name: str | None = None) -> GripReport:
        """Friction-cone margin of the pads on `name` (default the target)."""
        i = self._index(name) if name is not None else self.scene.target
        return probe.grip_report(self.model, self.data, self._pads, self._geoms[i], self.piece_friction(self._names[i]))

    def max_penetration_mm(self) -> float:
        """Deepest current contact penetration anywhere in the workcell (mm)."""
        return probe.max_penetration_mm(self.model, self.data)

    def _index(self, name: str) -> int:
        try:
            return self._names.index(name)
        except ValueError:
            raise ValueError(f"`name` must be one of {self._names}, got {name!r}") from None


def _mix(seed: int, trial: int) -> int:
    """One integer stream id per (workcell, trial)."""
    return (seed * 1_000_003 + trial) & 0x7FFFFFFF
