"""The emulator's view of the arm mechanism: motor units <-> ArmBackend joints.

Motor units are degrees (elbow, shoulder, yaw *motor*, wrist motors) or millimetres (zed,
gripper opening).  The yaw motor is coupled to the elbow (motor = hinge + elbow / 2); the
differential wrist (IP0) has no backend joint and is modelled here kinematically (pitch =
(W1 + W2) / 2, roll = (W1 - W2) / 2, in motor degrees).  The mechanical end stops are
emulated here so that homing against them works on any backend: a setpoint beyond a stop
is clamped before it reaches the backend, and the overtravel is reported so that the
controller can make CURRENT_FORCE rise as the servo pushes into the stop.
"""

from __future__ import annotations

import logging
import time

from grasper.rtx.emulator.arm_backend import JOINTS, ArmBackend
from grasper.workcell import GRIPPER_MAX_OPENING_MM, ZED_TRAVEL_MM

__all__ = ["Mechanism", "END_STOPS", "MOTOR_NAMES", "MIN_FORCE_FRACTION"]

logger = logging.getLogger(__name__)

END_STOPS: dict[str, tuple[float, float]] = {  # physical joint ranges (backend units)
    "zed": (-ZED_TRAVEL_MM, 0.0),
    "shoulder": (-90.0, 90.0),
    "elbow": (-180.0, 151.0),
    "yaw": (-110.0, 110.0),  # the hinge; the motor range shifts with the elbow
    "gripper": (0.0, GRIPPER_MAX_OPENING_MM),
    "pitch": (-98.0, 4.0),
    "roll": (-132.0, 181.0),
}
MOTOR_NAMES: tuple[str, ...] = ("elbow", "shoulder", "zed", "yaw", "gripper", "wrist1", "wrist2")
_DIRECT = tuple((MOTOR_NAMES.index(j), j, END_STOPS[j]) for j in ("zed", "shoulder", "elbow", "gripper"))
MIN_FORCE_FRACTION = 1e-3  # what MAX_FORCE 0 / a free motor maps to (the protocol wants > 0)
WRIST_FREE_EFFORT = 0.01  # effort fraction of the modelled wrist motors
ATTACH_MOVE_S = 2.0  # time given a newly attached backend to reach the current pose, per stage
ATTACH_SETTLE_S = 0.2


def _clamp(v: float, lo_hi: tuple[float, float]) -> float:
    return min(max(v, lo_hi[0]), lo_hi[1])


