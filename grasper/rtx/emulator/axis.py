"""One emulated servo controller (axis) of an IP: parameters, setpoint, flags.

Counts are kept as floats internally and rounded on every read.  CURRENT_POSITION is the
servo *setpoint* and CP_ERROR = setpoint - encoder, so the encoder (ACTUAL_POSITION) is
CURRENT_POSITION - CP_ERROR, as the UvA library computes it (rtx-protocol.md section 7).

A numeric move ends when the set-point has reached NEW_POSITION and the axis has either
arrived (within DEAD_BAND) or come to rest (``SETTLE_TICKS`` ticks without encoder motion,
e.g. a settled servo with a small residual error).  If it came to rest short of the
target with its drive at MAX_FORCE, it stalled (an obstacle, an end stop, too little
force): the task ends with the *axis stopped* bit (0x02) set, the servo keeps pushing
towards the target (the set-point stays there, so a squeeze persists), CURRENT_POSITION
reads the set-point and CP_ERROR the shortfall.  [Our assumption: the sources say only
that the IP detects stalls itself (rtx-protocol.md section 7), that CURRENT_POSITION -
CP_ERROR is the encoder, and that 0x02 means "axis stopped"; iLab's homing waits on a
"no movement" bit.]  A stall above ERROR_LIMIT trips the axis instead (0x04 and 0x08,
task cleared, the axis holds where it is).

Units: SPEED s moves the setpoint by ``s * SPEED_COUNTS_PER_S`` counts per second;
MAX_FORCE and CURRENT_FORCE share the drive scale ``0 .. DRIVE_FULL_SCALE`` where
DRIVE_FULL_SCALE is the actuator's peak force (``ArmBackend`` effort 1.0).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from grasper.rtx.joints import MotorSpec
from grasper.rtx.protocol import Drive, Param, Status

__all__ = [
    "Axis", "DEFAULT_PARAMS", "DRIVE_FULL_SCALE", "SPEED_COUNTS_PER_S", "SERVO_PARAMS",
    "clamp16", "default_params", "N_PARAMS",
]

DRIVE_FULL_SCALE = 100  # MAX_FORCE / CURRENT_FORCE units at the actuator's peak force
SPEED_COUNTS_PER_S = 10.0  # setpoint speed, counts per second per SPEED unit
DEFAULT_PARAMS: dict[Param, int] = {  # restored by IP_DEFAULT and IP_RESET [our choice]
    Param.ERROR_LIMIT: 500,
    Param.NEW_POSITION: 0,
    Param.SPEED: 50,
    Param.KP: 100,
    Param.KI: 0,
    Param.KD: 20,
    Param.DEAD_BAND: 3,
    Param.OFFSET: 0,
    Param.MAX_FORCE: 50,
    Param.ACCELERATION_TIME: 10,
    Param.USER_RAM: 0,
    Param.USER_IO: 0,
}
SERVO_PARAMS = frozenset({Param.ERROR_LIMIT, Param.SPEED, Param.KP, Param.KI, Param.KD,
                          Param.DEAD_BAND, Param.MAX_FORCE, Param.ACCELERATION_TIME})
N_PARAMS = 16


def default_params() -> list[int]:
    """A fresh parameter table, indexed by parameter code (codes the axis computes read 0)."""
    return [DEFAULT_PARAMS.get(Param(code), 0) for code in range(N_PARAMS)]


_SPEED, _MAX_FORCE, _ERROR_LIMIT, _DEAD_BAND = (int(p) for p in (Param.SPEED, Param.MAX_FORCE,
                                                                   Param.ERROR_LIMIT, Param.DEAD_BAND))
_CURRENT_POSITION, _CP_ERROR, _CURRENT_FORCE, _ACTUAL_POSITION = (
    int(p) for p in (Param.CURRENT_POSITION, Param.CP_ERROR, Param.CURRENT_FORCE, Param.ACTUAL_POSITION))
_FORWARD, _REVERSE = Drive.FORWARD, Drive.REVERSE
SETTLE_TICKS = 4  # ticks without encoder motion that end a task whose setpoint has arrived
STILL_COUNTS = 0.5  # encoder change per tick below which the axis counts as still
OVERTRAVEL_FORCE_PER_COUNT = 1.0  # drive units per count of push into an end stop


def clamp16(v: float) -> int:
    return int(min(0x7FFF, max(-0x8000, round(v))))


@dataclass
class Axis:
    """State of one controller; `motor` is None for an unused controller slot."""

    motor: MotorSpec | None
    params: list[int] = field(default_factory=default_params)  # indexed by parameter code
    offset: float = 0.0  # counts = offset + counts_per_unit * motor units
    setpoint: float = 0.0
    actual: float = 0.0
    force: int = 0
    target: float | None = None
    manual: Drive = Drive.STOP
    task: bool = False
    stopped: bool = False
    error_exceeded: bool = False
    reset: bool = True
    relative: bool = False
    force_mode: bool = False
    engaged: bool = False
    limp: bool = False
    still_ticks: int = 0

    @property
    def powered(self) -> bool:
        return self.engaged and not self.limp

    @property
    def error(self) -> float:
        return self.setpoint - self.actual

    def status(self) -> int:
        bits = (Status.TASK_IN_PROGRESS if self.task else 0) | (Status.STOPPED if self.stopped else 0)
        bits |= (Status.ERROR_LIMIT if self.error_exceeded else 0) | (Status.RESET if self.reset else 0)
        bits |= (0x10 if self.relative else 0) | (0x20 if self.force_mode else 0)
        return int(bits | (Status.ENGAGED if self.powered else 0))

    def halt(self, stopped_flag: bool = False) -> None:
        """Stop any motion and hold where the encoder is."""
        if stopped_flag and (self.task or self.manual in (Drive.FORWARD, Drive.REVERSE)):
            self.stopped = True
        self.target, self.manual, self.task = None, Drive.STOP, False
        self.setpoint = self.actual

    def start(self) -> None:
        """A new motion command: clear the sticky event flags."""
        self.stopped = self.error_exceeded = self.reset = False
        self.limp, self.still_ticks = False, 0

    def redefine(self, counts: float) -> None:
        """Make the encoder read `counts` here without moving (CURRENT_POSITION write)."""
        self.offset += counts - self.actual
        self.actual = self.setpoint = counts
        self.target, self.task = None, False

    def read(self, code: int) -> int:
        """Parameter `code` (a :class:`Param`) as the IP reports it."""
        if code == _CURRENT_POSITION:
            return clamp16(self.setpoint)
        if code == _CP_ERROR:
            return clamp16(self.setpoint - self.actual)
        if code == _CURRENT_FORCE:
            return self.force
        if code == _ACTUAL_POSITION:
            return clamp16(self.actual)
        return self.params[code]

    def advance_setpoint(self, dt: float) -> None:
        if not (self.engaged and not self.limp):
            return
        manual = self.manual
        if manual is not _FORWARD and manual is not _REVERSE and self.target is None:
            return  # holding: the set-point stays
        step = max(0, self.params[_SPEED]) * SPEED_COUNTS_PER_S * dt
        if manual is _FORWARD:
            self.setpoint += step
        elif manual is _REVERSE:
            self.setpoint -= step
        else:
            target = self.target
            assert target is not None
            d = target - self.setpoint
            self.setpoint = target if abs(d) <= step else self.setpoint + step * (1 if d > 0 else -1)

    def update(self, actual: float, effort: float, overtravel_counts: float) -> None:
        """New encoder reading: forces, error-limit trip, task completion."""
        moved = abs(actual - self.actual)
        self.actual = actual
        if not (self.engaged and not self.limp):
            self.setpoint, self.force, self.task = actual, 0, False
            return
        params = self.params
        max_force = max(0, params[_MAX_FORCE])
        push = OVERTRAVEL_FORCE_PER_COUNT * abs(overtravel_counts)
        self.force = int(round(min(max_force, max(effort * DRIVE_FULL_SCALE, push))))
        self.still_ticks = self.still_ticks + 1 if moved < STILL_COUNTS else 0
        error = self.setpoint - actual
        if abs(error) > max(0, params[_ERROR_LIMIT]):
            self.error_exceeded = self.reset = True
            self.halt()
            return
        if self.target is not None and self.setpoint == self.target:
            arrived = abs(error) <= max(1, params[_DEAD_BAND])
            if arrived or self.still_ticks >= SETTLE_TICKS:
                # at rest short of the target with the drive at its limit: a stall
                self.stopped = not arrived and self.force >= max_force
                self.target, self.task = None, False
