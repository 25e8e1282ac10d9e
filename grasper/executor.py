"""Monitored execution of a plan on the arm (paper section 4, Figure 7).

The executor turns each operator of a :class:`~grasper.kb.Plan` into table-frame arm
calls, records the readings its monitor names, and hands them to the knowledge base,
which checks the expectation (Prolog decides, not Python).  The first violated
expectation ends the plan: the arm backs off to a safe height and the violation is
returned for refinement.  What the arm does between trials (the rest state) is the rig's
business (:mod:`grasper.rig`), not the executor's.  Nothing here knows what a failure *means*.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any, Protocol

from grasper.records import Violation
from grasper.workcell import GRIPPER_MAX_OPENING_MM, SAFE_HEIGHT_MM

__all__ = ["StepResult", "Execution", "Executor", "DESCENT_MAX_FORCE", "GRIP_MAX_FORCE"]

logger = logging.getLogger(__name__)

DESCENT_MAX_FORCE = 60  # zed MAX_FORCE while descending (drive units, CURRENT_FORCE scale)
GRIP_MAX_FORCE = 60  # gripper MAX_FORCE while closing (drive units)


class _Checker(Protocol):
    def check(self, plan: Any, step: int, readings: dict[str, float]) -> Any: ...


@dataclass(frozen=True, slots=True)
class StepResult:
    """One executed operator: its readings and the trace it produced (if any)."""

    step: int
    operator: str
    args: dict[str, float]
    readings: dict[str, float]
    trace: Any = None
    ok: bool = True
    pose: Any = None  # nominal finger-tip pose from the encoders, after a descent


@dataclass(slots=True)
class Execution:
    """What happened when a plan ran: per-step results, the violation if any."""

    steps: list[StepResult] = field(default_factory=list)
    violation: Violation | None = None
    wall_ms: float = 0.0


def _trace_readings(trace: Any) -> dict[str, float]:
    """The reading names of docs/interfaces.md section 2, from an arm trace."""
    out: dict[str, float] = {}
    for name, attr in (("force(zed)", "max_force"), ("position(zed)", "final_height_mm"),
                       ("opening", "final_opening_mm"), ("opening_change", "opening_change_mm")):
        v = getattr(trace, attr, None)
        if v is not None:
            out[name] = abs(float(v)) if name == "opening_change" else float(v)
    return out


class Executor:
    """Runs plans on an :class:`~grasper.rtx.host.arm.RtxArm`, checking monitors via the KB."""

    def __init__(self, arm: Any, kb: _Checker) -> None:
        self.arm = arm
        self.kb = kb

    def _run_operator(self, name: str, a: dict[str, float]) -> Any:
        arm = self.arm
        if name == "move_to":
            return arm.move_to(a["x_mm"], a["y_mm"], a["z_mm"], a["angle_deg"])
        if name == "open_to":
            return arm.open_to(a["width_mm"])
        if name == "descend":
            return arm.descend(a["z_mm"], max_force=int(a.get("max_force", DESCENT_MAX_FORCE)))
        if name == "close":
            return arm.close(max_force=int(a.get("max_force", GRIP_MAX_FORCE)))
        if name == "lift":
            return arm.lift(a["z_mm"])
        if name == "hold":
            return arm.hold(a["seconds"])
        raise ValueError(f"plan operator `{name}` is not one the executor knows")

    def execute(self, plan: Any) -> Execution:
        """Run `plan` until it ends or a monitored expectation is violated."""
        t0 = time.perf_counter()
        result = Execution()
        for i, op in enumerate(plan.operators):
            trace = self._run_operator(op.name, dict(op.args))
            readings = _trace_readings(trace)
            ok = True
            if op.monitor is not None:
                verdict = self.kb.check(plan, op.monitor.step, readings)
                ok = bool(verdict.ok)
                if not ok:
                    result.violation = Violation(
                        step=op.monitor.step, operator=op.name, expectation=op.monitor.expectation,
                        justification=op.monitor.justification, readings=readings)
                    logger.info("step %d %s violated %s: %s", i, op.name, op.monitor.expectation, readings)
            pose = self.arm.pose() if op.name == "descend" else None
            result.steps.append(StepResult(i, op.name, dict(op.args), readings, trace, ok, pose))
            if not ok:
                self.back_off()
                break
        result.wall_ms = 1000.0 * (time.perf_counter() - t0)
        return result

    def back_off(self) -> None:
        """After a violation: rise to the safe height, then open fully (no more contact)."""
        self.arm.lift(SAFE_HEIGHT_MM)
        self.arm.open_to(GRIPPER_MAX_OPENING_MM)

