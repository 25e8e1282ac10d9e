"""What every baseline shares: the plan record, the monitored operators, the check.

The operator sequence, its thresholds and its monitors are GRASPER's own
(``kb/domain.pl``, rule ``grasp_operators``), rebuilt here in Python so that a
baseline's trial runs through the same executor and fails on the same
expectations.  The threshold constants below mirror the named facts of
``kb/domain.pl`` one for one; ``tests/baselines`` compares the sequence with the
one the knowledge base produces.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from grasper import geometry, workcell
from grasper.kb import Monitor, Operator
from grasper.perception import ObjectFacts

__all__ = [
    "Baseline",
    "BaselinePlan",
    "BaselineVerdict",
    "FaceCandidate",
    "SAFE_HEIGHT_MM",
    "GRASP_TIP_HEIGHT_MM",
    "LIFT_HEIGHT_MM",
    "HOLD_TIME_S",
    "MONITOR_FORCE_LIMIT",
    "CLOSE_OPENING_TOLERANCE_MM",
    "HOLD_OPENING_CHANGE_LIMIT_MM",
    "MAX_FACE_ANGLE_DEG",
    "MIN_FACE_OVERLAP_MM",
    "monitored_operators",
    "check_step",
    "face_candidates",
    "split_scene",
    "make_plan",
]

# Thresholds of kb/domain.pl (same names, same units).
SAFE_HEIGHT_MM = 40.0  # finger-tip height for moves above the pieces
GRASP_TIP_HEIGHT_MM = 1.0  # finger-tip height when grasping
LIFT_HEIGHT_MM = 60.0  # finger-tip height after the lift
HOLD_TIME_S = 1.0  # hold after the lift, s
MONITOR_FORCE_LIMIT = 30  # zed CURRENT_FORCE during descent, drive units
CLOSE_OPENING_TOLERANCE_MM = 4.0  # final opening vs face separation after close
HOLD_OPENING_CHANGE_LIMIT_MM = 2.0  # opening change allowed while lifting/holding
MAX_FACE_ANGLE_DEG = 60.0  # faces further from parallel are not a grasp pair
MIN_FACE_OVERLAP_MM = 5.0  # faces must overlap this much along the faces
_GRIPPER = "g"  # the gripper's name in justifications, as in the scene facts


@dataclass(frozen=True, slots=True)
class BaselinePlan:
    """A baseline's monitored grasp plan, shaped like :class:`grasper.kb.Plan`.

    ``params`` holds GRASPER's keys (``face_pair``, ``face_angle_deg``, ``grasp_shift_mm``
    and ``closing_offset_mm``, 0 for a baseline, ``opening_width_mm``), the
    ``close_expected_mm`` the close monitor expects, and the baseline's scores.
    """

    plan_id: str
    target: str
    params: dict[str, Any]
    operators: tuple[Operator, ...]
    from_stored_plan: bool = False
    proof_nodes: int = 0
    proof_depth: int = 0


@dataclass(frozen=True, slots=True)
class BaselineVerdict:
    """Whether a step's expectation held for the readings (as :class:`grasper.kb.Verdict`)."""

    ok: bool
    expectation: str
    step: int


class Baseline(Protocol):
    """A comparison planner the experiment runner can drive like GRASPER's KB."""

    name: str

    def plan(
        self, objects: Sequence[ObjectFacts], target: str, gripper_opening_mm: float
    ) -> BaselinePlan: ...

    def check(
        self, plan: BaselinePlan, step: int, readings: Mapping[str, float]
    ) -> BaselineVerdict: ...

    def observe(self, plan: BaselinePlan, success: bool) -> None: ...


@dataclass(frozen=True, slots=True)
class FaceCandidate:
    """One opposed face pair of the target (``geometry.face_pairs`` row), mm / deg."""

    i: int
    j: int
    angle_deg: float
    overlap_mm: float
    separation_mm: float
    x_mm: float
    y_mm: float
    grasp_angle_deg: float
    face_lengths_mm: tuple[float, float] = field(default=(0.0, 0.0))

    @property
    def label(self) -> str:
        """``"f<i>-f<j>"``, as in GRASPER's plans."""
        return f"f{self.i}-f{self.j}"


def _num(v: float) -> str:
    """A number as Prolog's ``~w`` writes it (floats keep a decimal point)."""
    return repr(float(v)) if isinstance(v, float) else str(v)


