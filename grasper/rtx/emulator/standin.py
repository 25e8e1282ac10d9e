"""A kinematic stand-in :class:`~grasper.rtx.arm_backend.ArmBackend` for tests and benches.

Each joint follows its setpoint exactly, except where an obstacle blocks it: the zed
cannot go below ``floor_zed_mm`` (a piece or the table under the fingers; a callable gets
the current joint positions and returns the floor, or None for none) and the gripper
cannot close below ``grip_width_mm`` (a piece between the pads).  Pushing into an
obstacle raises the effort linearly with the overtravel (``stiffness_per_mm``) up to the
force limit.  No workcell offsets: readings are the positions.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from grasper.rtx.emulator.arm_backend import JOINTS

__all__ = ["KinematicArm", "DEFAULT_START"]

DEFAULT_START: dict[str, float] = {  # a power-up pose away from all end stops
    "zed": -150.0, "shoulder": 20.0, "elbow": 60.0, "yaw": 0.0, "gripper": 40.0,
}
REST_EFFORT = 0.01  # effort fraction holding still
MOVING_EFFORT = 0.03  # effort fraction in free motion
STIFFNESS_PER_MM = 0.1  # effort fraction per mm pushed into an obstacle

Floor = float | Callable[[Mapping[str, float]], float | None] | None


class KinematicArm:
    """Joints that go where they are told unless an obstacle stops the zed or the fingers."""

    def __init__(
        self,
        start: Mapping[str, float] | None = None,
        *,
        floor_zed_mm: Floor = None,
        grip_width_mm: float | None = None,
        stiffness_per_mm: float = STIFFNESS_PER_MM,
    ) -> None:
        self._pos = dict(DEFAULT_START if start is None else start)
        self._sp = dict(self._pos)
        self._limit = {j: 1.0 for j in JOINTS}
        self._effort = {j: REST_EFFORT for j in JOINTS}
        self.floor_zed_mm = floor_zed_mm
        self.grip_width_mm = grip_width_mm
        self._k = stiffness_per_mm
        self._t = 0.0

    def set_setpoint(self, joint: str, value: float) -> None:
        self._sp[joint] = float(value)

    def set_force_limit(self, joint: str, fraction: float) -> None:
        if not 0.0 < fraction <= 1.0:
            raise ValueError(f"force fraction must be in (0, 1], got {fraction}")
        self._limit[joint] = fraction

    def _floor(self) -> float | None:
        f = self.floor_zed_mm
        return f(dict(self._pos)) if callable(f) else f

    def step(self, seconds: float) -> None:
        if seconds < 0:
            raise ValueError(f"seconds must be >= 0, got {seconds}")
        for j in JOINTS:
            sp, before = self._sp[j], self._pos[j]
            stop = self._floor() if j == "zed" else self.grip_width_mm if j == "gripper" else None
            pos, push = sp, 0.0
            if stop is not None and sp < stop:
                pos, push = stop, stop - sp
            self._pos[j] = pos
            base = MOVING_EFFORT if abs(pos - before) > 1e-9 else REST_EFFORT
            self._effort[j] = min(self._limit[j], base + self._k * push)
        self._t += seconds

    def position(self, joint: str) -> float:
        return self._pos[joint]

    def effort(self, joint: str) -> float:
        return self._effort[joint]

    def time(self) -> float:
        return self._t
