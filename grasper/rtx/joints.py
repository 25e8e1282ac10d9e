"""The RTX's motors: where they sit on the IPs, counts per unit, count limits.

Shared by the driver (limits, conversions), the planner-side kinematics and the emulator
(which converts counts to the physical units of :mod:`grasper.rtx.emulator.arm_backend`).  All
numbers are from rtx-protocol.md section 6; choices where the sources conflict:

* zed: 3.75 counts/mm; count limits -3303 .. 0 (the most conservative documented bottom,
  the UvA shell constraint; the mechanism travels to -3478).
* gripper: counts = -30 + 13.667 * mm (UvA ``umicmds``, LAB42), limits -30 .. 1200, i.e.
  0 .. 90 mm; gripper count 0 is 30 counts open from fully closed, as UvA homing defines it.
* yaw: the motor is coupled to the elbow: motor deg = hinge deg + elbow deg / 2, so the yaw
  count limits are +-1071 + E/3 (E the elbow counts); the hinge itself spans +-110 deg.
* wrist1/wrist2 are the differential wrist on IP0: W1 = 13.487 (pitch + roll),
  W2 = 13.487 (pitch - roll); GRASPER keeps them at 0/0 (hand pointing down) after homing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from grasper.rtx.errors import JointLimitError

__all__ = [
    "MotorSpec",
    "MOTORS",
    "ARM_MOTORS",
    "motor_at",
    "ZED_COUNTS_PER_MM",
    "SHOULDER_COUNTS_PER_DEG",
    "ELBOW_COUNTS_PER_DEG",
    "YAW_COUNTS_PER_DEG",
    "WRIST_COUNTS_PER_DEG",
    "GRIPPER_COUNTS_PER_MM",
    "GRIPPER_ZERO_COUNTS",
    "YAW_HALF_RANGE_COUNTS",
    "yaw_limits",
    "check_targets",
    "gripper_counts",
    "gripper_mm",
]

ZED_COUNTS_PER_MM = 3.75  # counts per mm of zed travel
SHOULDER_COUNTS_PER_DEG = 29.221  # counts per degree
ELBOW_COUNTS_PER_DEG = 14.611  # counts per degree
YAW_COUNTS_PER_DEG = 9.740  # counts per degree of yaw motor
WRIST_COUNTS_PER_DEG = 13.487  # counts per degree of (pitch +- roll)
GRIPPER_COUNTS_PER_MM = 13.667  # counts per mm of opening
GRIPPER_ZERO_COUNTS = -30  # counts at opening 0 mm (fully closed)
YAW_HALF_RANGE_COUNTS = 1071  # yaw limit half-width around E/3, counts
WRIST_SUM_RANGE = (-2642, 108)  # W1 + W2 limits, counts
WRIST_DIFF_RANGE = (-3560, 4882)  # W1 - W2 limits, counts


@dataclass(frozen=True, slots=True)
class MotorSpec:
    """One motor: its IP and controller, counts per physical unit, count limits."""

    name: str
    ip: int
    ctl: int
    counts_per_unit: float
    min_counts: int
    max_counts: int

    def __post_init__(self) -> None:
        if self.ip not in (0, 1) or not 0 <= self.ctl <= 4:
            raise ValueError(f"bad IP/controller for {self.name}: {self.ip}/{self.ctl}")


MOTORS: dict[str, MotorSpec] = {
    m.name: m
    for m in (
        MotorSpec("elbow", 1, 0, ELBOW_COUNTS_PER_DEG, -2630, 2206),
        MotorSpec("shoulder", 1, 1, SHOULDER_COUNTS_PER_DEG, -2630, 2630),
        MotorSpec("zed", 1, 2, ZED_COUNTS_PER_MM, -3303, 0),
        MotorSpec("yaw", 1, 3, YAW_COUNTS_PER_DEG, -1071 - 877, 1071 + 735),  # widest; see yaw_limits
        MotorSpec("gripper", 1, 4, GRIPPER_COUNTS_PER_MM, GRIPPER_ZERO_COUNTS, 1200),
        MotorSpec("wrist1", 0, 2, WRIST_COUNTS_PER_DEG, -4000, 4000),
        MotorSpec("wrist2", 0, 3, WRIST_COUNTS_PER_DEG, -4000, 4000),
    )
}
ARM_MOTORS: tuple[str, ...] = ("elbow", "shoulder", "zed", "yaw", "gripper")  # the IP1 axes


def motor_at(ip: int, ctl: int) -> MotorSpec | None:
    """The motor on controller `ctl` of IP `ip`, or None for an unused controller."""
    for m in MOTORS.values():
        if m.ip == ip and m.ctl == ctl:
            return m
    return None


def yaw_limits(elbow_counts: float) -> tuple[float, float]:
    """Yaw motor count limits given the elbow counts (the hinge range shifted by E/3).

    >>> yaw_limits(0)
    (-1071.0, 1071.0)
    >>> round(yaw_limits(-2630)[0], 3)
    -1947.667
    """
    shift = elbow_counts / 3.0
    return (-YAW_HALF_RANGE_COUNTS + shift, YAW_HALF_RANGE_COUNTS + shift)


def check_targets(targets: Mapping[str, int], elbow_counts: float | None) -> None:
    """Refuse targets outside the joint limits (raises :class:`JointLimitError`).

    Args:
        targets: motor name -> target counts.
        elbow_counts: the elbow position the yaw target will be paired with when the batch
            does not move the elbow; None means unknown, so the yaw must fit every elbow.
    """
    for name, value in targets.items():
        spec = MOTORS.get(name)
        if spec is None:
            raise JointLimitError(f"unknown motor {name!r}")
        if not spec.min_counts <= value <= spec.max_counts:
            raise JointLimitError(
                f"{name} target {value} counts outside [{spec.min_counts}, {spec.max_counts}]"
            )
    if "yaw" in targets:
        elbow = targets.get("elbow", elbow_counts)
        if elbow is None:
            lo, hi = yaw_limits(MOTORS["elbow"].max_counts)[0], yaw_limits(MOTORS["elbow"].min_counts)[1]
        else:
            lo, hi = yaw_limits(elbow)
        if not lo <= targets["yaw"] <= hi:
            raise JointLimitError(
                f"yaw target {targets['yaw']} counts outside [{lo:.0f}, {hi:.0f}] for elbow {elbow}"
            )
    if "wrist1" in targets or "wrist2" in targets:
        w1, w2 = targets.get("wrist1", 0), targets.get("wrist2", 0)
        if not (WRIST_SUM_RANGE[0] <= w1 + w2 <= WRIST_SUM_RANGE[1]
                and WRIST_DIFF_RANGE[0] <= w1 - w2 <= WRIST_DIFF_RANGE[1]):
            raise JointLimitError(f"wrist targets {w1}/{w2} counts outside the differential limits")


def gripper_counts(opening_mm: float) -> int:
    """Gripper counts for an opening (nominal scale).

    >>> gripper_counts(0.0), gripper_counts(90.0)
    (-30, 1200)
    """
    return round(GRIPPER_ZERO_COUNTS + GRIPPER_COUNTS_PER_MM * opening_mm)


def gripper_mm(counts: float) -> float:
    """Opening in mm for gripper counts (nominal scale).

    >>> round(gripper_mm(-30), 6)
    0.0
    """
    return (counts - GRIPPER_ZERO_COUNTS) / GRIPPER_COUNTS_PER_MM