class Mechanism:
    """Motor-level access to an :class:`ArmBackend` plus the modelled wrist."""

    def __init__(self, backend: ArmBackend, wrist_pitch_deg: float = -40.0) -> None:
        self.backend = backend
        self._pitch = wrist_pitch_deg
        self._roll = 0.0
        self._force_fraction: dict[str, float] = {}
        self.physics_s = 0.0  # wall time spent in the backend's step (the simulator's physics)

    # -- readings (lists in MOTOR_NAMES order, for the servo tick; dicts by name) ------------
    def position_list(self) -> list[float]:
        """Motor positions in motor units, from the backend encoders, in MOTOR_NAMES order."""
        b = self.backend
        elbow = b.position("elbow")
        return [elbow, b.position("shoulder"), b.position("zed"), b.position("yaw") + elbow / 2.0,
                b.position("gripper"), self._pitch + self._roll, self._pitch - self._roll]

    def effort_list(self) -> list[float]:
        """Motor efforts as fractions of peak, 0..1, in MOTOR_NAMES order."""
        e = self.backend.effort
        return [float(e("elbow")), float(e("shoulder")), float(e("zed")), float(e("yaw")),
                float(e("gripper")), WRIST_FREE_EFFORT, WRIST_FREE_EFFORT]

    def positions(self) -> dict[str, float]:
        """Motor positions in motor units, from the backend encoders."""
        return dict(zip(MOTOR_NAMES, self.position_list(), strict=True))

    def efforts(self) -> dict[str, float]:
        """Motor efforts as fractions of peak, 0..1."""
        return dict(zip(MOTOR_NAMES, self.effort_list(), strict=True))

    # -- commands -----------------------------------------------------------------------
    def command_list(self, setpoints: list[float]) -> list[float]:
        """Send motor setpoints (motor units, MOTOR_NAMES order); the overtravel beyond the stops.

        The backend gets zed, shoulder, elbow, gripper, then the yaw hinge (motor - elbow / 2
        from the elbow's encoder); the differential wrist is modelled here.
        """
        over = [0.0] * 7
        b = self.backend
        elbow_pos = b.position("elbow")
        for i, joint, (lo, hi) in _DIRECT:
            sp = setpoints[i]
            clamped = min(max(sp, lo), hi)
            over[i] = sp - clamped
            b.set_setpoint(joint, clamped)
        hinge = setpoints[3] - elbow_pos / 2.0
        clamped = _clamp(hinge, END_STOPS["yaw"])
        over[3] = hinge - clamped
        b.set_setpoint("yaw", clamped)
        m1, m2 = setpoints[5], setpoints[6]
        pitch, roll = (m1 + m2) / 2.0, (m1 - m2) / 2.0
        self._pitch, self._roll = _clamp(pitch, END_STOPS["pitch"]), _clamp(roll, END_STOPS["roll"])
        dp, dr = pitch - self._pitch, roll - self._roll
        over[5], over[6] = dp + dr, dp - dr
        return over

    def command(self, setpoints: dict[str, float]) -> dict[str, float]:
        """Send motor setpoints by name (motor units); returns the overtravel beyond the end stops."""
        over = self.command_list([setpoints[m] for m in MOTOR_NAMES])
        return dict(zip(MOTOR_NAMES, over, strict=True))

    def set_force_limit(self, motor: str, fraction: float) -> None:
        """Cap a motor's drive (fraction of peak); wrist motors are modelled, no backend call."""
        fraction = min(1.0, max(MIN_FORCE_FRACTION, fraction))
        self._force_fraction[motor] = fraction
        if motor in JOINTS:
            self.backend.set_force_limit(motor, fraction)

    # -- a mechanism in another process (grasper.rtx.emulator.physics_process) ----------------
    @property
    def remote(self) -> bool:
        """Whether the backend steps asynchronously: it has ``reading_fd()``, readable when a
        step's readings have come, and ``fresh()``, whether new ones came since last asked."""
        return callable(getattr(self.backend, "reading_fd", None))

    def reading_fd(self) -> int | None:
        """The fd the readings of a remote mechanism come on (None: local, or gone)."""
        return self.backend.reading_fd() if self.remote else None  # type: ignore[attr-defined,no-any-return]

    def fresh(self) -> bool:
        """Whether the encoders have new readings since last asked (always, for a local backend)."""
        return bool(self.backend.fresh()) if self.remote else True  # type: ignore[attr-defined]

    def step(self, seconds: float) -> None:
        t0 = time.perf_counter()
        self.backend.step(seconds)
        self.physics_s += time.perf_counter() - t0

    # -- swapping the mechanism ---------------------------------------------------------
    def attach(self, backend: ArmBackend) -> None:
        """Swap in `backend` and put it into the current joint configuration.

        Uses the backend's optional ``teleport(positions)`` (encoder space; the MuJoCo arm
        has it) when present, else drives it there through setpoints (zed first).
        """
        old = self.backend
        pose = {j: old.position(j) for j in JOINTS}
        for joint, fraction in self._force_fraction.items():
            if joint in JOINTS:
                backend.set_force_limit(joint, fraction)
        teleport = getattr(backend, "teleport", None)  # optional extension (grasper.sim)
        if callable(teleport):
            teleport(pose)
        else:
            backend.set_setpoint("zed", pose["zed"])
            backend.step(ATTACH_MOVE_S)
        for joint in JOINTS:
            backend.set_setpoint(joint, pose[joint])
        if not callable(teleport):
            backend.step(ATTACH_MOVE_S)
        backend.step(ATTACH_SETTLE_S)
        self.backend = backend
        logger.info("attached backend %s at %s", type(backend).__name__, pose)
