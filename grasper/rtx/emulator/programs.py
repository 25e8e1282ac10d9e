"""The IPs' built-in programs: INIT (0x08) and the soak test (0x09, 0x0A, 0x0B).

The sources say only this (rtx-protocol.md sections 2.1 and 8): INIT is "the IP's
internal initialisation"; UvA falls back on it when its own homing fails, sends it to
both IPs and then waits about 80 s; START_SOAK is "continuous exercise", INIT_SOAK is both,
STOP_SOAK ends it.  What the emulator does, all of it **our assumption**:

* **INIT** homes the IP's own axes the way the UvA sequence does (section 8), run by the
  IP itself, tick by tick: on IP1 zed up, gripper closed (then 30 counts back out),
  shoulder forward, elbow and yaw in reverse (then yaw alone again), on IP0 the wrist in
  four differential steps; each stage drives its axes manually until each trips against
  its end stop (axis reset, 0x08), with the speeds and drive limits UvA uses.  Then it
  writes the factory limit positions (UvA ``init.dat``: :data:`FACTORY_COUNTS`) as
  CURRENT_POSITION, drives every axis to its end position (:data:`END_COUNTS`, zed -5 mm),
  restores the default servo parameters and clears the reset and error flags: general
  status then shows none of 0x04, 0x08, which is UvA's "already initialised".
  The axes are powered as if FREE_OFF had been sent (the IP drives them itself).
* **START_SOAK** powers the IP's axes and moves each one back and forth between
  ``SOAK_FRACTION`` of its count range either side of where it was, at the default SPEED,
  until STOP_SOAK.  **INIT_SOAK** runs INIT, then the soak.  **STOP_SOAK** halts the soak
  (the axes hold where they are; without a soak running it does nothing); sent during the
  INIT part of INIT_SOAK it cancels the soak that would follow.
* While a program runs, its axes show *task in progress*; motion commands to that IP
  (manual go, numeric go, interpolation) answer AXIS_BUSY; DEAD/RAMP/FREE_STOP and
  IP_RESET abort it (flags stay as they are: an aborted INIT leaves the IP uninitialised).
"""

from __future__ import annotations

import logging
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from grasper.rtx.emulator.axis import DEFAULT_PARAMS, Axis, default_params
from grasper.rtx.protocol import Drive, Param

if TYPE_CHECKING:
    from grasper.rtx.emulator.controller import Controller, IpState

__all__ = ["IpProgram", "FACTORY_COUNTS", "END_COUNTS", "SOAK_FRACTION", "INIT_STAGES"]

logger = logging.getLogger(__name__)

FACTORY_COUNTS: dict[str, int] = {  # CURRENT_POSITION at the end stops (UvA init.dat)
    "zed": 0, "shoulder": 2630, "elbow": -2629, "yaw": -1947,
    "wrist1": -3101, "wrist2": 459, "gripper": 0,
}
END_COUNTS: dict[str, int] = {  # where INIT leaves the axes (UvA umi_init step 8)
    "zed": -18, "shoulder": 0, "elbow": 0, "yaw": 0, "wrist1": 0, "wrist2": 0, "gripper": 0,
}
GRIPPER_BACKOFF_COUNTS = 30  # gripper 0 is this far open from fully closed
SOAK_FRACTION = 0.05  # soak amplitude, fraction of the motor's count range
STAGE_TICKS = 20000  # a stage that has not stalled after this many ticks is given up (160 s)


@dataclass(frozen=True, slots=True)
class Stage:
    """Drive `drives` manually until each has tripped against its end stop."""

    drives: Mapping[str, Drive]
    params: Mapping[str, Mapping[Param, int]] = field(default_factory=dict)


def _p(speed: int, max_force: int | None = None, error_limit: int | None = None) -> dict[Param, int]:
    out = {Param.SPEED: speed}
    if max_force is not None:
        out[Param.MAX_FORCE] = max_force
    if error_limit is not None:
        out[Param.ERROR_LIMIT] = error_limit
    return out


