"""The Monte Carlo baseline prefers robust face pairs and openings."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import MultiPoint

from grasper import geometry
from grasper.baselines import MonteCarloBaseline
from grasper.baselines.montecarlo import candidate_openings, score_candidate
from grasper.baselines.noise import band_extent, draw_noise
from grasper.baselines.plan import face_candidates
from grasper.errors import PlanningError

from .scenes import rectangle, trapezoid


def test_band_extent_matches_geometry() -> None:
    rng = np.random.default_rng(5)
    for _ in range(20):
        ang = np.sort(rng.uniform(0, 2 * np.pi, 7))
        rad = rng.uniform(5, 30, 7)
        pts = np.c_[rad * np.cos(ang) + rng.uniform(-20, 20), rad * np.sin(ang) + rng.uniform(-20, 20)]
        pts = np.array(MultiPoint(pts).convex_hull.exterior.coords[:-1])  # convex: one part in the band
        left, right, near = band_extent(pts[None, :, 0], pts[None, :, 1], 10.0)
        assert (left[0], right[0]) == pytest.approx(geometry.min_span(pts.tolist(), 0, 0, 0, 20.0), abs=1e-6)
        d = geometry.closest_distance([pts.tolist()], 0, 0, 0, 20.0)
        assert near[0] == pytest.approx(np.inf if d == geometry.NO_NEIGHBOUR_MM else d, abs=1e-6)


def test_prefers_parallel_faces() -> None:
    scene = [trapezoid("o1", 330, 0)]
    plan = MonteCarloBaseline(seed=1).plan(scene, "o1", 10.0)
    assert plan.params["face_pair"] == "f1-f3"
    s = draw_noise(np.random.default_rng(2), 100)
    slanted = next(c for c in face_candidates(scene[0]) if c.label == "f2-f4")
    best_slanted = max(f for f, _ in score_candidate(s, slanted, scene[0], [], [60.0, 90.0]))
    assert best_slanted < 0.95 < plan.params["robustness"]


def test_prefers_a_margin_over_the_minimum_opening() -> None:
    target = rectangle("o1", 330, 0, 40, 20)
    scene = [target, rectangle("o2", 330, 45, 40, 20), rectangle("o3", 330, -45, 40, 20)]
    plan = MonteCarloBaseline(seed=1).plan(scene, "o1", 10.0)
    cand = next(c for c in face_candidates(target) if c.label == plan.params["face_pair"])
    widths = candidate_openings(cand, target, scene[1:])
    assert plan.params["opening_width_mm"] > widths[0] + 2.0
    scores = score_candidate(draw_noise(np.random.default_rng(0), 100), cand, target, scene[1:], widths)
    assert scores[0][0] < 0.6 < plan.params["robustness"]


def test_same_seed_same_plan_and_refusal_when_nothing_passes() -> None:
    scene = [rectangle("o1", 330, 0, 40, 20), rectangle("o2", 330, 14, 40, 2), rectangle("o3", 330, -14, 40, 2),
             rectangle("o4", 352, 0, 2, 60), rectangle("o5", 308, 0, 2, 60)]
    a = MonteCarloBaseline(seed=4).plan(scene[:1], "o1", 10.0)
    b = MonteCarloBaseline(seed=4).plan(scene[:1], "o1", 10.0)
    assert a.params == b.params
    with pytest.raises(PlanningError, match="no sampled world"):
        MonteCarloBaseline(seed=4).plan(scene, "o1", 10.0)


def test_no_candidate_opening_wider_than_the_gripper() -> None:
    """A face pair whose sensed span exceeds the gripper's opening yields no opening at all
    (the tabular baseline once commanded 114 mm and the arm refused it)."""
    import numpy as np

    from grasper.baselines.montecarlo import candidate_openings
    from grasper.baselines.plan import face_candidates
    from grasper.perception import ObjectFacts
    from grasper.workcell import GRIPPER_MAX_OPENING_MM

    long_bar = ((300.0, 0.0), (420.0, 0.0), (420.0, 20.0), (300.0, 20.0))
    obj = ObjectFacts(name="o1", vertices_mm=long_bar, contour_mm=np.array(long_bar), hausdorff_mm=0.0, n=4)
    widths = [w for cand in face_candidates(obj) for w in candidate_openings(cand, obj, [])]
    assert widths, "the bar's narrow side fits the gripper"
    assert max(widths) <= GRIPPER_MAX_OPENING_MM
