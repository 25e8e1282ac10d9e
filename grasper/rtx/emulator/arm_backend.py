"""The joint-level arm that the RTX controller emulator drives.

The emulator (``grasper/rtx/emulator.py``) implements the controller: it parses the
serial protocol, keeps the IP state, ramps each axis towards NEW_POSITION at SPEED and
converts encoder counts to physical joint units (including the yaw-elbow coupling).
It then hands *physical* setpoints to an :class:`ArmBackend`, which is the mechanism:
the MuJoCo workcell (``grasper/sim``) or a purely kinematic stand-in for tests.

Joint names and physical units (all setpoints and readings):

``zed``      mm, 0 at the top of travel, negative downwards (the column slide)
``shoulder`` deg, angle of the upper arm from the table-frame x axis
``elbow``    deg, angle of the lower arm relative to the upper arm
``yaw``      deg, angle of the hand relative to the lower arm (the physical hinge; the
             emulator applies the motor coupling before calling the backend)
``gripper``  mm, opening between the pad inner faces, 0..90

Readings are what the joint encoders would say: the backend adds its per-workcell
joint offsets, so they are not ground truth.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

__all__ = ["JOINTS", "ArmBackend"]

JOINTS: tuple[str, ...] = ("zed", "shoulder", "elbow", "yaw", "gripper")


@runtime_checkable
class ArmBackend(Protocol):
    """A joint-level arm: setpoints in, encoder positions and efforts out."""

    def set_setpoint(self, joint: str, value: float) -> None:
        """Command the position servo of `joint` (physical units above).

        The backend moves the actuator setpoint linearly from its previous value to
        `value` over the next :meth:`step` call, so callers need not ramp within a tick.
        """
        ...

    def set_force_limit(self, joint: str, fraction: float) -> None:
        """Cap the actuator effort of `joint` to `fraction` (0..1] of its peak force."""
        ...

    def step(self, seconds: float) -> None:
        """Advance the mechanism by `seconds` of simulated time."""
        ...

    def position(self, joint: str) -> float:
        """Encoder reading of `joint` in physical units (includes workcell offsets)."""
        ...

    def effort(self, joint: str) -> float:
        """Actuator effort of `joint` as a fraction of its peak force, 0..1 (unsigned)."""
        ...

    def time(self) -> float:
        """Simulated time in seconds since the backend was created."""
        ...
