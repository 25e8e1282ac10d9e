"""The emulated RTX controller: two IPs answering frames byte for byte (no I/O here).

State per IP (rtx-protocol.md section 10): a restarted flag (set at power-up and by
IP_RESET, cleared by GO), a toggle flag, the parameter selected by the last deferred read
and write frame 1, five controllers (:class:`~grasper.rtx.emulator.axis.Axis`) and the
built-in program it may be running (:mod:`grasper.rtx.emulator.programs`: INIT, soak).
The selected IP is global: after an IP has executed a command, the selection passes to
the other IP if the command was TOGGLE_ONCE or that IP's toggle flag is on.  A restarted
IP answers 0x0F to everything but GO and executes nothing.  The commands themselves are
in :mod:`grasper.rtx.emulator.handlers`, which also lists the choices made where the
sources are silent.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import lru_cache

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.rtx.emulator.axis import DRIVE_FULL_SCALE, Axis, default_params
from grasper.rtx.emulator.handlers import dispatch
from grasper.rtx.emulator.mechanism import MOTOR_NAMES, Mechanism
from grasper.rtx.emulator.programs import IpProgram
from grasper.rtx.joints import motor_at
from grasper.rtx.protocol import Code, Command, Op, Param, decode_command

__all__ = ["Controller", "IpState"]

logger = logging.getLogger(__name__)

_RESTARTED = bytes([Code.IP_RESTART])
_ACK = bytes([Code.ACK])
_CMD_OOR = bytes([Code.CMD_OOR])


@dataclass
class IpState:
    number: int
    axes: list[Axis]
    restarted: bool = True
    toggle: bool = False
    read_code: int = 0
    write_code: int = 0
    user_io_input: bool = False
    program: IpProgram | None = None

    def real_axes(self) -> list[Axis]:
        return [a for a in self.axes if a.motor is not None]


@lru_cache(maxsize=8192)
def _decode(frame: bytes) -> Command | None:
    """decode_command, memoised: a trial repeats a few hundred distinct frames thousands of times."""
    return decode_command(frame)


class Controller:
    """Both IPs plus the mechanism; :meth:`handle` maps one frame to its reply bytes."""

    def __init__(self, backend: ArmBackend, initial_ip: int = 0) -> None:
        self.mech = Mechanism(backend)
        self.ips = [IpState(n, [Axis(motor_at(n, c)) for c in range(5)]) for n in (0, 1)]
        self.selected = initial_ip
        self.time_s = 0.0
        self._axis_by_motor = {a.motor.name: a for ip in self.ips for a in ip.real_axes() if a.motor}
        self._axes = [self._axis_by_motor[m] for m in MOTOR_NAMES]
        self._cpu = [a.motor.counts_per_unit for a in self._axes if a.motor]
        self._over = [0.0] * len(self._axes)  # overtravel of the last set-points sent
        for ip in self.ips:
            self.power_up(ip)

    # -- public -------------------------------------------------------------------------
    def axis(self, motor: str) -> Axis:
        return self._axis_by_motor[motor]

    def handle(self, frame: bytes) -> bytes:
        """Execute one complete frame on the selected IP; the reply bytes."""
        ip = self.ips[self.selected]
        cmd = _decode(frame)
        if ip.restarted:
            if cmd is not None and cmd.op is Op.GO:
                ip.restarted = False
                return _ACK
            return _RESTARTED
        if cmd is None:
            return _CMD_OOR
        reply = dispatch(self, ip, cmd)
        if ip.toggle or cmd.op is Op.TOGGLE_ONCE:
            self.selected = 1 - ip.number
        return reply

    def frame_error(self, code: Code) -> bytes:
        """Reply of the selected IP to a frame timeout or overrun."""
        return bytes([code & 0x0F])

    def advance(self, dt: float) -> None:
        """Run the IPs' programs, the servos and the mechanism for `dt` seconds.

        With a mechanism in another process (``mech.remote``) the step only starts here and
        its encoder readings are taken by :meth:`sense` when they have come (the line calls
        it; any that came meanwhile are taken first here).
        """
        remote = self.mech.remote
        if remote:
            self.sense()
        for ip in self.ips:
            if ip.program is not None and not ip.program.step():
                ip.program = None
        axes, cpu, mech = self._axes, self._cpu, self.mech
        for a in axes:
            a.advance_setpoint(dt)
        over = mech.command_list([(a.setpoint - a.offset) / k for a, k in zip(axes, cpu, strict=True)])
        mech.step(dt)
        self.time_s += dt
        self._over = over
        if not remote:
            self.sense()

    def sense(self) -> None:
        """The servos take the encoder readings of the mechanism's last step, if new ones came."""
        mech = self.mech
        if not mech.fresh():
            return
        for a, k, p, e, o in zip(self._axes, self._cpu, mech.position_list(), mech.effort_list(),
                                 self._over, strict=True):
            a.update(a.offset + k * p, e, o * k)

    def attach(self, backend: ArmBackend) -> None:
        """Swap the mechanism, keeping all controller state (counts stay continuous)."""
        self.mech.attach(backend)
        self.advance(0.0)

    # -- state changes (also used by the handlers and programs) ----------------------------
    def power_up(self, ip: IpState) -> None:
        """The IP's power-up / IP_RESET state: restarted, defaults, unpowered, axes reset."""
        ip.restarted, ip.toggle, ip.read_code, ip.write_code = True, False, 0, 0
        ip.program = None
        pos = self.mech.positions()
        for a in ip.real_axes():
            assert a.motor is not None
            a.params = default_params()
            a.actual = a.offset + a.motor.counts_per_unit * pos[a.motor.name]
            a.redefine(0.0)
            a.halt()
            a.engaged, a.limp, a.relative, a.force_mode = False, False, False, False
            a.stopped, a.error_exceeded, a.reset = False, False, True
            self.mech.set_force_limit(a.motor.name, 0.0)

    def apply_force(self, a: Axis) -> None:
        """Hand the axis' MAX_FORCE (0 when unpowered) to the mechanism."""
        if a.motor is not None:
            frac = a.params[Param.MAX_FORCE] / DRIVE_FULL_SCALE if a.powered else 0.0
            self.mech.set_force_limit(a.motor.name, frac)

    def stop_all(self, ip: IpState, unpower: bool) -> None:
        """A stop command: halt every axis (and the IP's program); FREE_STOP also unpowers."""
        if ip.program is not None:
            logger.info("IP%d: program stopped", ip.number)
            ip.program = None
        for a in ip.real_axes():
            a.halt(stopped_flag=True)
            if unpower:
                a.engaged = False
                self.apply_force(a)

    def start_program(self, ip: IpState, *, init: bool, soak: bool) -> None:
        """INIT / START_SOAK / INIT_SOAK: the IP runs its built-in program from the next tick."""
        ip.program = IpProgram(self, ip, init=init, soak=soak)
