"""The guaranteed baseline: a grasp only where worst-case error bounds allow one.

For each opposed face pair of the target it takes the worst-case error ``b``
(:func:`grasper.baselines.bounds.error_bound` at the grasp point) and

* inflates the target and every neighbour by ``b`` (shapely buffer) and measures
  their spans with ``geometry.min_span`` / ``geometry.closest_distance`` at the
  grasp angle and at the angle plus and minus its bound;
* needs an opening ``W`` with ``W/2 >=`` the inflated target's half span and
  ``W/2 + pad thickness <=`` the inflated neighbours' distance, within 90 mm;
* demands a friction-cone margin: ``face angle + 2 * angle bound + the faces'
  direction errors < 2 atan(mu_min)`` (mu_min the sim's lowest friction), a face's
  direction error being ``atan(2 * perception bound / face length)``;
* needs the faces' overlap to leave a ``MIN_FACE_OVERLAP_MM`` contact with a pad
  shifted by ``b`` along the faces.

``W`` is chosen midway between the two limits (largest worst-case clearance);
the candidate with the largest worst-case clearance wins; none refuses.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from shapely.geometry import Polygon

from grasper import geometry, workcell
from grasper.baselines.bounds import ErrorBound, error_bound, friction_angle_limit_deg
from grasper.baselines.plan import (
    MIN_FACE_OVERLAP_MM,
    BaselinePlan,
    BaselineVerdict,
    FaceCandidate,
    check_step,
    face_candidates,
    make_plan,
    split_scene,
)
from grasper.errors import PlanningError
from grasper.perception import ObjectFacts

__all__ = ["GuaranteedBaseline", "GuaranteedGrasp", "guaranteed_grasp"]

logger = logging.getLogger(__name__)

_BUFFER_SEGMENTS = 4  # segments per quarter circle of the inflated outlines


@dataclass(frozen=True, slots=True)
class GuaranteedGrasp:
    """A candidate's worst-case figures (mm / deg); ``reason`` is empty when it holds."""

    cand: FaceCandidate
    opening_mm: float
    clearance_mm: float
    friction_margin_deg: float
    bound: ErrorBound
    reason: str


def _inflated(vertices: Sequence[Sequence[float]], by_mm: float) -> list[tuple[float, float]]:
    poly = Polygon([(float(x), float(y)) for x, y in vertices]).buffer(by_mm, quad_segs=_BUFFER_SEGMENTS)
    return [(float(x), float(y)) for x, y in poly.exterior.coords[:-1]]


def _face_error_deg(perception_mm: float, length_mm: float) -> float:
    return math.degrees(math.atan2(2.0 * perception_mm, max(length_mm, 1e-9)))


def guaranteed_grasp(
    cand: FaceCandidate, target: ObjectFacts, neighbours: Sequence[ObjectFacts],
    mu_min: float | None = None,
) -> GuaranteedGrasp:
    """The worst-case opening and clearance of ``cand``, or why it has none."""
    b = error_bound(cand.x_mm, cand.y_mm)
    bmm = b.total_mm
    limit = friction_angle_limit_deg() if mu_min is None else friction_angle_limit_deg(mu_min)
    used = (cand.angle_deg + 2.0 * b.angle_deg
            + sum(_face_error_deg(b.perception_mm, n) for n in cand.face_lengths_mm))
    margin = limit - used
    need_overlap = max(MIN_FACE_OVERLAP_MM, 2.0 * (bmm + MIN_FACE_OVERLAP_MM - workcell.PAD_WIDTH_MM / 2.0))
    band, pad = workcell.PAD_WIDTH_MM, workcell.PAD_THICKNESS_MM
    body = _inflated(target.vertices_mm, bmm)
    others = [_inflated(o.vertices_mm, bmm) for o in neighbours]
    half_span, dist = 0.0, geometry.NO_NEIGHBOUR_MM
    for a in (cand.grasp_angle_deg - b.angle_deg, cand.grasp_angle_deg, cand.grasp_angle_deg + b.angle_deg):
        half_span = max(half_span, *geometry.min_span(body, cand.x_mm, cand.y_mm, a, band))
        dist = min(dist, geometry.closest_distance(others, cand.x_mm, cand.y_mm, a, band))
    low = 2.0 * half_span
    high = min(workcell.GRIPPER_MAX_OPENING_MM, 2.0 * (dist - pad))
    opening = min(max(half_span + dist - pad, low), high)
    clearance = min(opening / 2.0 - half_span, dist - pad - opening / 2.0)
    reason = ""
    if margin <= 0.0:
        reason = f"friction margin {margin:.1f} deg"
    elif cand.overlap_mm < need_overlap:
        reason = f"overlap {cand.overlap_mm:.1f} < {need_overlap:.1f} mm"
    elif low > workcell.GRIPPER_MAX_OPENING_MM:
        reason = f"inflated span {low:.1f} mm exceeds the gripper"
    elif low > high:
        reason = f"neighbours allow a {high:.1f} mm opening, the inflated span needs {low:.1f} mm"
    return GuaranteedGrasp(cand, opening, clearance, margin, b, reason)


class GuaranteedBaseline:
    """Conservative planner over explicit worst-case error bounds (design.md section 5).

    Args:
        mu_min: Lowest pad friction assumed; default the sim's documented minimum.
    """

    name = "guaranteed"

    def __init__(self, mu_min: float | None = None) -> None:
        self._mu_min = mu_min
        self._count = 0

    def plan(
        self, objects: Sequence[ObjectFacts], target: str, gripper_opening_mm: float
    ) -> BaselinePlan:
        """The candidate with the largest worst-case clearance.

        Raises:
            PlanningError: no candidate holds under the worst-case bounds.
        """
        obj, neighbours = split_scene(objects, target)
        grasps = [guaranteed_grasp(c, obj, neighbours, self._mu_min) for c in face_candidates(obj)]
        good = [g for g in grasps if not g.reason]
        if not good:
            why = "; ".join(f"{g.cand.label}: {g.reason}" for g in grasps) or "no opposed faces"
            raise PlanningError(f"no guaranteed grasp of {target}: {why}")
        best = max(good, key=lambda g: (round(g.clearance_mm, 6), -g.cand.angle_deg))
        self._count += 1
        logger.debug("guaranteed %s: %s W=%.1f clearance=%.2f", target, best.cand.label,
                     best.opening_mm, best.clearance_mm)
        return make_plan(
            f"guaranteed_{self._count}", target, best.cand, best.opening_mm,
            {"worst_case_clearance_mm": best.clearance_mm, "error_bound_mm": best.bound.total_mm,
             "friction_margin_deg": best.friction_margin_deg},
        )

    def check(self, plan: BaselinePlan, step: int, readings: Mapping[str, float]) -> BaselineVerdict:
        """GRASPER's expectation of step ``step`` on ``readings``."""
        return check_step(plan, step, readings)

    def observe(self, plan: BaselinePlan, success: bool) -> None:
        """Nothing to learn: the bounds are fixed."""
