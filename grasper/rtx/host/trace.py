"""What the table-frame arm operators record: frozen samples and traces."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Sample", "Trace"]


@dataclass(frozen=True, slots=True)
class Sample:
    """One poll: controller time (s since the operator began), tip height above the table
    (mm, nominal kinematics of the zed encoder), zed CURRENT_FORCE and gripper
    CURRENT_FORCE (drive units, MAX_FORCE scale), gripper opening (mm, from its encoder)."""

    t_s: float
    height_mm: float
    force: int
    opening_mm: float
    grip_force: int = 0


@dataclass(frozen=True, slots=True)
class Trace:
    """The record of one operator.

    ``stalled`` says the monitored axis stopped short of its target (``reason`` says why:
    ``target``, ``stall:status``, ``stall:force``, ``stall:no-motion``, ``stall:short``,
    ``settled``, ``held``).  Final values are read after the operator ended.
    """

    operator: str
    samples: tuple[Sample, ...]
    stalled: bool
    reason: str
    opening_before_mm: float
    final_height_mm: float
    final_force: int
    final_opening_mm: float

    def __post_init__(self) -> None:
        if any(b.t_s < a.t_s for a, b in zip(self.samples, self.samples[1:], strict=False)):
            raise ValueError("trace samples must be in time order")

    @property
    def max_force(self) -> int | None:
        """Largest zed CURRENT_FORCE seen (None without samples): reading ``force(zed)``."""
        if not self.samples:
            return None
        return max(max(s.force for s in self.samples), self.final_force)

    @property
    def max_grip_force(self) -> int | None:
        return max((s.grip_force for s in self.samples), default=None)

    @property
    def opening_change_mm(self) -> float:
        """Final opening minus the opening before the operator: ``opening_change``."""
        return self.final_opening_mm - self.opening_before_mm
