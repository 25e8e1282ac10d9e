"""Nominal SCARA kinematics of the RTX: table-frame finger-tip pose <-> joints <-> counts.

Uses only the *nominal* geometry of :mod:`grasper.workcell` (the planner never knows the
true one).  Conventions (shared with ``grasper/sim/arm_model.py``):

* the finger tips hang straight below the wrist (yaw) axis, at height
  ``ZED_TOP_TIP_HEIGHT_MM + zed_mm`` above the table;
* shoulder angle from the table x axis, elbow relative to the upper arm, yaw hinge relative
  to the lower arm, all counter-clockwise seen from above;
* gripper angle (closing-axis direction in the table frame) = shoulder + elbow + yaw.
  A parallel gripper makes angle and angle + 180 the same grasp; :func:`inverse` picks the
  one (and the elbow branch) that is within the joint limits and nearest the current pose.
* yaw motor coupling: motor deg = hinge deg + elbow deg / 2 (rtx-protocol.md section 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from grasper.rtx.errors import JointLimitError, ReachError
from grasper.rtx.joints import (
    ELBOW_COUNTS_PER_DEG,
    MOTORS,
    SHOULDER_COUNTS_PER_DEG,
    YAW_COUNTS_PER_DEG,
    ZED_COUNTS_PER_MM,
    check_targets,
)
from grasper.workcell import LINK1_MM, LINK2_MM, ZED_TOP_TIP_HEIGHT_MM

__all__ = [
    "JointAngles", "TablePose", "forward", "inverse", "to_counts", "from_counts",
    "REACH_MIN_MM", "REACH_MAX_MM", "tip_height_mm", "zed_counts_for_height",
]

REACH_MAX_MM = LINK1_MM + LINK2_MM - 5.0  # keep 5 mm off the straight-arm singularity
REACH_MIN_MM = 130.0  # elbow folded to about its +151 deg limit
ANGLE_EPS_DEG = 1e-9


@dataclass(frozen=True, slots=True)
class JointAngles:
    """Physical joint values: zed mm (0 top, negative down), angles in degrees."""

    zed_mm: float
    shoulder_deg: float
    elbow_deg: float
    yaw_deg: float  # the hinge, relative to the lower arm


@dataclass(frozen=True, slots=True)
class TablePose:
    """Finger-tip centre in the table frame (mm) and gripper closing-axis angle (deg)."""

    x_mm: float
    y_mm: float
    z_mm: float
    angle_deg: float


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def tip_height_mm(zed_mm: float) -> float:
    """Finger-tip height above the table for a zed position."""
    return ZED_TOP_TIP_HEIGHT_MM + zed_mm


def zed_counts_for_height(z_mm: float) -> int:
    """Zed counts that put the tips at height `z_mm` (nominal)."""
    return round((z_mm - ZED_TOP_TIP_HEIGHT_MM) * ZED_COUNTS_PER_MM)


def forward(j: JointAngles) -> TablePose:
    """Nominal finger-tip pose of joint values.

    >>> p = forward(JointAngles(0.0, 0.0, 0.0, 0.0)); round(p.x_mm, 6), p.z_mm, p.angle_deg
    (507.0, 320.0, 0.0)
    """
    s = math.radians(j.shoulder_deg)
    se = math.radians(j.shoulder_deg + j.elbow_deg)
    x = LINK1_MM * math.cos(s) + LINK2_MM * math.cos(se)
    y = LINK1_MM * math.sin(s) + LINK2_MM * math.sin(se)
    angle = _wrap(j.shoulder_deg + j.elbow_deg + j.yaw_deg)
    return TablePose(x, y, tip_height_mm(j.zed_mm), angle)


def to_counts(j: JointAngles) -> dict[str, int]:
    """Motor counts of joint values (applies the yaw-elbow coupling)."""
    return {
        "zed": round(j.zed_mm * ZED_COUNTS_PER_MM),
        "shoulder": round(j.shoulder_deg * SHOULDER_COUNTS_PER_DEG),
        "elbow": round(j.elbow_deg * ELBOW_COUNTS_PER_DEG),
        "yaw": round((j.yaw_deg + j.elbow_deg / 2.0) * YAW_COUNTS_PER_DEG),
    }


def from_counts(counts: dict[str, float]) -> JointAngles:
    """Joint values of motor counts (undoes the yaw-elbow coupling)."""
    elbow = counts["elbow"] / ELBOW_COUNTS_PER_DEG
    return JointAngles(
        counts["zed"] / ZED_COUNTS_PER_MM,
        counts["shoulder"] / SHOULDER_COUNTS_PER_DEG,
        elbow,
        counts["yaw"] / YAW_COUNTS_PER_DEG - elbow / 2.0,
    )


def _check_workspace(pose: TablePose) -> float:
    r = math.hypot(pose.x_mm, pose.y_mm)
    if not all(math.isfinite(v) for v in (pose.x_mm, pose.y_mm, pose.z_mm, pose.angle_deg)):
        raise ReachError(f"non-finite target {pose}")
    if not REACH_MIN_MM <= r <= REACH_MAX_MM:
        raise ReachError(
            f"target ({pose.x_mm:.1f}, {pose.y_mm:.1f}) mm is {r:.1f} mm from the shoulder axis, "
            f"outside the reach {REACH_MIN_MM:.0f}..{REACH_MAX_MM:.0f} mm"
        )
    top = ZED_TOP_TIP_HEIGHT_MM
    bottom = top + MOTORS["zed"].min_counts / ZED_COUNTS_PER_MM
    if not max(0.0, bottom) <= pose.z_mm <= top:
        raise ReachError(f"tip height {pose.z_mm:.1f} mm outside 0..{top:.0f} mm")
    return r


def inverse(pose: TablePose, current: JointAngles | None = None) -> JointAngles:
    """Joint values putting the tips at `pose`; raises :class:`ReachError`.

    Workspace checks come first (reach annulus, tip height between the table and the top of
    zed travel), then each of the (elbow branch) x (angle, angle + 180) solutions is checked
    against the joint count limits; the one nearest `current` (or with the smallest |yaw|)
    wins.

    >>> j = inverse(TablePose(330.0, 0.0, 40.0, 90.0)); round(forward(j).angle_deg, 6)
    90.0
    """
    r = _check_workspace(pose)
    half = math.degrees(math.acos(min(1.0, r / (LINK1_MM + LINK2_MM))))
    phi = math.degrees(math.atan2(pose.y_mm, pose.x_mm))
    zed = pose.z_mm - ZED_TOP_TIP_HEIGHT_MM
    options: list[tuple[float, JointAngles]] = []
    for elbow in (2.0 * half, -2.0 * half):
        shoulder = phi - elbow / 2.0
        for angle in (pose.angle_deg, pose.angle_deg + 180.0):
            yaw = _wrap(angle - shoulder - elbow)
            j = JointAngles(zed, shoulder, elbow, yaw)
            try:
                check_targets(to_counts(j), None)
            except JointLimitError:
                continue
            options.append((_cost(j, current), j))
    if not options:
        raise ReachError(f"no solution within the joint limits for {pose}")
    return min(options, key=lambda o: o[0])[1]


def _cost(j: JointAngles, current: JointAngles | None) -> float:
    if current is None:
        return abs(j.yaw_deg) + 1e-3 * abs(j.elbow_deg - 90.0)
    return (abs(j.shoulder_deg - current.shoulder_deg) + abs(j.elbow_deg - current.elbow_deg)
            + abs(j.yaw_deg - current.yaw_deg))
