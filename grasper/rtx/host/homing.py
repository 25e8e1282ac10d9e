"""Homing: drive each axis against its end stop, then write the reference positions.

The UvA sequence (rtx-protocol.md section 8, ``umi_init``; iLab agrees to one count):
link set-up with GO to both IPs, FREE_OFF to both; then zed up, gripper closed (and 30
counts back out), the wrist in four differential steps, shoulder forward, elbow and yaw in
reverse, each until its motor status shows 0x08 (axis reset = "hit the end stop"),
followed by DEFINE_HOME (and IP_DEFAULT) on both IPs.  Then the factory limit positions
are written as CURRENT_POSITION and every axis goes to its end position (zed -5 mm).

GRASPER addition: after elbow and yaw have both stalled, the yaw is driven in reverse once
more on its own, so that it rests on its stop *with the elbow already at its stop* (the
reference -1947 assumes both).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping

from grasper.rtx.errors import HomingError
from grasper.rtx.host.driver import RtxDriver
from grasper.rtx.joints import MOTORS
from grasper.rtx.protocol import Drive, Op, Param, Status

__all__ = ["home", "REFERENCE_COUNTS", "END_POSITION_COUNTS"]

logger = logging.getLogger(__name__)

REFERENCE_COUNTS: dict[str, int] = {  # CURRENT_POSITION at the end stops (UvA init.dat)
    "zed": 0, "shoulder": 2630, "elbow": -2629, "yaw": -1947,
    "wrist1": -3101, "wrist2": 459, "gripper": 0,
}
END_POSITION_COUNTS: dict[str, int] = {  # where homing leaves the arm
    "zed": -18, "shoulder": 0, "elbow": 0, "yaw": 0, "wrist1": 0, "wrist2": 0, "gripper": 0,
}
HOMING_POLLS = 6000  # motor-status polls per stage before giving up
GRIPPER_BACKOFF_COUNTS = 30
WRIST_STEPS: tuple[tuple[Drive, Drive], ...] = (
    (Drive.REVERSE, Drive.FORWARD), (Drive.REVERSE, Drive.REVERSE),
    (Drive.REVERSE, Drive.FORWARD), (Drive.REVERSE, Drive.REVERSE),
)


def _params(drv: RtxDriver, motor: str, **values: int) -> None:
    for name, v in values.items():
        drv.write_param(motor, Param[name.upper()], v)


def _until_stalled(drv: RtxDriver, drives: Mapping[str, Drive]) -> None:
    """Manual drive until every driven motor reports RESET, then stop (powered)."""
    drv.manual(drives)
    pending = set(drives)
    for _ in range(HOMING_POLLS):
        for motor in sorted(pending):
            if drv.motor_status(motor) & Status.RESET:
                pending.discard(motor)
        if not pending:
            break
    drv.manual({m: Drive.STOP for m in drives})
    if pending:
        drv.stop()
        raise HomingError(f"{sorted(pending)} did not reach an end stop during homing")
    logger.info("homing: %s at their end stops", sorted(drives))


def _origin(drv: RtxDriver, reload: bool = True) -> None:
    drv.both(Op.DEFINE_HOME)
    if reload:
        drv.both(Op.IP_DEFAULT)


def home(drv: RtxDriver) -> None:
    """Run the homing sequence on a connected driver (see the module docstring)."""
    drv.link.handshake()
    drv.both(Op.FREE_OFF)
    for motor in MOTORS:
        drv.set_mode(motor, Op.MODE_ABSOLUTE)
    drv.both(Op.IP_DEFAULT)
    drv.targets.clear()
    # zed up
    _params(drv, "zed", speed=30, max_force=30)
    drv.both(Op.DEAD_STOP)
    _until_stalled(drv, {"zed": Drive.FORWARD})
    _origin(drv, reload=False)
    # gripper closed, then 30 counts open
    half = drv.read_param("gripper", Param.MAX_FORCE) // 2
    _params(drv, "gripper", speed=30, max_force=half)
    _until_stalled(drv, {"gripper": Drive.REVERSE})
    _origin(drv)
    drv.move({"gripper": GRIPPER_BACKOFF_COUNTS})
    _origin(drv)
    # wrist, four differential steps
    for motor in ("wrist1", "wrist2"):
        _params(drv, motor, speed=80)
    for d1, d2 in WRIST_STEPS:
        _until_stalled(drv, {"wrist1": d1, "wrist2": d2})
    _origin(drv)
    # shoulder forward
    _params(drv, "shoulder", speed=30, max_force=20)
    _until_stalled(drv, {"shoulder": Drive.FORWARD})
    _origin(drv)
    # elbow and yaw in reverse, then yaw alone again
    _params(drv, "elbow", speed=80, max_force=30)
    _params(drv, "yaw", speed=100, max_force=60, error_limit=1500)
    drv.both(Op.DEAD_STOP)
    _until_stalled(drv, {"elbow": Drive.REVERSE, "yaw": Drive.REVERSE})
    _until_stalled(drv, {"yaw": Drive.REVERSE})
    _origin(drv)
    for motor, counts in REFERENCE_COUNTS.items():
        drv.write_param(motor, Param.CURRENT_POSITION, counts)
    drv.targets.clear()
    drv.move(END_POSITION_COUNTS)
    logger.info("homing complete")
