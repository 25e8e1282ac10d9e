"""What each command does on the selected IP of the emulated controller, and its reply.

Choices where the sources are silent (our assumptions):

* GO on a running IP answers its IDENTIFY byte; IP_RESET answers ACK.
* a go or manual drive on an axis that never got FREE_OFF is acknowledged but does not move.
* RAMP_STOP acts like DEAD_STOP (no deceleration is modelled); FREE_STOP also unpowers.
* a new go or manual drive clears the axis' stopped / error-limit / reset flags.
* INIT and the soak commands run the IP's built-in programs
  (:mod:`grasper.rtx.emulator.programs`); while one runs, motion commands to that IP answer
  AXIS_BUSY and its status shows a task in progress.
* the interpolation command adds its increments to the setpoints at once.
* status byte 2 is the IP number; VERSION answers [ident, 1, 2] (version 2.1).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from grasper.rtx.emulator.axis import DEFAULT_PARAMS, SERVO_PARAMS, Axis, clamp16
from grasper.rtx.protocol import (
    READ_ONLY_PARAMS,
    Code,
    Command,
    Drive,
    Op,
    Param,
    Reply,
    ReplyKind,
    Status,
    checksum,
    encode_reply,
    interpolation_increments,
)

if TYPE_CHECKING:
    from grasper.rtx.emulator.controller import Controller, IpState

__all__ = ["dispatch", "VERSION"]

VERSION = (1, 2)  # (minor, major) bytes of the VERSION reply
_ACK = bytes([Code.ACK])
_SELECT_OOR = bytes([Code.SELECT_OOR])
_AXIS_BUSY = bytes([Code.AXIS_BUSY])
_PARAMS = tuple(Param)
Handler = Callable[["Controller", "IpState", Command], bytes]


def dispatch(c: Controller, ip: IpState, cmd: Command) -> bytes:
    """Execute `cmd` on `ip`; the reply bytes."""
    return _HANDLERS[cmd.op](c, ip, cmd)


def _ctl(ip: IpState, index: int) -> Axis | None:
    return ip.axes[index] if 0 <= index <= 4 else None


def _ident(c: Controller, ip: IpState, cmd: Command) -> bytes:  # GO (running), IDENTIFY
    return bytes([0x20 | ip.number])


def _version(c: Controller, ip: IpState, cmd: Command) -> bytes:
    return encode_reply(Reply(ReplyKind.VERSION, ip.number, VERSION[0], VERSION[1]))


def _motor_status(c: Controller, ip: IpState, cmd: Command) -> bytes:
    a = _ctl(ip, cmd.index)
    if a is None:
        return _SELECT_OOR
    busy = Status.TASK_IN_PROGRESS if ip.program is not None and a.motor is not None else 0
    return bytes([0x10 | cmd.index, a.status() | busy, ip.number])


def _general_status(c: Controller, ip: IpState, cmd: Command) -> bytes:
    bits = Status.TASK_IN_PROGRESS if ip.program is not None else 0
    for a in ip.axes:
        if a.motor is not None:
            bits |= a.status() & 0x0F
    bits |= 0x20 if ip.user_io_input else 0
    return bytes([0x17, bits, ip.number])


def _mode(c: Controller, ip: IpState, cmd: Command) -> bytes:
    a = _ctl(ip, cmd.index)
    if a is None:
        return _SELECT_OOR
    if cmd.op in (Op.MODE_POSITION, Op.MODE_FORCE):
        a.force_mode = cmd.op is Op.MODE_FORCE
    elif cmd.op in (Op.MODE_ABSOLUTE, Op.MODE_RELATIVE):
        a.relative = cmd.op is Op.MODE_RELATIVE
    else:
        ip.user_io_input = cmd.op is Op.USER_IO_INPUT
    return _ACK


def _ip_reset(c: Controller, ip: IpState, cmd: Command) -> bytes:
    c.power_up(ip)
    return _ACK


def _define_home(c: Controller, ip: IpState, cmd: Command) -> bytes:
    for a in ip.real_axes():
        a.halt()
        a.redefine(0.0)
        a.stopped = a.error_exceeded = a.reset = False
    return _ACK


def _ip_default(c: Controller, ip: IpState, cmd: Command) -> bytes:
    for a in ip.axes:
        for p in SERVO_PARAMS:
            a.params[p] = DEFAULT_PARAMS[p]
        c.apply_force(a)
    return _ACK


def _stop(c: Controller, ip: IpState, cmd: Command) -> bytes:
    c.stop_all(ip, unpower=cmd.op is Op.FREE_STOP)
    return _ACK


def _free_off(c: Controller, ip: IpState, cmd: Command) -> bytes:
    for a in ip.real_axes():
        a.engaged, a.limp = True, False
        a.setpoint = a.actual
        c.apply_force(a)
    return _ACK


def _toggle(c: Controller, ip: IpState, cmd: Command) -> bytes:
    if cmd.op is Op.TOGGLE_ON:
        ip.toggle = True
    elif cmd.op is Op.TOGGLE_OFF:
        ip.toggle = False
    return _ACK


def _program(c: Controller, ip: IpState, cmd: Command) -> bytes:
    if cmd.op is Op.STOP_SOAK:
        if ip.program is not None and ip.program.stop_soak():
            ip.program = None
        return _ACK
    c.start_program(ip, init=cmd.op in (Op.INIT, Op.INIT_SOAK), soak=cmd.op is not Op.INIT)
    return _ACK


def _read_imm(c: Controller, ip: IpState, cmd: Command) -> bytes:
    a = _ctl(ip, cmd.index)
    if a is None:
        return _SELECT_OOR
    v = clamp16(a.error if cmd.op is Op.READ_ERROR else a.setpoint) & 0xFFFF
    return bytes([0x80 | checksum(v), v & 0xFF, v >> 8])


def _write_imm(c: Controller, ip: IpState, cmd: Command) -> bytes:
    a = _ctl(ip, cmd.index)
    if a is None:
        return _SELECT_OOR
    if a.motor is not None:
        a.redefine(float(cmd.value))
    return bytes([0xA0 | checksum(cmd.value)])


def _read_select(c: Controller, ip: IpState, cmd: Command) -> bytes:
    if cmd.value > 15:
        return _SELECT_OOR
    ip.read_code = cmd.value
    return b"\xc0"


def _read_fetch(c: Controller, ip: IpState, cmd: Command) -> bytes:
    a = _ctl(ip, cmd.index)
    if a is None:
        return _SELECT_OOR
    v = clamp16(a.read(_PARAMS[ip.read_code])) & 0xFFFF
    return bytes([0xD0 | checksum(v), v & 0xFF, v >> 8])


def _write_select(c: Controller, ip: IpState, cmd: Command) -> bytes:
    if cmd.value > 15:
        return _SELECT_OOR
    ip.write_code = cmd.value
    if Param(cmd.value) in READ_ONLY_PARAMS:
        return bytes([Code.READ_ONLY])
    return b"\xe0"


def _write_value(c: Controller, ip: IpState, cmd: Command) -> bytes:
    a = _ctl(ip, cmd.index)
    if a is None:
        return _SELECT_OOR
    code = _PARAMS[ip.write_code]
    if code in READ_ONLY_PARAMS:
        return bytes([Code.READ_ONLY])
    if code in (Param.SPEED, Param.MAX_FORCE, Param.ERROR_LIMIT, Param.DEAD_BAND) and cmd.value < 0:
        return bytes([Code.PARAM_OOR])
    if code is Param.CURRENT_POSITION:
        if a.motor is not None:
            a.redefine(float(cmd.value))
    else:
        a.params[code] = cmd.value
        if code is Param.MAX_FORCE:
            c.apply_force(a)
    return bytes([0xF0 | checksum(cmd.value)])


def _manual(c: Controller, ip: IpState, cmd: Command) -> bytes:
    if ip.program is not None:
        return _AXIS_BUSY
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
            c.apply_force(a)
            continue
        if not a.engaged:
            continue
        a.start()
        a.target, a.manual, a.task = None, drive, True
        c.apply_force(a)
    return _ACK


def _numeric(c: Controller, ip: IpState, cmd: Command) -> bytes:
    axes = [a for ctl, a in enumerate(ip.axes) if cmd.index >> ctl & 1 and a.motor is not None]
    if ip.program is not None or any(a.task for a in axes):
        return _AXIS_BUSY
    for a in axes:
        if not a.engaged:
            continue
        goal = float(a.params[Param.NEW_POSITION])
        a.start()
        a.manual, a.task = Drive.STOP, True
        a.target = a.setpoint + goal if a.relative else goal
        c.apply_force(a)
    return _ACK


def _interpolate(c: Controller, ip: IpState, cmd: Command) -> bytes:
    if ip.program is not None:
        return _AXIS_BUSY
    for a, inc in zip(ip.axes, interpolation_increments(cmd), strict=True):
        if a.motor is not None and a.powered and not a.task:
            a.setpoint += inc
    return _ACK


_HANDLERS: dict[Op, Handler] = {
    Op.GO: _ident, Op.IDENTIFY: _ident, Op.VERSION: _version,
    Op.INIT: _program, Op.START_SOAK: _program, Op.INIT_SOAK: _program, Op.STOP_SOAK: _program,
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
assert set(_HANDLERS) == set(Op), "every opcode has a handler"
