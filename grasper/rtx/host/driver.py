"""The RTX driver: parameters, moves, status and stops on named motors.

Built on :class:`~grasper.rtx.link.RtxLink`.  Motors are named as in
:mod:`grasper.rtx.joints` (elbow, shoulder, zed, yaw, gripper on IP1; wrist1, wrist2 on
IP0).  Every move goes through :meth:`RtxDriver.move`, which checks *all* targets against
the joint limits before any byte is sent, writes NEW_POSITION, and issues the numeric go,
repeating it while the IP answers AXIS_BUSY.  Completion is found by status polling.

Use as a context manager::

    with RtxDriver.open("/dev/ttyUSB0", spacing_s=0.008) as drv:
        home(drv)                      # grasper.rtx.host.homing, a procedure over the driver
        drv.move({"zed": -400})
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from grasper.rtx.errors import ArmError, JointLimitError, MotionBlockedError
from grasper.rtx.host.link import (
    STOP_OPS,
    AxisBusyError,
    LinkConfig,
    RtxLink,
    SerialPort,
    open_serial,
)
from grasper.rtx.joints import MOTORS, check_targets
from grasper.rtx.protocol import READ_ONLY_PARAMS, Command, Drive, Op, Param, Status, manual_word

__all__ = ["RtxDriver", "DriverConfig"]

logger = logging.getLogger(__name__)
_command = lru_cache(maxsize=8192)(Command)  # checked once: a trial repeats a few hundred commands

_ALARM = Status.ERROR_LIMIT | Status.RESET  # status bits that stop or fail an operation
_DECISIVE = _ALARM | Status.TASK_IN_PROGRESS  # the bits a status reading decides on


@dataclass(frozen=True, slots=True)
class DriverConfig:
    """Polling bounds: controller-time timeouts (see RtxLink.elapsed_s) and poll caps."""

    move_timeout_s: float = 60.0
    busy_retries: int = 2000
    max_polls: int = 20000
    deferred_filler: int = 0xCC  # third byte of deferred frame 1 (Shearer/iLab form)
    deferred_with_ctl: bool = True  # frame 1 as 0x60+ctl (Shearer/iLab) or bare 0x60 (UvA)


class RtxDriver:
    """Named-motor operations over an :class:`RtxLink`."""

    def __init__(self, link: RtxLink, config: DriverConfig | None = None) -> None:
        self.link = link
        self.config = config or DriverConfig()
        self.targets: dict[str, int] = {}  # last NEW_POSITION written (all checked)

    @classmethod
    def open(cls, port: str | SerialPort, *, config: DriverConfig | None = None,
             **link_options: Any) -> RtxDriver:
        """Open a device path / pyserial URL (or wrap an open port) and do the handshake."""
        cfg = LinkConfig(**link_options)
        serial_port = open_serial(port, cfg) if isinstance(port, str) else port
        drv = cls(RtxLink(serial_port, cfg), config)
        try:
            drv.link.handshake()
        except ArmError:
            drv.close()
            raise
        return drv

    def close(self) -> None:
        self.link.close()

    def __enter__(self) -> RtxDriver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def traffic(self) -> Any:
        return self.link.traffic

    # -- supervisory -----------------------------------------------------------------------
    def send(self, ip: int, op: Op, index: int = 0, value: int = 0, filler: int = 0) -> Any:
        return self.link.command(ip, _command(op, index, value, filler))

    def both(self, op: Op) -> None:
        """Send a one-byte supervisory command to IP0 and IP1."""
        for ip in (0, 1):
            self.send(ip, op)

    def identify(self, ip: int) -> int:
        return int(self.send(ip, Op.IDENTIFY).code)

    def version(self, ip: int) -> tuple[int, int]:
        r = self.send(ip, Op.VERSION)
        return (r.extra, r.value)  # (major, minor) per the UvA guess

    def general_status(self, ip: int) -> int:
        """The general status byte of IP `ip`, confirmed (:meth:`confirmed`)."""
        return self.confirmed(lambda: int(self.send(ip, Op.GENERAL_STATUS).value))

    def motor_status(self, motor: str) -> int:
        """The status byte of `motor`, confirmed (:meth:`confirmed`)."""
        m = MOTORS[motor]
        return self.confirmed(lambda: int(self.send(m.ip, Op.MOTOR_STATUS, m.ctl).value))

    @staticmethod
    def confirmed(read: Callable[[], int]) -> int:
        """A status byte read once, or again where a flipped bit would decide something.

        Status replies carry no checksum (rtx-protocol.md), so line noise in one reads as
        a stall or as a finished move, and the KB would learn from it.  A status that
        would end or fail an operation (ERROR_LIMIT or RESET set, or no task in
        progress) is read a second time; if the two differ in those bits a third read
        decides each bit by majority.
        """
        first = read()
        if first & Status.TASK_IN_PROGRESS and not first & _ALARM:
            return first  # still moving, nothing wrong: nothing is decided on it
        second = read()
        if not (first ^ second) & _DECISIVE:
            return first
        third = read()
        majority = (first & second) | (first & third) | (second & third)
        logger.info("status %#04x not confirmed by %#04x: a third read %#04x gives %#04x",
                    first, second, third, majority)
        return majority

    def stop(self, mode: str = "dead") -> None:
        """DEAD_STOP / RAMP_STOP / FREE_STOP to both IPs (emergency stop if the link fails)."""
        op = STOP_OPS[mode]
        try:
            self.both(op)
        except ArmError:
            self.link.emergency_stop(mode)
            raise

    def set_mode(self, motor: str, op: Op) -> None:
        m = MOTORS[motor]
        self.send(m.ip, op, m.ctl)

    # -- parameters ------------------------------------------------------------------------
    def read_param(self, motor: str, code: Param) -> int:
        """Immediate read for CP_ERROR / CURRENT_POSITION, deferred for 2..14; 15 computed."""
        m = MOTORS[motor]
        if code is Param.CP_ERROR:
            return int(self.send(m.ip, Op.READ_ERROR, m.ctl).value)
        if code is Param.CURRENT_POSITION:
            return int(self.send(m.ip, Op.READ_POSITION, m.ctl).value)
        if code is Param.ACTUAL_POSITION:
            return self.actual(motor)
        c = self.config
        self.send(m.ip, Op.READ_SELECT, m.ctl if c.deferred_with_ctl else 0, int(code), c.deferred_filler)
        return int(self.send(m.ip, Op.READ_FETCH, m.ctl).value)

    def write_param(self, motor: str, code: Param, value: int) -> None:
        """Immediate write for CURRENT_POSITION, deferred otherwise; NEW_POSITION is checked."""
        if code in READ_ONLY_PARAMS:
            raise ValueError(f"parameter {code.name} is read-only")
        if code is Param.NEW_POSITION:
            check_targets({motor: value}, self.targets.get("elbow"))
        m = MOTORS[motor]
        if code is Param.CURRENT_POSITION:
            self.send(m.ip, Op.WRITE_POSITION, m.ctl, value)
            return
        c = self.config
        self.send(m.ip, Op.WRITE_SELECT, m.ctl if c.deferred_with_ctl else 0, int(code), c.deferred_filler)
        self.send(m.ip, Op.WRITE_VALUE, m.ctl, value)
        if code is Param.NEW_POSITION:
            self.targets[motor] = value

    def position(self, motor: str) -> int:
        return self.read_param(motor, Param.CURRENT_POSITION)

    def error(self, motor: str) -> int:
        return self.read_param(motor, Param.CP_ERROR)

    def actual(self, motor: str) -> int:
        """Encoder position: CURRENT_POSITION - CP_ERROR (as UvA computes it)."""
        return self.position(motor) - self.error(motor)

    def force(self, motor: str) -> int:
        return self.read_param(motor, Param.CURRENT_FORCE)

    # -- motion ----------------------------------------------------------------------------
    def move(self, targets: Mapping[str, int], *, wait: bool = True) -> None:
        """Check all targets, write NEW_POSITION, numeric go (AXIS_BUSY retried), wait."""
        targets = {k: int(v) for k, v in targets.items()}
        check_targets(targets, self.targets.get("elbow"))
        if "yaw" not in targets and "elbow" in targets and "yaw" in self.targets:
            check_targets({"yaw": self.targets["yaw"]}, targets["elbow"])
        for motor in sorted(targets, key=lambda n: n != "elbow"):  # elbow first: yaw checks use it
            self.write_param(motor, Param.NEW_POSITION, targets[motor])
        self.go(targets)
        if wait:
            self.wait_idle(targets)

    def go(self, motors: Iterable[str]) -> None:
        """Numeric go for `motors` (each must have a checked NEW_POSITION)."""
        masks = {0: 0, 1: 0}
        for name in motors:
            if name not in self.targets:
                raise JointLimitError(f"no checked NEW_POSITION for {name}; use move()")
            m = MOTORS[name]
            masks[m.ip] |= 1 << m.ctl
        for ip, mask in masks.items():
            if not mask:
                continue
            for _ in range(self.config.busy_retries):
                try:
                    self.send(ip, Op.NUMERIC_GO, mask)
                    break
                except AxisBusyError:
                    self.general_status(ip)
            else:
                self.stop()
                raise ArmError(f"IP{ip} stayed AXIS_BUSY for {self.config.busy_retries} go attempts")

    def manual(self, drives: Mapping[str, Drive]) -> None:
        """Manual go: per IP, the 2-bit drive of each named motor (others stop, powered)."""
        words: dict[int, dict[int, Drive]] = {}
        for name, drive in drives.items():
            m = MOTORS[name]
            words.setdefault(m.ip, {})[m.ctl] = drive
        for ip, per_ctl in words.items():
            self.send(ip, Op.MANUAL_GO, 0, manual_word(per_ctl))

    def wait_idle(self, motors: Iterable[str], timeout_s: float | None = None) -> None:
        """Poll general status until no task is in progress on the IPs of `motors`.

        Raises :class:`MotionBlockedError` (after a stop) if a moved axis tripped its error
        limit or was reset, and :class:`ArmError` on the timeout.
        """
        names = list(motors)
        ips = sorted({MOTORS[n].ip for n in names})
        limit = self.config.move_timeout_s if timeout_s is None else timeout_s
        t0 = self.link.elapsed_s()
        for _ in range(self.config.max_polls):
            busy = [ip for ip in ips if self.general_status(ip) & Status.TASK_IN_PROGRESS]
            if not busy:
                break
            if self.link.elapsed_s() - t0 > limit:
                self.stop()
                raise ArmError(f"move of {names} not complete after {limit:.1f} s; stopped")
        else:
            self.stop()
            raise ArmError(f"move of {names} not complete after {self.config.max_polls} polls")
        for n in names:
            st = self.motor_status(n)
            if st & (Status.ERROR_LIMIT | Status.RESET):
                self.stop()
                raise MotionBlockedError(f"{n} stalled during a move (status 0x{st:02x}); stopped")
