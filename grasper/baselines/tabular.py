"""The tabular baseline: learning by tabulating outcomes (Christiansen & Mason style).

Every candidate (face pair x opening, as for the Monte Carlo baseline) falls in a
cell of a discretized table: face-angle bin, opening-margin bin (per-side margin
``(W - sensed span) / 2``) and clutter bin (the room a neighbour leaves beyond the
pad, ``closest_distance - W/2 - pad thickness``, along the closing axis).  A cell
keeps success and trial counts; its estimate is the Beta(1, 1) (Laplace) posterior
mean ``(successes + 1) / (trials + 2)``.  The candidate whose cell estimates best
wins; ties go to a seeded random draw.  :meth:`TabularBaseline.observe` updates the
plan's cell.  The table is in memory; :meth:`save` / :meth:`load` keep it as JSON.
"""

from __future__ import annotations

import bisect
import json
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from grasper import geometry, workcell
from grasper.baselines.montecarlo import candidate_openings
from grasper.baselines.plan import (
    BaselinePlan,
    BaselineVerdict,
    check_step,
    face_candidates,
    make_plan,
    split_scene,
)
from grasper.errors import PlanningError
from grasper.perception import ObjectFacts

__all__ = ["TabularBaseline", "cell_of", "ANGLE_BINS_DEG", "MARGIN_BINS_MM", "CLUTTER_BINS_MM"]

logger = logging.getLogger(__name__)

ANGLE_BINS_DEG = (10.0, 20.0, 35.0)  # face-angle bin edges, deg
MARGIN_BINS_MM = (1.0, 3.0, 6.0, 12.0)  # per-side opening-margin bin edges, mm
CLUTTER_BINS_MM = (5.0, 15.0, 40.0)  # neighbour-room bin edges, mm (beyond: uncluttered)


def cell_of(angle_deg: float, margin_mm: float, room_mm: float) -> str:
    """The table cell ``"a<i>-m<j>-c<k>"`` of a candidate.

    >>> cell_of(0.0, 0.0, 1.0e6)
    'a0-m0-c3'
    >>> cell_of(25.0, 4.0, 2.0)
    'a2-m2-c0'
    """
    a = bisect.bisect_right(ANGLE_BINS_DEG, angle_deg)
    m = bisect.bisect_right(MARGIN_BINS_MM, margin_mm)
    c = bisect.bisect_right(CLUTTER_BINS_MM, room_mm)
    return f"a{a}-m{m}-c{c}"


class TabularBaseline:
    """Success counts per discretized cell, best smoothed estimate first (design.md section 5).

    Args:
        seed: Seeds the tie-breaking draw.
    """

    name = "tabular"

    def __init__(self, seed: int) -> None:
        self._rng = np.random.default_rng([int(seed), 0x7AB])
        self._counts: dict[str, list[int]] = {}  # cell -> [successes, trials]
        self._count = 0

    def estimate(self, cell: str) -> float:
        """Laplace-smoothed success estimate of ``cell``."""
        s, n = self._counts.get(cell, [0, 0])
        return (s + 1.0) / (n + 2.0)

    @property
    def table(self) -> dict[str, tuple[int, int]]:
        """A copy of the table: cell -> (successes, trials)."""
        return {k: (v[0], v[1]) for k, v in self._counts.items()}

    def plan(
        self, objects: Sequence[ObjectFacts], target: str, gripper_opening_mm: float
    ) -> BaselinePlan:
        """The candidate whose cell has the best smoothed estimate (seeded ties).

        Raises:
            PlanningError: the target has no opposed face pair that fits the gripper.
        """
        obj, neighbours = split_scene(objects, target)
        band, pad = workcell.PAD_WIDTH_MM, workcell.PAD_THICKNESS_MM
        rows = []
        for cand in face_candidates(obj):
            span = sum(geometry.min_span(obj.vertices_mm, cand.x_mm, cand.y_mm, cand.grasp_angle_deg, band))
            dist = geometry.closest_distance([o.vertices_mm for o in neighbours], cand.x_mm,
                                             cand.y_mm, cand.grasp_angle_deg, band)
            for w in candidate_openings(cand, obj, neighbours):
                cell = cell_of(cand.angle_deg, (w - span) / 2.0, dist - w / 2.0 - pad)
                rows.append((self.estimate(cell), cand, w, cell))
        if not rows:
            raise PlanningError(f"no opposed face pair of {target} fits the gripper")
        top = max(r[0] for r in rows)
        ties = [r for r in rows if r[0] >= top - 1e-12]
        est, cand, w, cell = ties[int(self._rng.integers(len(ties)))]
        self._count += 1
        logger.debug("tabular %s: %s W=%.1f cell %s (%.2f)", target, cand.label, w, cell, est)
        return make_plan(f"tabular_{self._count}", target, cand, w, {"cell": cell, "cell_estimate": est})

    def check(self, plan: BaselinePlan, step: int, readings: Mapping[str, float]) -> BaselineVerdict:
        """GRASPER's expectation of step ``step`` on ``readings``."""
        return check_step(plan, step, readings)

    def observe(self, plan: BaselinePlan, success: bool) -> None:
        """Count the scored outcome in the plan's cell."""
        cell = plan.params.get("cell")
        if not isinstance(cell, str):
            raise ValueError(f"`plan` has no tabular cell, got params {sorted(plan.params)}")
        counts = self._counts.setdefault(cell, [0, 0])
        counts[0] += int(bool(success))
        counts[1] += 1

    def save(self, path: Path) -> None:
        """Write the table as JSON (temp file in the same folder, then rename)."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(json.dumps({"counts": self._counts}, sort_keys=True, indent=1))
        tmp.replace(path)

    def load(self, path: Path) -> None:
        """Replace the table with the one saved at ``path``."""
        data = json.loads(Path(path).read_text())
        counts = data.get("counts") if isinstance(data, dict) else None
        if not isinstance(counts, dict) or not all(
            isinstance(v, list) and len(v) == 2 and all(isinstance(x, int) for x in v) for v in counts.values()
        ):
            raise ValueError(f"`path` {path!s} holds no tabular table")
        self._counts = {str(k): [int(v[0]), int(v[1])] for k, v in counts.items()}
