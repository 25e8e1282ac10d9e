"""Scripted joint-level moves for tests and the benchmark (never used by the planner).

A nominal analytic 2-link IK puts the finger tips at table-frame points; ``move`` ramps
setpoints through an :class:`ArmBackend` in emulator-like ticks; ``grasp_trial`` runs the
paper's sequence approach, descend, close, lift, hold.  The planner side has its own
kinematics in ``grasper/rtx/host/kinematics.py``; this one exists so that the simulator can
be exercised on its own.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.sim.arm_model import JOINT_RANGE
from grasper.workcell import LINK1_MM, LINK2_MM, SAFE_HEIGHT_MM, ZED_TOP_TIP_HEIGHT_MM

__all__ = ["TICK_S", "ik", "move", "hold", "Trace", "grasp_trial"]

TICK_S = 0.008  # the RTX's 8 ms servo tick
DESCEND_SPEED_MM_S = 30.0
CLOSE_SPEED_MM_S = 60.0
LIFT_TIME_S = 0.5
APPROACH_SPEED_DEG_S = 60.0
Monitor = Callable[[ArmBackend], None]


def ik(x_mm: float, y_mm: float, tip_height_mm: float, angle_deg: float) -> dict[str, float]:
    """Nominal joint values that put the tips at (x, y, height) with the closing axis at angle.

    Elbow-positive solution; the yaw is chosen among angle and angle + 180 deg (the gripper is
    symmetric) to lie in range and nearest zero.

    >>> j = ik(507.0, 0.0, 10.0, 0.0); round(j["elbow"], 6), round(j["zed"], 6)
    (0.0, -310.0)
    """
    r2 = x_mm * x_mm + y_mm * y_mm
    c = (r2 - LINK1_MM**2 - LINK2_MM**2) / (2 * LINK1_MM * LINK2_MM)
    if not -1.0 <= c <= 1.0:
        raise ValueError(f"point ({x_mm}, {y_mm}) mm is out of reach")
    elbow = math.acos(c)
    shoulder = math.atan2(y_mm, x_mm) - math.atan2(
        LINK2_MM * math.sin(elbow), LINK1_MM + LINK2_MM * math.cos(elbow)
    )
    s_deg, e_deg = math.degrees(shoulder), math.degrees(elbow)
    lo, hi = JOINT_RANGE["yaw"]
    cands = []
    for a in (angle_deg, angle_deg + 180.0):
        y = (a - s_deg - e_deg + 180.0) % 360.0 - 180.0
        cands.extend(v for v in (y - 360.0, y, y + 360.0) if lo <= v <= hi)
    yaw = min(cands, key=abs)
    return {"zed": tip_height_mm - ZED_TOP_TIP_HEIGHT_MM, "shoulder": s_deg, "elbow": e_deg, "yaw": yaw}


def move(
    arm: ArmBackend,
    current: dict[str, float],
    targets: Mapping[str, float],
    speed: Mapping[str, float],
    monitor: Monitor | None = None,
    tick_s: float = TICK_S,
) -> None:
    """Ramp setpoints from `current` to `targets` at `speed` (units/s); updates `current`."""
    start = {j: current[j] for j in targets}
    duration = max((abs(targets[j] - start[j]) / speed[j] for j in targets), default=0.0)
    n = max(1, math.ceil(duration / tick_s))
    for k in range(1, n + 1):
        for j, v in targets.items():
            arm.set_setpoint(j, start[j] + (v - start[j]) * k / n)
        arm.step(tick_s)
        if monitor is not None:
            monitor(arm)
    current.update(targets)


def hold(arm: ArmBackend, seconds: float, monitor: Monitor | None = None, tick_s: float = TICK_S) -> None:
    """Keep every setpoint and advance `seconds`."""
    for _ in range(max(1, round(seconds / tick_s))):
        arm.step(tick_s)
        if monitor is not None:
            monitor(arm)


@dataclass(frozen=True, slots=True)
class Trace:
    """What a scripted grasp saw through the encoders (mm, drive fraction)."""

    descend_tip_mm: float  # tip height at the end of the descent (nominal: 320 + zed reading)
    descend_effort: float  # largest zed effort during the descent
    closed_opening_mm: float  # gripper reading after closing
    lifted_opening_mm: float  # gripper reading after the lift and hold


def grasp_trial(
    arm: ArmBackend,
    current: dict[str, float],
    x_mm: float,
    y_mm: float,
    angle_deg: float,
    opening_mm: float,
    descend_to_mm: float = 1.0,
    lift_mm: float = 30.0,
    hold_s: float = 1.0,
    monitor: Monitor | None = None,
    stop_after_descent: bool = False,
) -> Trace:
    """Approach above (x, y), open, descend, close, lift, hold.  `current` holds the setpoints.

    With `stop_after_descent` the trial ends after the descent (as an executor would after a
    stall); the opening fields then hold the readings at that point.
    """
    above = ik(x_mm, y_mm, SAFE_HEIGHT_MM, angle_deg)
    joints = {j: abs(above[j] - current[j]) for j in ("shoulder", "elbow", "yaw")}
    rate = {j: max(APPROACH_SPEED_DEG_S, v / 1.0) for j, v in joints.items()}  # <= ~1 s
    move(arm, current, {"zed": above["zed"]}, {"zed": 150.0}, monitor)
    move(arm, current, {k: above[k] for k in rate}, rate, monitor)
    move(arm, current, {"gripper": opening_mm}, {"gripper": 90.0}, monitor)
    hold(arm, 0.1, monitor)
    peak = [0.0]

    def watch(a: ArmBackend) -> None:
        peak[0] = max(peak[0], a.effort("zed"))
        if monitor is not None:
            monitor(a)

    move(arm, current, {"zed": descend_to_mm - ZED_TOP_TIP_HEIGHT_MM}, {"zed": DESCEND_SPEED_MM_S}, watch)
    hold(arm, 0.1, watch)
    tip = ZED_TOP_TIP_HEIGHT_MM + arm.position("zed")
    if stop_after_descent:
        return Trace(tip, peak[0], arm.position("gripper"), arm.position("gripper"))
    move(arm, current, {"gripper": 0.0}, {"gripper": CLOSE_SPEED_MM_S}, monitor)
    hold(arm, 0.2, monitor)
    closed = arm.position("gripper")
    up = current["zed"] + lift_mm
    move(arm, current, {"zed": up}, {"zed": lift_mm / LIFT_TIME_S}, monitor)
    hold(arm, hold_s, monitor)
    return Trace(tip, peak[0], closed, arm.position("gripper"))
