"""The Monte Carlo baseline: robust grasp choice in the style of Kehoe et al. / Dex-Net.

Candidates are the target's opposed face pairs (``plan.face_candidates``) times a
few openings from the sensed minimum (``2 * max(geometry.min_span)``) to the most
the gripper and the neighbours allow.  Each is scored on the same ``samples``
worlds drawn from the true noise model (:mod:`grasper.baselines.noise`, common
random numbers) with an analytic test:

* both pads land clear of the perturbed footprint (``max(left, right) < W'/2`` with
  ``W'`` the perturbed opening) and of the perturbed neighbours (nearest
  ``|u| >= W'/2 + pad thickness``);
* the grasp is antipodal: both perturbed face normals lie within the friction cone
  ``atan(mu)`` of the landed closing axis, for a sampled ``mu``;
* the pads still cover ``MIN_FACE_OVERLAP_MM / 2`` of both faces along ``v``.

The best fraction wins (ties: the larger mean clearance); a best fraction of 0
refuses.  It is given the noise model, which GRASPER never is.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

import numpy as np

from grasper import geometry, workcell
from grasper.baselines.noise import NoiseSamples, band_extent, draw_noise, true_frame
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
from grasper.perception import SENSING_ERROR_MM, ObjectFacts

__all__ = ["MonteCarloBaseline", "candidate_openings", "score_candidate"]

logger = logging.getLogger(__name__)

_N_OPENINGS = 4  # openings tried per face pair, minimum to maximum allowed


def _sigma_mm(obj: ObjectFacts) -> float:
    return (SENSING_ERROR_MM + obj.hausdorff_mm) / 3.0


def candidate_openings(
    cand: FaceCandidate, target: ObjectFacts, neighbours: Sequence[ObjectFacts], k: int = _N_OPENINGS
) -> list[float]:
    """``k`` openings (mm) from the sensed minimum to the largest allowed for ``cand``.

    None if the sensed minimum is wider than the gripper opens: the pair cannot be grasped.
    """
    band, pad = workcell.PAD_WIDTH_MM, workcell.PAD_THICKNESS_MM
    low = 2.0 * max(geometry.min_span(target.vertices_mm, cand.x_mm, cand.y_mm, cand.grasp_angle_deg, band))
    dist = geometry.closest_distance([o.vertices_mm for o in neighbours], cand.x_mm, cand.y_mm,
                                     cand.grasp_angle_deg, band)
    high = min(workcell.GRIPPER_MAX_OPENING_MM, 2.0 * (dist - pad))
    if low > workcell.GRIPPER_MAX_OPENING_MM:
        return []
    if high <= low:
        return [low]
    return [float(w) for w in np.linspace(low, high, k)]


def _face_devs(u: np.ndarray, v: np.ndarray, cand: FaceCandidate, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Per sample: the larger angle (rad) between a face's inward normal and the
    closing axis, and the pads' cover of both faces along v (mm)."""
    worst = np.zeros(u.shape[0])
    lo, hi = np.full(u.shape[0], -workcell.PAD_WIDTH_MM / 2.0), np.full(u.shape[0], workcell.PAD_WIDTH_MM / 2.0)
    for face, sign in ((cand.i, 1.0), (cand.j, -1.0)):
        a, b = face - 1, face % m
        du, dv = u[:, b] - u[:, a], v[:, b] - v[:, a]
        # CCW outward normal (dv, -du); the pad pushes against it: along +u for face i.
        nu, norm = dv, np.hypot(du, dv)
        worst = np.maximum(worst, np.arccos(np.clip(-sign * nu / norm, -1.0, 1.0)))
        lo = np.maximum(lo, np.minimum(v[:, a], v[:, b]))
        hi = np.minimum(hi, np.maximum(v[:, a], v[:, b]))
    return worst, hi - lo


def score_candidate(
    s: NoiseSamples, cand: FaceCandidate, target: ObjectFacts, neighbours: Sequence[ObjectFacts],
    openings: Sequence[float],
) -> list[tuple[float, float]]:
    """``(fraction passing, mean clearance mm)`` of each opening of ``cand`` over ``s``."""
    half_band, pad = workcell.PAD_WIDTH_MM / 2.0, workcell.PAD_THICKNESS_MM
    verts = np.asarray(target.vertices_mm, dtype=np.float64)
    u, v, _ = true_frame(s, verts, _sigma_mm(target), cand.x_mm, cand.y_mm, cand.grasp_angle_deg)
    left, right, _ = band_extent(u, v, half_band)
    reach = np.maximum(left, right)
    dev, cover = _face_devs(u, v, cand, verts.shape[0])
    held = (dev < np.arctan(s.mu)) & (cover >= MIN_FACE_OVERLAP_MM / 2.0) & (np.minimum(left, right) > 0.0)
    near = np.full(s.n, np.inf)
    for k, o in enumerate(neighbours, start=1):
        ou, ov, _ = true_frame(s, np.asarray(o.vertices_mm, dtype=np.float64), _sigma_mm(o),
                               cand.x_mm, cand.y_mm, cand.grasp_angle_deg, salt=k)
        near = np.minimum(near, band_extent(ou, ov, half_band)[2])
    out = []
    for w in openings:
        half = (w + s.gripper) / 2.0
        clear = np.minimum(half - reach, near - pad - half)
        ok = held & (clear > 0.0)
        out.append((float(ok.mean()), float(np.minimum(clear, 50.0).mean())))
    return out


class MonteCarloBaseline:
    """Robust grasp choice by sampling the true noise model (design.md section 5).

    Args:
        seed: Seeds the sampler; the same seed and call order give the same plans.
        samples: Worlds drawn per plan (shared by every candidate).
    """

    name = "montecarlo"

    def __init__(self, seed: int, samples: int = 64) -> None:
        if samples < 1:
            raise ValueError(f"`samples` must be >= 1, got {samples!r}")
        self._rng = np.random.default_rng([int(seed), 0x3C])
        self._samples = samples
        self._count = 0

    def plan(
        self, objects: Sequence[ObjectFacts], target: str, gripper_opening_mm: float
    ) -> BaselinePlan:
        """The candidate that passes the analytic test in the most sampled worlds.

        Raises:
            PlanningError: no candidate passes in any sampled world.
        """
        obj, neighbours = split_scene(objects, target)
        s = draw_noise(self._rng, self._samples)
        best: tuple[float, float, float] | None = None
        chosen: tuple[FaceCandidate, float] | None = None
        for cand in face_candidates(obj):
            widths = candidate_openings(cand, obj, neighbours)
            for w, (frac, clear) in zip(widths, score_candidate(s, cand, obj, neighbours, widths), strict=True):
                key = (frac, clear, -cand.angle_deg)
                if best is None or key > best:
                    best, chosen = key, (cand, w)
        if best is None or chosen is None or best[0] <= 0.0:
            raise PlanningError(f"no sampled world lets a grasp of {target} pass ({self._samples} samples)")
        self._count += 1
        cand, w = chosen
        logger.debug("montecarlo %s: %s W=%.1f fraction=%.2f", target, cand.label, w, best[0])
        return make_plan(f"montecarlo_{self._count}", target, cand, w,
                         {"robustness": best[0], "mean_clearance_mm": best[1], "samples": self._samples})

    def check(self, plan: BaselinePlan, step: int, readings: Mapping[str, float]) -> BaselineVerdict:
        """GRASPER's expectation of step ``step`` on ``readings``."""
        return check_step(plan, step, readings)

    def observe(self, plan: BaselinePlan, success: bool) -> None:
        """Nothing to learn: the noise model is given."""

