"""The table-frame arm API the executor uses (docs/interfaces.md section 3).

::

    with RtxArm.open(port_or_url, spacing_s=0.008) as arm:
        arm.home(); arm.park()
        arm.move_to(x_mm, y_mm, z_mm, angle_deg)      # workspace + IK checks first
        arm.open_to(width_mm)
        t = arm.descend(z_mm, max_force=60)           # Trace; stalled on contact
        t = arm.close(max_force=60)                   # until the fingers stall
        t = arm.lift(z_mm); t = arm.hold(seconds); arm.release()

Every operator returns a :class:`~grasper.rtx.trace.Trace`.  Heights are finger-tip
heights above the table, from the zed encoder (CURRENT_POSITION - CP_ERROR) through the
nominal kinematics; forces are CURRENT_FORCE in MAX_FORCE units.  Descent stall rule:
the zed motor status shows ERROR_LIMIT or RESET, or CURRENT_FORCE reaches
``STALL_FORCE_FRACTION`` x max_force, or the height stops changing for
``NO_MOTION_POLLS`` polls short of the target; the arm is then DEAD_STOPped on both IPs.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from typing import Any

from grasper.rtx.errors import ReachError
from grasper.rtx.host import homing
from grasper.rtx.host.driver import DriverConfig, RtxDriver
from grasper.rtx.host.kinematics import (
    JointAngles,
    TablePose,
    from_counts,
    inverse,
    tip_height_mm,
    to_counts,
)
from grasper.rtx.host.trace import Sample, Trace
from grasper.rtx.joints import MOTORS, gripper_counts, gripper_mm
from grasper.rtx.protocol import Param, Status
from grasper.workcell import GRIPPER_MAX_OPENING_MM, SAFE_HEIGHT_MM, ZED_TOP_TIP_HEIGHT_MM

__all__ = ["RtxArm", "ArmConfig", "PARK_JOINTS"]

logger = logging.getLogger(__name__)

STALL_FORCE_FRACTION = 0.8  # CURRENT_FORCE / MAX_FORCE that counts as a stall
NO_MOTION_POLLS = 6  # polls without height change (short of the target) = stall
NO_MOTION_MM = 0.2
HEIGHT_TOLERANCE_MM = 1.0  # target reached
CLOSED_TOLERANCE_MM = 1.0  # closing ended this near fully closed = nothing gripped
PARK_HEIGHT_MM = SAFE_HEIGHT_MM + 20.0  # tip height at rest, mm: just above the travel height
# Parked out of the camera's view (wrist near (-43, 488) mm, the links clear of the view
# too), and low: nothing but the workspace's pieces lies on the table, so the arm need not
# rise to the top of its travel to get there (280 mm less zed travel each way per trial).
PARK_JOINTS = JointAngles(PARK_HEIGHT_MM - ZED_TOP_TIP_HEIGHT_MM, 80.0, 30.0, 0.0)


@dataclass(frozen=True, slots=True)
class ArmConfig:
    """Speeds (mm/s, deg/s at the joint) and drive limits (MAX_FORCE units) of the operators."""

    travel_speed: dict[str, float] | None = None  # motor -> counts/s top speed for moves
    descent_mm_s: float = 30.0
    lift_mm_s: float = 60.0
    gripper_mm_s: float = 45.0  # closing (the squeeze)
    open_mm_s: float = 67.0  # opening, in free air: 2/3 of the gripper's top speed
    travel_max_force: int = 60
    open_max_force: int = 50
    grip_error_limit: int = 2000  # so a squeezed gripper keeps squeezing
    default_error_limit: int = 500
    op_timeout_s: float = 60.0
    max_polls: int = 5000


# free-space moves: 2/3 of the joints' top speeds (90, 90, 180 deg/s), the zed at 107 mm/s
TRAVEL_COUNTS_PER_S = {"zed": 400.0, "shoulder": 1750.0, "elbow": 875.0, "yaw": 1170.0}
SPEED_UNIT_COUNTS_PER_S = 10.0  # the emulator's SPEED scale (axis.SPEED_COUNTS_PER_S)


class RtxArm:
    """Finger-tip moves and monitored grasp operators over an :class:`RtxDriver`."""

    def __init__(self, driver: RtxDriver, config: ArmConfig | None = None) -> None:
        self.drv = driver
        self.config = config or ArmConfig()
        self.joints: JointAngles | None = None  # last commanded (nominal) joints
        self._opening_mm = 0.0
        self._open_width_mm = GRIPPER_MAX_OPENING_MM
        self._params: dict[tuple[str, Param], int] = {}
        self._last = Sample(0.0, math.nan, 0, 0.0)  # last readings, carried into samples

    @classmethod
    def open(cls, port: Any, *, config: ArmConfig | None = None,
             driver_config: DriverConfig | None = None, **link_options: Any) -> RtxArm:
        """Open the port (path, pyserial URL or open port); options go to LinkConfig."""
        return cls(RtxDriver.open(port, config=driver_config, **link_options), config)

    @property
    def opening_mm(self) -> float:
        """The gripper opening last read from its encoder (mm)."""
        return self._opening_mm

    def disconnect(self) -> None:
        """Close the serial port (``close`` is the gripper operator)."""
        self.drv.close()

    def __enter__(self) -> RtxArm:
        return self

    def __exit__(self, *exc: object) -> None:
        self.disconnect()

    # -- helpers --------------------------------------------------------------------------
    def _param(self, motor: str, code: Param, value: int) -> None:
        if self._params.get((motor, code)) != value:
            self.drv.write_param(motor, code, value)
            self._params[(motor, code)] = value

    def _speed(self, motor: str, counts_per_s: float) -> None:
        self._param(motor, Param.SPEED, max(1, math.ceil(counts_per_s / SPEED_UNIT_COUNTS_PER_S)))

    def _move_joints(self, target: dict[str, int]) -> None:
        """Coordinated move: speeds scaled so all joints arrive together."""
        cur = self.drv.targets
        top = self.config.travel_speed or TRAVEL_COUNTS_PER_S
        dist = {m: abs(v - cur.get(m, v)) for m, v in target.items()}
        t = max([d / top.get(m, 600.0) for m, d in dist.items()] + [1e-3])
        for m, d in dist.items():
            self._speed(m, max(d / t, SPEED_UNIT_COUNTS_PER_S))
        self.drv.move(target)

    def _sample(self, t0: float, zed: bool, grip: bool, last: Sample | None) -> Sample:
        d = self.drv
        prev = last or self._last
        height, force, opening, grip_force = prev.height_mm, prev.force, prev.opening_mm, prev.grip_force
        if zed:
            height = tip_height_mm(d.actual("zed") / MOTORS["zed"].counts_per_unit)
            force = d.force("zed")
        if grip:
            opening = gripper_mm(d.actual("gripper"))
            grip_force = d.force("gripper")
            self._opening_mm = opening
        self._last = Sample(d.link.elapsed_s() - t0, height, force, opening, grip_force)
        return self._last

    def _trace(self, op: str, samples: list[Sample], stalled: bool, reason: str,
               before: float, t0: float) -> Trace:
        final = self._sample(t0, True, True, samples[-1] if samples else None)
        if samples and final.t_s < samples[-1].t_s:
            final = replace(final, t_s=samples[-1].t_s)
        return Trace(op, tuple(samples), stalled, reason, before, final.height_mm,
                     final.force, final.opening_mm)

    # -- setup ----------------------------------------------------------------------------
    def home(self) -> None:
        """Home all axes (rtx-protocol.md section 8); the arm ends near zed top, joints 0."""
        homing.home(self.drv)
        self._params.clear()
        self.joints = from_counts({m: self.drv.targets[m] for m in ("zed", "shoulder", "elbow", "yaw")})
        self._opening_mm = gripper_mm(self.drv.targets["gripper"])

    def park(self) -> Trace:
        """The arm out of the camera's view (PARK_JOINTS), rising first if it is lower."""
        return self._to_joints("park", PARK_JOINTS)

    def _to_joints(self, op: str, j: JointAngles) -> Trace:
        t0, before = self.drv.link.elapsed_s(), self._opening_mm
        counts = to_counts(j)
        cur_zed = self.drv.targets.get("zed", counts["zed"])
        self._param("zed", Param.MAX_FORCE, self.config.travel_max_force)
        if counts["zed"] > cur_zed:  # going up: rise first, then swing
            self._move_joints({"zed": counts["zed"]})
        arm = {k: counts[k] for k in ("shoulder", "elbow", "yaw")}
        self._move_joints(arm)
        if counts["zed"] <= cur_zed:
            self._move_joints({"zed": counts["zed"]})
        self.joints = j
        return self._trace(op, [], False, "target", before, t0)

    def pose(self) -> TablePose:
        """Nominal finger-tip pose from the encoders."""
        from grasper.rtx.host.kinematics import forward

        counts = {m: float(self.drv.actual(m)) for m in ("zed", "shoulder", "elbow", "yaw")}
        return forward(from_counts(counts))

    # -- operators ------------------------------------------------------------------------
    def move_to(self, x_mm: float, y_mm: float, z_mm: float, angle_deg: float) -> Trace:
        """Tips to (x, y, z) with the closing axis at angle; ReachError before any byte."""
        j = inverse(TablePose(x_mm, y_mm, z_mm, angle_deg), self.joints)
        return self._to_joints("move_to", j)

    def open_to(self, width_mm: float) -> Trace:
        """Set the gripper opening (0..90 mm)."""
        if not 0.0 <= width_mm <= GRIPPER_MAX_OPENING_MM:
            raise ReachError(f"opening {width_mm} mm outside 0..{GRIPPER_MAX_OPENING_MM:.0f} mm")
        t0, before = self.drv.link.elapsed_s(), self._opening_mm
        c = self.config
        self._param("gripper", Param.MAX_FORCE, c.open_max_force)
        self._param("gripper", Param.ERROR_LIMIT, c.default_error_limit)
        self._speed("gripper", c.open_mm_s * MOTORS["gripper"].counts_per_unit)
        self.drv.move({"gripper": gripper_counts(width_mm)})
        self._open_width_mm = width_mm
        return self._trace("open_to", [], False, "target", before, t0)

    def descend(self, z_mm: float, max_force: int = 60) -> Trace:
        """Lower the tips to height z, recording height and zed force, until there or stalled."""
        if not 0.0 <= z_mm <= ZED_TOP_TIP_HEIGHT_MM:
            raise ReachError(f"descent height {z_mm} mm outside 0..{ZED_TOP_TIP_HEIGHT_MM:.0f} mm")
        if self.joints is None:
            raise ReachError("descend before home/move_to: the arm's pose is unknown")
        target = to_counts(replace(self.joints, zed_mm=z_mm - ZED_TOP_TIP_HEIGHT_MM))["zed"]
        self._param("zed", Param.MAX_FORCE, int(max_force))
        self._speed("zed", self.config.descent_mm_s * MOTORS["zed"].counts_per_unit)
        t0, before = self.drv.link.elapsed_s(), self._opening_mm
        self.drv.move({"zed": target}, wait=False)
        samples, reason = self._watch_descent(t0, z_mm, max_force)
        stalled = reason != "target"
        if stalled:
            self.drv.stop("dead")
        trace = self._trace("descend", samples, stalled, reason, before, t0)
        if stalled and math.isfinite(trace.final_height_mm):  # the arm stays where it stopped
            zed_mm = min(max(trace.final_height_mm, z_mm), ZED_TOP_TIP_HEIGHT_MM) - ZED_TOP_TIP_HEIGHT_MM
        else:
            zed_mm = z_mm - ZED_TOP_TIP_HEIGHT_MM
        self.joints = replace(self.joints, zed_mm=zed_mm)
        return trace

    def _watch_descent(self, t0: float, z_mm: float, max_force: int) -> tuple[list[Sample], str]:
        samples: list[Sample] = []
        still, best = 0, math.inf
        for _ in range(self.config.max_polls):
            status = self.drv.motor_status("zed")
            s = self._sample(t0, True, False, samples[-1] if samples else None)
            samples.append(s)
            if status & (Status.ERROR_LIMIT | Status.RESET):
                return samples, "stall:status"
            if s.force >= STALL_FORCE_FRACTION * max_force:
                return samples, "stall:force"
            still = still + 1 if s.height_mm > best - NO_MOTION_MM else 0
            best = min(best, s.height_mm)
            if still >= NO_MOTION_POLLS and s.height_mm - z_mm > HEIGHT_TOLERANCE_MM:
                return samples, "stall:no-motion"
            if not status & Status.TASK_IN_PROGRESS:
                return samples, "target" if abs(s.height_mm - z_mm) <= HEIGHT_TOLERANCE_MM else "stall:short"
            if s.t_s > self.config.op_timeout_s:
                break
        return samples, "stall:timeout"

    def close(self, max_force: int = 60) -> Trace:
        """Close until the fingers stall (squeezing at max_force) or close fully."""
        c = self.config
        self._param("gripper", Param.MAX_FORCE, int(max_force))
        self._param("gripper", Param.ERROR_LIMIT, c.grip_error_limit)
        self._speed("gripper", c.gripper_mm_s * MOTORS["gripper"].counts_per_unit)
        t0, before = self.drv.link.elapsed_s(), self._opening_mm
        self.drv.move({"gripper": gripper_counts(0.0)}, wait=False)
        samples: list[Sample] = []
        for _ in range(c.max_polls):
            status = self.drv.motor_status("gripper")
            samples.append(self._sample(t0, False, True, samples[-1] if samples else None))
            if not status & Status.TASK_IN_PROGRESS or samples[-1].t_s > c.op_timeout_s:
                break
        trace = self._trace("close", samples, False, "settled", before, t0)
        stalled = trace.final_opening_mm > CLOSED_TOLERANCE_MM
        return replace(trace, stalled=stalled, reason="stall:fingers" if stalled else "closed")

    def lift(self, z_mm: float) -> Trace:
        """Raise the tips to height z, recording height, force and opening."""
        if not 0.0 <= z_mm <= ZED_TOP_TIP_HEIGHT_MM:
            raise ReachError(f"lift height {z_mm} mm outside 0..{ZED_TOP_TIP_HEIGHT_MM:.0f} mm")
        assert self.joints is not None
        target = to_counts(replace(self.joints, zed_mm=z_mm - ZED_TOP_TIP_HEIGHT_MM))["zed"]
        self._param("zed", Param.MAX_FORCE, self.config.travel_max_force)
        self._speed("zed", self.config.lift_mm_s * MOTORS["zed"].counts_per_unit)
        t0, before = self.drv.link.elapsed_s(), self._opening_mm
        self.drv.move({"zed": target}, wait=False)
        samples: list[Sample] = []
        for _ in range(self.config.max_polls):
            status = self.drv.motor_status("zed")
            samples.append(self._sample(t0, True, True, samples[-1] if samples else None))
            if not status & Status.TASK_IN_PROGRESS or samples[-1].t_s > self.config.op_timeout_s:
                break
        self.joints = replace(self.joints, zed_mm=z_mm - ZED_TOP_TIP_HEIGHT_MM)
        blocked = bool(self.drv.motor_status("zed") & (Status.ERROR_LIMIT | Status.RESET))
        return self._trace("lift", samples, blocked, "stall:status" if blocked else "target", before, t0)

    def hold(self, seconds: float) -> Trace:
        """Keep still for `seconds` of controller time, recording height, force, opening."""
        if not 0.0 <= seconds <= self.config.op_timeout_s:
            raise ValueError(f"seconds must be in 0..{self.config.op_timeout_s}, got {seconds}")
        t0, before = self.drv.link.elapsed_s(), self._opening_mm
        samples: list[Sample] = []
        while not samples or samples[-1].t_s < seconds:
            samples.append(self._sample(t0, True, True, samples[-1] if samples else None))
        return self._trace("hold", samples, False, "held", before, t0)

    def release(self) -> Trace:
        """Open to the width used before closing (fully open if none), normal drive limits."""
        return replace(self.open_to(self._open_width_mm), operator="release")
