"""Worst-case bounds on the gripper-to-object error, for the guaranteed baseline.

Every uncertainty source of the workcell has a hard bound: perception's contract
(``SENSING_ERROR_MM`` + ``HAUSDORFF_LIMIT_MM``), the camera's truncated calibration
errors (``CameraNoise.*_bound*``) and the arm's Gaussian errors, which the simulator
clips at ``CLIP_SIGMAS`` (``grasper/sim/uncertainty.py``).  The bounds are summed
(the worst case: every error pointing the same way), so a plan that keeps every
clearance above :attr:`ErrorBound.total_mm` cannot stub or collide whatever the
workcell drew.  The guaranteed baseline is *given* these numbers; GRASPER never is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from grasper import workcell
from grasper.perception import HAUSDORFF_LIMIT_MM, SENSING_ERROR_MM
from grasper.sim.camera import CameraNoise
from grasper.sim.uncertainty import CLIP_SIGMAS, FRICTION_RANGE, REALISTIC, ArmUncertainty

__all__ = ["ErrorBound", "error_bound", "friction_angle_limit_deg", "REACH_MM"]

REACH_MM = workcell.GRIPPER_MAX_OPENING_MM / 2.0 + workcell.PAD_THICKNESS_MM  # farthest pad point from the grasp point along the closing axis, mm


@dataclass(frozen=True, slots=True)
class ErrorBound:
    """The parts of the worst-case gripper-to-object error at one place (mm / deg).

    Attributes:
        perception_mm: Sensed n-gon vs true outline (seen through the true camera).
        camera_offset_mm: Camera position error, both axes at their bound.
        camera_rotation_mm: Camera yaw bound times the distance from the camera axis.
        camera_scale_mm: Image-scale bound times the distance from the camera axis.
        arm_offset_mm: Shoulder and elbow encoder offsets, moved to the tip.
        arm_links_mm: Both link-length errors at their bound.
        arm_repeat_mm: Shoulder and elbow per-move errors, moved to the tip.
        gripper_mm: Opening error per side (gripper offset + repeat, halved).
        angle_deg: Closing-axis direction error: camera yaw + every joint's
            offset and repeat in the chain shoulder + elbow + yaw.
    """

    perception_mm: float
    camera_offset_mm: float
    camera_rotation_mm: float
    camera_scale_mm: float
    arm_offset_mm: float
    arm_links_mm: float
    arm_repeat_mm: float
    gripper_mm: float
    angle_deg: float

    @property
    def total_mm(self) -> float:
        """Bound on the position error of any pad point relative to the object, mm."""
        return (self.perception_mm + self.camera_offset_mm + self.camera_rotation_mm
                + self.camera_scale_mm + self.arm_offset_mm + self.arm_links_mm
                + self.arm_repeat_mm + self.gripper_mm)


def error_bound(
    x_mm: float,
    y_mm: float,
    camera: CameraNoise | None = None,
    arm: ArmUncertainty = REALISTIC,
) -> ErrorBound:
    """The worst-case error for a grasp at table point ``(x_mm, y_mm)``.

    The camera's rotation and scale errors act about the camera axis (over the
    workspace centre), the shoulder's about the table origin; both are evaluated
    at the farthest pad point, ``REACH_MM`` beyond the grasp point.

    >>> round(error_bound(330.0, 0.0).total_mm, 2)
    15.8
    """
    cam = camera if camera is not None else CameraNoise()
    cx, cy = workcell.WORKSPACE_CENTER_MM
    r_cam = math.hypot(x_mm - cx, y_mm - cy) + REACH_MM
    r_tip = math.hypot(x_mm, y_mm) + REACH_MM
    link2 = workcell.LINK2_MM
    off, rep = arm.offset_sigma, arm.repeat_sigma
    k = CLIP_SIGMAS
    return ErrorBound(
        perception_mm=SENSING_ERROR_MM + HAUSDORFF_LIMIT_MM,
        camera_offset_mm=math.hypot(cam.offset_bound_mm, cam.offset_bound_mm),
        camera_rotation_mm=r_cam * math.radians(cam.rotation_bound_deg),
        camera_scale_mm=r_cam * cam.scale_bound,
        arm_offset_mm=k * (r_tip * math.radians(off["shoulder"]) + link2 * math.radians(off["elbow"])),
        arm_links_mm=2.0 * k * arm.link_sigma_mm,
        arm_repeat_mm=k * (r_tip * math.radians(rep["shoulder"]) + link2 * math.radians(rep["elbow"])),
        gripper_mm=k * (off["gripper"] + rep["gripper"]) / 2.0,
        angle_deg=cam.rotation_bound_deg
        + k * sum(off[j] + rep[j] for j in ("shoulder", "elbow", "yaw")),
    )


def friction_angle_limit_deg(mu_min: float = FRICTION_RANGE[0]) -> float:
    """Largest face angle two flat pads can hold with friction ``mu_min``: 2 atan(mu), deg.

    >>> round(friction_angle_limit_deg(0.35), 1)
    38.6
    """
    if not mu_min > 0.0:
        raise ValueError(f"`mu_min` must be > 0, got {mu_min!r}")
    return math.degrees(2.0 * math.atan(mu_min))