F, R = Drive.FORWARD, Drive.REVERSE
INIT_STAGES: dict[int, tuple[Stage, ...]] = {
    1: (
        Stage({"zed": F}, {"zed": _p(30, 30)}),
        Stage({"gripper": R}, {"gripper": _p(30, DEFAULT_PARAMS[Param.MAX_FORCE] // 2)}),
        Stage({"shoulder": F}, {"shoulder": _p(30, 20)}),
        Stage({"elbow": R, "yaw": R}, {"elbow": _p(80, 30), "yaw": _p(100, 60, 1500)}),
        Stage({"yaw": R}),
    ),
    0: tuple(Stage({"wrist1": d1, "wrist2": d2}, {"wrist1": _p(80), "wrist2": _p(80)})
             for d1, d2 in ((R, F), (R, R), (R, F), (R, R))),
}


class IpProgram:
    """One run of INIT and/or the soak on an IP; :meth:`step` once per servo tick."""

    def __init__(self, c: Controller, ip: IpState, *, init: bool, soak: bool) -> None:
        self.c, self.ip = c, ip
        self.init, self.soak = init, soak
        self.soaking = False
        self.axes = {a.motor.name: a for a in ip.real_axes() if a.motor is not None}
        self._run = self._program()

    def step(self) -> bool:
        """Advance one tick; False once the program has ended."""
        try:
            next(self._run)
        except StopIteration:
            return False
        return True

    def stop_soak(self) -> bool:
        """STOP_SOAK: True if the program is over (the soak was running)."""
        self.soak = False
        if self.soaking:
            for a in self.axes.values():
                a.halt()
            return True
        return False

    # -- the program, one yield per tick ---------------------------------------------------
    def _program(self) -> Iterator[None]:
        self._power()
        if self.init:
            logger.info("IP%d: INIT started", self.ip.number)
            yield from self._initialise()
            logger.info("IP%d: INIT complete", self.ip.number)
        if self.soak:
            self.soaking = True
            yield from self._soak()

    def _power(self) -> None:
        for a in self.axes.values():
            a.engaged, a.limp = True, False
            a.setpoint = a.actual
            self.c.apply_force(a)

    def _set(self, motor: str, params: Mapping[Param, int]) -> None:
        a = self.axes[motor]
        for code, value in params.items():
            a.params[code] = value
        self.c.apply_force(a)

    def _origin(self, reload: bool = True) -> None:
        """DEFINE_HOME (and IP_DEFAULT) on this IP, as UvA sends after each stage."""
        for a in self.axes.values():
            a.halt()
            a.redefine(0.0)
            a.stopped = a.error_exceeded = a.reset = False
            if reload:
                for code in (Param.SPEED, Param.MAX_FORCE, Param.ERROR_LIMIT):
                    a.params[code] = DEFAULT_PARAMS[code]
                self.c.apply_force(a)

    def _drive_until_stalled(self, stage: Stage) -> Iterator[None]:
        for motor, params in stage.params.items():
            self._set(motor, params)
        axes = [self.axes[m] for m in stage.drives]
        for a, drive in zip(axes, stage.drives.values(), strict=True):
            a.start()
            a.target, a.manual, a.task = None, drive, True
        for _ in range(STAGE_TICKS):
            if all(a.reset for a in axes):
                break
            yield
        for a in axes:
            a.halt()

    def _move_to(self, counts: Mapping[str, float]) -> Iterator[None]:
        axes = [self.axes[m] for m in counts]
        for a, goal in zip(axes, counts.values(), strict=True):
            a.start()
            a.manual, a.task, a.target = Drive.STOP, True, float(goal)
        for _ in range(STAGE_TICKS):
            if not any(a.task for a in axes):
                return
            yield

    def _initialise(self) -> Iterator[None]:
        for stage in INIT_STAGES[self.ip.number]:
            yield from self._drive_until_stalled(stage)
            self._origin(reload=stage.drives.keys() != {"zed"})
            if "gripper" in stage.drives:
                yield from self._move_to({"gripper": GRIPPER_BACKOFF_COUNTS})
                self._origin()
        for name, a in self.axes.items():
            a.redefine(float(FACTORY_COUNTS[name]))
        yield from self._move_to({name: END_COUNTS[name] for name in self.axes})
        for a in self.axes.values():
            a.params = default_params()
            a.stopped = a.error_exceeded = a.reset = False
            self.c.apply_force(a)

    def _soak(self) -> Iterator[None]:
        axes = list(self.axes.values())
        centre = {id(a): a.actual for a in axes}
        amplitude = {id(a): SOAK_FRACTION * _range(a) for a in axes}
        sign = 1.0
        while True:
            yield from self._move_to({name: centre[id(a)] + sign * amplitude[id(a)]
                                      for name, a in self.axes.items()})
            sign = -sign


def _range(a: Axis) -> float:
    assert a.motor is not None
    return float(a.motor.max_counts - a.motor.min_counts)
