"""``MujocoArm``: the MuJoCo RTX as an :class:`~grasper.rtx.emulator.arm_backend.ArmBackend`.

Setpoints and readings are in the physical units of ``arm_backend.py`` (mm / deg) in
*encoder* space: a reading is the true joint value plus the workcell's joint offset, and a
setpoint is aimed at (setpoint - offset) plus a fresh repeatability error drawn when the
joint starts a new move (its setpoint changes after a step in which it did not).  Each
:meth:`step` ramps the actuator targets linearly from where the last step left them; the
ramp is also slew-limited to the motor's top speed (``arm_model.TOP_SPEED``), so no
command can slam a finger through a 6 mm edge (physics.md section 4).  Setpoint changes
below ``MOVE_DEADBAND`` (e.g. the yaw hinge setpoint following the elbow reading through
the motor coupling) follow the command but do not start a new move; a move starts when the
setpoint leaves the value where the joint last came to rest by more than the deadband.  Per-step Python
work is a vector write of ``ctrl`` and ``mj_step``: no contact scans.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import mujoco
import numpy as np

from grasper.sim.arm_model import ARM_ACTUATORS, JOINT_RANGE, PEAK_FORCE, TOP_SPEED
from grasper.sim.uncertainty import RepeatabilityNoise, WorkcellErrors

__all__ = ["MujocoArm"]

_LINEAR = frozenset({"zed", "gripper"})  # mm <-> m; the others deg <-> rad
MOVE_DEADBAND = 0.01  # mm / deg: a move starts when the setpoint leaves its rest value by this
REST_CHANGE = 0.001  # mm / deg: a moving joint whose setpoint changes less in a step is at rest


def _to_si(joint: str, value: float) -> float:
    return value / 1000.0 if joint in _LINEAR else math.radians(value)


def _from_si(joint: str, value: float) -> float:
    return value * 1000.0 if joint in _LINEAR else math.degrees(value)


class MujocoArm:
    """Joint-level RTX arm on a MuJoCo model built by :func:`grasper.sim.world.build_world`."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        errors: WorkcellErrors,
        noise: RepeatabilityNoise,
    ) -> None:
        self._m, self._d = model, data
        self._errors, self._noise = errors, noise
        self._act = np.array([model.actuator(n).id for n in ARM_ACTUATORS], dtype=np.int64)
        if not np.array_equal(self._act, np.arange(len(ARM_ACTUATORS))):
            raise ValueError("arm actuators must be the model's first actuators, in ARM_ACTUATORS order")
        self._index = {n: i for i, n in enumerate(ARM_ACTUATORS)}
        self._offset = np.array([errors.joint_offsets[n] for n in ARM_ACTUATORS])
        self._scale = np.array([1e-3 if n in _LINEAR else math.pi / 180 for n in ARM_ACTUATORS])
        self._peak = np.array([PEAK_FORCE[n] for n in ARM_ACTUATORS])
        self._speed_si = self._scale * np.array([TOP_SPEED[n] for n in ARM_ACTUATORS])
        self._ctrl_lo = model.actuator_ctrlrange[: len(ARM_ACTUATORS), 0].copy()
        self._ctrl_hi = model.actuator_ctrlrange[: len(ARM_ACTUATORS), 1].copy()
        self._command = np.zeros(len(ARM_ACTUATORS))  # encoder-space setpoints (mm / deg)
        self._repeat = np.zeros(len(ARM_ACTUATORS))  # current per-move error (mm / deg)
        self._moving = np.zeros(len(ARM_ACTUATORS), dtype=bool)
        self._changed = np.zeros(len(ARM_ACTUATORS), dtype=bool)
        self._anchor = np.zeros(len(ARM_ACTUATORS))  # setpoint where each joint last came to rest
        self._ctrl = data.ctrl[: len(ARM_ACTUATORS)].copy()
        self._t0 = float(data.time)
        self._dt = float(model.opt.timestep)
        self._qadr = {
            n: int(model.jnt_qposadr[model.joint(n).id])
            for n in ("zed", "shoulder", "elbow", "yaw", "finger_a", "finger_b")
        }

    # -- ArmBackend ------------------------------------------------------------------------
    def set_setpoint(self, joint: str, value: float) -> None:
        i = self._i(joint)
        if abs(value - self._command[i]) > REST_CHANGE:
            self._changed[i] = True
        self._command[i] = value
        if not self._moving[i] and abs(value - self._anchor[i]) > MOVE_DEADBAND:
            self._moving[i] = True  # a new move: a new end-point error
            if self._noise.enabled:
                self._repeat[i] = self._noise.draw(joint)

    def set_force_limit(self, joint: str, fraction: float) -> None:
        if not 0.0 < fraction <= 1.0:
            raise ValueError(f"`fraction` must be in (0, 1], got {fraction}")
        i = self._i(joint)
        f = fraction * self._peak[i]
        self._m.actuator_forcerange[i] = (-f, f)

    def step(self, seconds: float) -> None:
        if seconds < 0:
            raise ValueError(f"`seconds` must be >= 0, got {seconds}")
        n = int(round(seconds / self._dt))
        came_to_rest = self._moving & ~self._changed
        self._anchor[came_to_rest] = self._command[came_to_rest]
        self._moving &= self._changed
        self._changed[:] = False
        if n == 0:
            return
        target = np.clip((self._command - self._offset + self._repeat) * self._scale,
                         self._ctrl_lo, self._ctrl_hi)
        limit = self._speed_si * n * self._dt
        delta = np.clip(target - self._ctrl, -limit, limit)
        start = self._ctrl
        m, d = self._m, self._d
        ctrl = d.ctrl
        k = len(ARM_ACTUATORS)
        for s in range(1, n + 1):
            ctrl[:k] = start + delta * (s / n)
            mujoco.mj_step(m, d)
        self._ctrl = start + delta

    def position(self, joint: str) -> float:
        i = self._i(joint)
        return self.true_position(joint) + float(self._offset[i])

    def effort(self, joint: str) -> float:
        i = self._i(joint)
        return min(1.0, abs(float(self._d.actuator_force[i])) / float(self._peak[i]))

    def time(self) -> float:
        return float(self._d.time) - self._t0

    # -- simulator side (ground truth; never for the planner) -----------------------------
    def true_position(self, joint: str) -> float:
        """True joint value (mm / deg), without the encoder offset."""
        i = self._i(joint)
        return _from_si(joint, float(self._d.actuator_length[i]))

    def setpoint(self, joint: str) -> float:
        """The last commanded setpoint of `joint` (encoder space)."""
        return float(self._command[self._i(joint)])

    def teleport(self, positions: Mapping[str, float]) -> None:
        """Put the arm at `positions` (encoder space; joints not named keep theirs) at rest.

        Sets qpos, ctrl and setpoints together so that nothing jumps (physics.md pitfalls).
        """
        m, d = self._m, self._d
        for joint, value in positions.items():
            i = self._i(joint)
            lo, hi = JOINT_RANGE[joint]
            self._command[i] = self._anchor[i] = value
            self._moving[i] = False
            true_si = _to_si(joint, min(max(value - self._offset[i], lo), hi))
            if joint == "gripper":
                d.qpos[self._qadr["finger_a"]] = d.qpos[self._qadr["finger_b"]] = true_si / 2
            else:
                d.qpos[self._qadr[joint]] = true_si
            self._ctrl[i] = true_si
            self._repeat[i] = 0.0
        d.qvel[:] = 0.0
        d.ctrl[: len(ARM_ACTUATORS)] = self._ctrl
        mujoco.mj_forward(m, d)

    def _i(self, joint: str) -> int:
        try:
            return self._index[joint]
        except KeyError:
            raise ValueError(f"`joint` must be one of {ARM_ACTUATORS}, got {joint!r}") from None
