"""The emulated RTX controller: two IPs answering frames byte for byte (no I/O here).

State per IP (rtx-protocol.md section 10): a restarted flag (set at power-up and by
IP_RESET, cleared by GO), a toggle flag, the parameter selected by the last deferred read
and write frame 1, and five controllers (:class:`~grasper.rtx.axis.Axis`).  The selected IP
is global: after an IP has executed a command, the selection passes to the other IP if the
command was TOGGLE_ONCE or that IP's toggle flag is on.  A restarted IP answers 0x0F to
everything but GO and executes nothing.

Choices where the sources are silent (all documented in the emulator's help):

* GO on a running IP answers its IDENTIFY byte; IP_RESET answers ACK.
* a go or manual drive on an axis that never got FREE_OFF is acknowledged but does not move.
* RAMP_STOP acts like DEAD_STOP (no deceleration is modelled); FREE_STOP also unpowers.
* a new go or manual drive clears the axis' stopped / error-limit / reset flags.
* INIT and the soak commands are acknowledged but not emulated; the interpolation command
  adds its increments to the setpoints at once.
* status byte 2 is the IP number; VERSION answers [ident, 1, 2] (version 2.1).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.rtx.emulator.axis import DEFAULT_PARAMS, DRIVE_FULL_SCALE, SERVO_PARAMS, Axis, clamp16
from grasper.rtx.emulator.mechanism import MOTOR_NAMES, Mechanism
from grasper.rtx.joints import motor_at
from grasper.rtx.protocol import (
    READ_ONLY_PARAMS,
    Code,
    Command,
    Drive,
    Op,
    Param,
    Reply,
    ReplyKind,
    checksum,
    decode_command,
    encode_reply,
    interpolation_increments,
)

__all__ = ["Controller", "IpState", "VERSION"]

logger = logging.getLogger(__name__)

VERSION = (1, 2)  # (minor, major) bytes of the VERSION reply


@dataclass
class IpState:
    number: int
    axes: list[Axis]
    restarted: bool = True
    toggle: bool = False
    read_code: int = 0
    write_code: int = 0
    user_io_input: bool = False

    def real_axes(self) -> list[Axis]:
        return [a for a in self.axes if a.motor is not None]


def _simple(code: int) -> Reply:
    return Reply(ReplyKind.SIMPLE, code)


ACK = _simple(Code.ACK)


class Controller:
    """Both IPs plus the mechanism; :meth:`handle` maps one frame to its reply bytes."""

    def __init__(self, backend: ArmBackend, initial_ip: int = 0) -> None:
        self.mech = Mechanism(backend)
        self.ips = [IpState(n, [Axis(motor_at(n, c)) for c in range(5)]) for n in (0, 1)]
        self.selected = initial_ip
        self.time_s = 0.0
        self._axis_by_motor = {a.motor.name: a for ip in self.ips for a in ip.real_axes() if a.motor}
        for ip in self.ips:
            self._power_up(ip)

    # -- public -------------------------------------------------------------------------
    def axis(self, motor: str) -> Axis:
        return self._axis_by_motor[motor]

    def handle(self, frame: bytes) -> bytes:
        """Execute one complete frame on the selected IP; the reply bytes."""
        ip = self.ips[self.selected]
        cmd = decode_command(frame)
        if ip.restarted:
            if cmd is not None and cmd.op is Op.GO:
                ip.restarted = False
                return encode_reply(ACK)
            return encode_reply(_simple(Code.IP_RESTART))
        reply = _simple(Code.CMD_OOR) if cmd is None else self._dispatch(ip, cmd)
        if cmd is not None and (cmd.op is Op.TOGGLE_ONCE or ip.toggle):
            self.selected = 1 - ip.number
        return encode_reply(reply)

    def frame_error(self, code: Code) -> bytes:
        """Reply of the selected IP to a frame timeout or overrun."""
        return encode_reply(_simple(code))

    def advance(self, dt: float) -> None:
        """Run the servos and the mechanism for `dt` seconds."""
        axes = [self._axis_by_motor[m] for m in MOTOR_NAMES]
        for a in axes:
            a.advance_setpoint(dt)
        units = {m: (a.setpoint - a.offset) / a.motor.counts_per_unit
                 for m, a in zip(MOTOR_NAMES, axes, strict=True) if a.motor}
        over = self.mech.command(units)
        self.mech.step(dt)
        self.time_s += dt
        pos, eff = self.mech.positions(), self.mech.efforts()
        for m, a in zip(MOTOR_NAMES, axes, strict=True):
            cpu = a.motor.counts_per_unit if a.motor else 1.0
            a.update(a.offset + cpu * pos[m], eff[m], over[m] * cpu)

    def attach(self, backend: ArmBackend) -> None:
        """Swap the mechanism, keeping all controller state (counts stay continuous)."""
        self.mech.attach(backend)
        self.advance(0.0)

    # -- state changes --------------------------------------------------------------------
    def _power_up(self, ip: IpState) -> None:
        ip.restarted, ip.toggle, ip.read_code, ip.write_code = True, False, 0, 0
        pos = self.mech.positions()
        for a in ip.real_axes():
            assert a.motor is not None
            a.params = dict(DEFAULT_PARAMS)
            a.actual = a.offset + a.motor.counts_per_unit * pos[a.motor.name]
            a.redefine(0.0)
            a.halt()
            a.engaged, a.limp, a.relative, a.force_mode = False, False, False, False
            a.stopped, a.error_exceeded, a.reset = False, False, True
            self.mech.set_force_limit(a.motor.name, 0.0)

    def _apply_force(self, a: Axis) -> None:
        if a.motor is not None:
            frac = a.params[Param.MAX_FORCE] / DRIVE_FULL_SCALE if a.powered else 0.0
            self.mech.set_force_limit(a.motor.name, frac)

    def _stop_all(self, ip: IpState, unpower: bool) -> None:
        for a in ip.real_axes():
            a.halt(stopped_flag=True)
            if unpower:
                a.engaged = False
                self._apply_force(a)

    # -- dispatch -------------------------------------------------------------------------
    def _dispatch(self, ip: IpState, cmd: Command) -> Reply:
        op = cmd.op
        handler = _HANDLERS.get(op)
        if handler is not None:
            return handler(self, ip, cmd)
        if op in (Op.INIT, Op.START_SOAK, Op.INIT_SOAK, Op.STOP_SOAK):
            logger.info("IP%d: %s acknowledged, not emulated", ip.number, op.name)
            return ACK
        return _simple(Code.CMD_OOR)  # pragma: no cover - every op has a handler

    def _ctl(self, ip: IpState, index: int) -> Axis | None:
        return ip.axes[index] if 0 <= index <= 4 else None


def _go(c: Controller, ip: IpState, cmd: Command) -> Reply:
    return Reply(ReplyKind.IDENT, ip.number)


def _identify(c: Controller, ip: IpState, cmd: Command) -> Reply:
    return Reply(ReplyKind.IDENT, ip.number)


def _version(c: Controller, ip: IpState, cmd: Command) -> Reply:
    return Reply(ReplyKind.VERSION, ip.number, VERSION[0], VERSION[1])


def _motor_status(c: Controller, ip: IpState, cmd: Command) -> Reply:
    a = c._ctl(ip, cmd.index)
    if a is None:
        return _simple(Code.SELECT_OOR)
    return Reply(ReplyKind.STATUS, cmd.index, a.status(), ip.number)


def _general_status(c: Controller, ip: IpState, cmd: Command) -> Reply:
    bits = 0
    for a in ip.real_axes():
        bits |= a.status() & 0x0F
    bits |= 0x20 if ip.user_io_input else 0
    return Reply(ReplyKind.STATUS, 7, bits, ip.number)


def _mode(c: Controller, ip: IpState, cmd: Command) -> Reply:
    a = c._ctl(ip, cmd.index)
    if a is None:
        return _simple(Code.SELECT_OOR)
    if cmd.op in (Op.MODE_POSITION, Op.MODE_FORCE):
        a.force_mode = cmd.op is Op.MODE_FORCE
    elif cmd.op in (Op.MODE_ABSOLUTE, Op.MODE_RELATIVE):
        a.relative = cmd.op is Op.MODE_RELATIVE
    else:
        ip.user_io_input = cmd.op is Op.USER_IO_INPUT
    return ACK


def _ip_reset(c: Controller, ip: IpState, cmd: Command) -> Reply:
    c._power_up(ip)
    return ACK


def _define_home(c: Controller, ip: IpState, cmd: Command) -> Reply:
    for a in ip.real_axes():
        a.halt()
        a.redefine(0.0)
        a.stopped = a.error_exceeded = a.reset = False
    return ACK


def _ip_default(c: Controller, ip: IpState, cmd: Command) -> Reply:
    for a in ip.axes:
        for p in SERVO_PARAMS:
            a.params[p] = DEFAULT_PARAMS[p]
        c._apply_force(a)
    return ACK


def _stop(c: Controller, ip: IpState, cmd: Command) -> Reply:
    c._stop_all(ip, unpower=cmd.op is Op.FREE_STOP)
    return ACK


def _free_off(c: Controller, ip: IpState, cmd: Command) -> Reply:
    for a in ip.real_axes():
        a.engaged, a.limp = True, False
        a.setpoint = a.actual
        c._apply_force(a)
    return ACK


def _toggle(c: Controller, ip: IpState, cmd: Command) -> Reply:
    if cmd.op is Op.TOGGLE_ON:
        ip.toggle = True
    elif cmd.op is Op.TOGGLE_OFF:
        ip.toggle = False
    return ACK


def _read_imm(c: Controller, ip: IpState, cmd: Command) -> Reply:
    a = c._ctl(ip, cmd.index)
    if a is None:
        return _simple(Code.SELECT_OOR)
    v = a.read(Param.CP_ERROR if cmd.op is Op.READ_ERROR else Param.CURRENT_POSITION)
    return Reply(ReplyKind.IMM_READ, checksum(v), v)


def _write_imm(c: Controller, ip: IpState, cmd: Command) -> Reply:
    a = c._ctl(ip, cmd.index)
    if a is None:
        return _simple(Code.SELECT_OOR)
    if a.motor is not None:
        a.redefine(float(cmd.value))
    return Reply(ReplyKind.IMM_WRITE, checksum(cmd.value))


def _read_select(c: Controller, ip: IpState, cmd: Command) -> Reply:
    if cmd.value > 15:
        return _simple(Code.SELECT_OOR)
    ip.read_code = cmd.value
    return Reply(ReplyKind.READ_SELECTED)


def _read_fetch(c: Controller, ip: IpState, cmd: Command) -> Reply:
    a = c._ctl(ip, cmd.index)
    if a is None:
        return _simple(Code.SELECT_OOR)
    v = clamp16(a.read(Param(ip.read_code)))
    return Reply(ReplyKind.DEF_READ, checksum(v), v)


def _write_select(c: Controller, ip: IpState, cmd: Command) -> Reply:
    if cmd.value > 15:
        return _simple(Code.SELECT_OOR)
    ip.write_code = cmd.value
    if Param(cmd.value) in READ_ONLY_PARAMS:
        return _simple(Code.READ_ONLY)
    return Reply(ReplyKind.WRITE_SELECTED)


def _write_value(c: Controller, ip: IpState, cmd: Command) -> Reply:
    a = c._ctl(ip, cmd.index)
    if a is None:
        return _simple(Code.SELECT_OOR)
    code = Param(ip.write_code)
    if code in READ_ONLY_PARAMS:
        return _simple(Code.READ_ONLY)
    if code in (Param.SPEED, Param.MAX_FORCE, Param.ERROR_LIMIT, Param.DEAD_BAND) and cmd.value < 0:
        return _simple(Code.PARAM_OOR)
    if code is Param.CURRENT_POSITION:
        if a.motor is not None:
            a.redefine(float(cmd.value))
    else:
        a.params[code] = cmd.value
        if code is Param.MAX_FORCE:
            c._apply_force(a)
    return Reply(ReplyKind.DEF_WRITE, checksum(cmd.value))


def _manual(c: Controller, ip: IpState, cmd: Command) -> Reply:
    for ctl, a in enumerate(ip.axes):
        drive = Drive((cmd.value >> (2 * ctl)) & 0b11)
        if a.motor is None:
            continue
        if drive is Drive.STOP:
            if a.task:
                a.halt()
            continue
        if drive is Drive.OFF:
            a.halt()
            a.limp = True
            c._apply_force(a)
            continue
        if not a.engaged:
            continue
        a.start()
        a.target, a.manual, a.task = None, drive, True
        c._apply_force(a)
    return ACK


def _numeric(c: Controller, ip: IpState, cmd: Command) -> Reply:
    axes = [a for ctl, a in enumerate(ip.axes) if cmd.index >> ctl & 1 and a.motor is not None]
    if any(a.task for a in axes):
        return _simple(Code.AXIS_BUSY)
    for a in axes:
        if not a.engaged:
            continue
        goal = float(a.params[Param.NEW_POSITION])
        a.start()
        a.manual, a.task = Drive.STOP, True
        a.target = a.setpoint + goal if a.relative else goal
        c._apply_force(a)
    return ACK


def _interpolate(c: Controller, ip: IpState, cmd: Command) -> Reply:
    for a, inc in zip(ip.axes, interpolation_increments(cmd), strict=True):
        if a.motor is not None and a.powered and not a.task:
            a.setpoint += inc
    return ACK


_HANDLERS = {
    Op.GO: _go, Op.IDENTIFY: _identify, Op.VERSION: _version,
    Op.MOTOR_STATUS: _motor_status, Op.GENERAL_STATUS: _general_status,
    Op.MODE_POSITION: _mode, Op.MODE_FORCE: _mode, Op.MODE_ABSOLUTE: _mode,
    Op.MODE_RELATIVE: _mode, Op.USER_IO_INPUT: _mode, Op.USER_IO_OUTPUT: _mode,
    Op.IP_RESET: _ip_reset, Op.DEFINE_HOME: _define_home, Op.IP_DEFAULT: _ip_default,
    Op.DEAD_STOP: _stop, Op.RAMP_STOP: _stop, Op.FREE_STOP: _stop, Op.FREE_OFF: _free_off,
    Op.TOGGLE_OFF: _toggle, Op.TOGGLE_ONCE: _toggle, Op.TOGGLE_ON: _toggle,
    Op.READ_ERROR: _read_imm, Op.READ_POSITION: _read_imm, Op.WRITE_POSITION: _write_imm,
    Op.READ_SELECT: _read_select, Op.READ_FETCH: _read_fetch,
    Op.WRITE_SELECT: _write_select, Op.WRITE_VALUE: _write_value,
    Op.MANUAL_GO: _manual, Op.NUMERIC_GO: _numeric, Op.INTERPOLATE: _interpolate,
}
