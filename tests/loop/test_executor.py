"""The executor runs operators, lets the KB judge each monitor, stops at a violation."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from grasper.executor import Executor
from grasper.kb import Monitor, Operator


@dataclass
class _Trace:
    max_force: float | None = None
    final_height_mm: float | None = None
    final_opening_mm: float | None = None
    opening_change_mm: float | None = None


@dataclass
class _Arm:
    calls: list[tuple[str, tuple[Any, ...]]] = field(default_factory=list)
    stall_force: float = 5.0

    def __getattr__(self, name: str) -> Any:
        def op(*args: Any, **kw: Any) -> _Trace:
            self.calls.append((name, args))
            if name == "descend":
                return _Trace(max_force=self.stall_force, final_height_mm=1.0)
            return _Trace(final_opening_mm=30.0, opening_change_mm=-3.0)
        return op


@dataclass
class _Verdict:
    ok: bool


class _KB:
    def __init__(self) -> None:
        self.seen: list[tuple[int, dict[str, float]]] = []

    def check(self, plan: Any, step: int, readings: dict[str, float]) -> _Verdict:
        self.seen.append((step, readings))
        return _Verdict(readings.get("force(zed)", 0.0) < 30 and readings.get("opening_change", 0.0) <= 2.0)


@dataclass
class _Plan:
    operators: tuple[Operator, ...]


def _plan() -> _Plan:
    m = lambda s: Monitor(s, ("force(zed)",), "force(zed) < 30", "true", "g")  # noqa: E731
    return _Plan((Operator("move_to", {"x_mm": 1, "y_mm": 2, "z_mm": 40, "angle_deg": 0}, None),
                  Operator("descend", {"z_mm": 1.0}, m(1)),
                  Operator("lift", {"z_mm": 60.0}, m(2))))


def test_a_stall_stops_the_plan_and_backs_off() -> None:
    arm, kb = _Arm(stall_force=60.0), _KB()
    ex = Executor(arm, kb).execute(_plan())
    assert ex.violation is not None and ex.violation.step == 1
    assert ex.violation.readings["force(zed)"] == 60.0
    names = [c[0] for c in arm.calls]
    assert names[:2] == ["move_to", "descend"] and "lift" in names[2:]  # backed off, no further operators
    assert len(kb.seen) == 1


def test_opening_change_is_a_magnitude_so_a_shrinking_grip_is_seen() -> None:
    arm, kb = _Arm(), _KB()
    ex = Executor(arm, kb).execute(_plan())
    assert kb.seen[-1][1]["opening_change"] == 3.0
    assert ex.violation is not None and ex.violation.operator == "lift"
