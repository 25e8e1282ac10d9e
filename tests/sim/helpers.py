"""Shared helpers for the simulator tests: explicit scenes and scripted grasps."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Polygon

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.sim import Workcell
from grasper.sim.pieces import PieceShape, make_piece
from grasper.sim.scene import Scene
from grasper.sim.scripted import Trace, grasp_trial
from grasper.sim.uncertainty import NONE, ArmUncertainty
from grasper.sim.world import Placement

CENTRE = (330.0, 0.0)  # mm, the workspace centre


def rect(name: str = "rect", length_mm: float = 40.0, width_mm: float = 30.0) -> PieceShape:
    """A rectangle, `length_mm` along its x axis, `width_mm` along y."""
    a, b = length_mm / 2, width_mm / 2
    return make_piece(name, [(-a, -b), (a, -b), (a, b), (-a, b)])


def wedge(angle_deg: float, name: str = "wedge") -> tuple[PieceShape, tuple[float, float]]:
    """physics.md section 2's trapezoid: legs converging toward +x at total `angle_deg`.

    Half-width 15 mm at x = 0 (the gripper centre line), back at x = -25 mm, front cut where
    the half-width is 3 mm.  Returns the piece and where x = 0, y = 0 of the original
    drawing lies in the piece frame (the piece is re-centred on its centroid).
    """
    t = math.tan(math.radians(angle_deg) / 2)
    back = 15.0 + 25.0 * t
    front_x = (15.0 - 3.0) / t if t > 0 else 25.0
    front_x = min(front_x, 25.0)
    front = 15.0 - front_x * t
    pts = [(-25.0, -back), (front_x, -front), (front_x, front), (-25.0, back)]
    c = Polygon(pts).centroid
    return make_piece(name, pts), (-c.x, -c.y)


def cell(
    placements: Sequence[tuple[PieceShape, float, float, float, float]],
    uncertainty: ArmUncertainty = NONE,
    seed: int = 0,
) -> Workcell:
    """A workcell with explicit (piece, x_mm, y_mm, yaw_deg, friction) placements; target first."""
    pls = tuple(Placement(p, x, y, yaw, mu) for p, x, y, yaw, mu in placements)
    return Workcell(seed, pieces=[pl.piece for pl in pls], uncertainty=uncertainty, scene=Scene(pls, 0))


def setpoints(arm: ArmBackend) -> dict[str, float]:
    return {j: arm.setpoint(j) for j in ("zed", "shoulder", "elbow", "yaw", "gripper")}  # type: ignore[attr-defined]


@dataclass
class Watch:
    """Per-tick monitor: deepest penetration and the arm trajectory."""

    wc: Workcell
    penetration_mm: float = 0.0
    trajectory: list[np.ndarray] = field(default_factory=list)

    def __call__(self, arm: ArmBackend) -> None:
        self.penetration_mm = max(self.penetration_mm, self.wc.max_penetration_mm())
        self.trajectory.append(self.wc.data.qpos.copy())


def grasp(wc: Workcell, x: float, y: float, angle: float, opening: float, **kw: float | bool) -> tuple[Trace, Watch]:
    watch = Watch(wc)
    trace = grasp_trial(wc.backend, setpoints(wc.backend), x, y, angle, opening, monitor=watch, **kw)  # type: ignore[arg-type]
    return trace, watch


def warnings(wc: Workcell) -> dict[str, int]:
    """MuJoCo warnings raised so far in the workcell's data (empty when clean)."""
    import mujoco

    return {
        mujoco.mjtWarning(i).name: int(w.number)
        for i, w in enumerate(wc.data.warning)
        if i < int(mujoco.mjtWarning.mjNWARNING) and w.number > 0
    }