def monitored_operators(
    target: str, cand: FaceCandidate, opening_mm: float, close_mm: float | None = None
) -> tuple[Operator, ...]:
    """GRASPER's six operators for grasping ``target`` on ``cand`` with ``opening_mm``; the
    close is expected at ``close_mm`` (default: the face separation).

    Same names, arguments, monitors (``Monitor.step`` = index) and text as the
    operators ``kb.plan`` returns.  A baseline grasps at the face pair's grasp point: the
    justifications carry GRASPER's shift and closing offset as 0 and the neighbour's side
    as (1, 1) (what ``kb.plan`` writes for a piece with no neighbour in the pads' band).
    """
    x, y, a, w = cand.x_mm, cand.y_mm, cand.grasp_angle_deg, float(opening_mm)
    stable = f"stable_grasp({_GRIPPER},{target},f{cand.i},f{cand.j},{_num(cand.angle_deg)},0)"
    hold_exp = f"opening_change =< {_num(HOLD_OPENING_CHANGE_LIMIT_MM)}"
    close = cand.separation_mm if close_mm is None else close_mm
    close_exp = (
        f"|opening - {close:.4g}| =< {_num(CLOSE_OPENING_TOLERANCE_MM)}"
    )
    no_coll = f"no_gripper_collision({_GRIPPER},{target},{_num(x)},{_num(y)},{_num(a)},1,1,0,0,{_num(w)})"
    return (
        Operator("move_to", {"x_mm": x, "y_mm": y, "z_mm": SAFE_HEIGHT_MM, "angle_deg": a}, None),
        Operator("open_to", {"width_mm": w}, None),
        Operator(
            "descend",
            {"z_mm": GRASP_TIP_HEIGHT_MM},
            Monitor(2, ("position(zed)", "force(zed)"), f"force(zed) < {MONITOR_FORCE_LIMIT}",
                    f"position(zed) =< {_num(GRASP_TIP_HEIGHT_MM)}", no_coll),
        ),
        Operator("close", {}, Monitor(3, ("opening",), close_exp, "stalled(gripper)", stable)),
        Operator(
            "lift",
            {"z_mm": LIFT_HEIGHT_MM},
            Monitor(4, ("opening_change",), hold_exp, f"position(zed) >= {_num(LIFT_HEIGHT_MM)}",
                    stable),
        ),
        Operator(
            "hold",
            {"seconds": HOLD_TIME_S},
            Monitor(5, ("opening_change",), hold_exp, f"elapsed({_num(HOLD_TIME_S)})", stable),
        ),
    )


def _reading(readings: Mapping[str, float], name: str) -> float:
    if name not in readings:
        raise ValueError(f"`readings` lacks {name!r}, got {sorted(readings)}")
    return float(readings[name])


def check_step(plan: BaselinePlan, step: int, readings: Mapping[str, float]) -> BaselineVerdict:
    """Evaluate step ``step``'s expectation on ``readings`` (as ``kb.check`` does in Prolog).

    Raises:
        ValueError: ``step`` is not an index of the plan's operators, or a reading
            the expectation needs is missing.
    """
    if not 0 <= step < len(plan.operators):
        raise ValueError(f"`step` must be in 0..{len(plan.operators) - 1}, got {step!r}")
    op = plan.operators[step]
    if op.monitor is None:
        return BaselineVerdict(True, "none", step)
    text = op.monitor.expectation
    if op.name == "descend":
        ok = _reading(readings, "force(zed)") < MONITOR_FORCE_LIMIT
    elif op.name == "close":
        sep = float(plan.params["close_expected_mm"])
        ok = abs(_reading(readings, "opening") - sep) <= CLOSE_OPENING_TOLERANCE_MM
    else:
        ok = _reading(readings, "opening_change") <= HOLD_OPENING_CHANGE_LIMIT_MM
    return BaselineVerdict(ok, text, step)


def split_scene(
    objects: Sequence[ObjectFacts], target: str
) -> tuple[ObjectFacts, list[ObjectFacts]]:
    """The target's facts and its neighbours'.

    Raises:
        ValueError: no object is called ``target``.
    """
    found = [o for o in objects if o.name == target]
    if not found:
        raise ValueError(f"`target` {target!r} is not among {[o.name for o in objects]}")
    return found[0], [o for o in objects if o.name != target]


def face_candidates(
    obj: ObjectFacts,
    max_angle_deg: float = MAX_FACE_ANGLE_DEG,
    min_overlap_mm: float = MIN_FACE_OVERLAP_MM,
) -> list[FaceCandidate]:
    """Opposed face pairs of ``obj`` that GRASPER would consider (angle, overlap, fit)."""
    pts = obj.vertices_mm
    n = len(pts)

    def length(k: int) -> float:  # face k (1-based) runs from vertex k to vertex k + 1
        (x0, y0), (x1, y1) = pts[k - 1], pts[k % n]
        return math.hypot(x1 - x0, y1 - y0)

    out = []
    for i, j, ang, ov, sep, gx, gy, ga in geometry.face_pairs(pts):
        if ang < max_angle_deg and ov >= min_overlap_mm and sep < workcell.GRIPPER_MAX_OPENING_MM:
            out.append(FaceCandidate(i, j, ang, ov, sep, gx, gy, ga, (length(i), length(j))))
    return out


def make_plan(
    plan_id: str, target: str, cand: FaceCandidate, opening_mm: float, scores: Mapping[str, Any]
) -> BaselinePlan:
    """A :class:`BaselinePlan` for ``cand`` with ``opening_mm`` and the baseline's ``scores``; the
    close is expected at the face separation, as GRASPER's theory expects it."""
    close = cand.separation_mm
    params: dict[str, Any] = {
        "face_pair": cand.label,
        "face_angle_deg": cand.angle_deg,
        "grasp_shift_mm": 0,
        "closing_offset_mm": 0,
        "opening_width_mm": float(opening_mm),
        "close_expected_mm": close,
    }
    params.update(scores)
    return BaselinePlan(plan_id, target, params, monitored_operators(target, cand, opening_mm, close))
