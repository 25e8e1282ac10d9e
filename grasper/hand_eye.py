"""The camera-to-arm offset a workcell learns by putting grasped pieces back and looking.

The camera and the arm of a workcell disagree by a near-constant offset: a point the
camera sees at ``p`` is not where the arm's finger tips go when told ``p`` (the camera's
mounting, the arm's joint offsets; the camera model's own bound is 7 mm,
:mod:`grasper.perception.error_bounds`).  No tuning of plan parameters can remove it:
along every closing axis it moves the piece toward one pad, whichever way the axis
points.  A grasp can measure it, though.  Closing the pads centres the piece between
them along the closing axis, so after a grasp whose expectations all held the trial loop
lowers the piece back to the table where it was grasped, releases it, parks the arm and
looks again (:meth:`grasper.rig.Rig.put_back`, :meth:`~grasper.rig.Rig.look_again`).
How far the seen piece's centre in the pad band lies from the commanded grasp point
along the closing axis ``u`` is then ``-d . u``, with ``d`` the offset to add to what
the camera sees (:func:`put_back_offset`).  One look gives one component of ``d``; looks
along different axes give both (:func:`fit_offset`: least squares with a prior on
``d``; a look far from the fit, a piece that turned or slid when released, is left out).

Each workcell's looks and fitted offset are learned knowledge: the trial loop keeps them
in the knowledge base's ``hand_eye.pl`` (``prolog/hand_eye.pl``), written atomically
after each look, and moves every perceived outline by the offset before the scene is
asserted (:meth:`HandEye.correct`).  So nothing about uncertainty is reasoned about
while planning or executing: the planner sees a scene in the arm's frame.  Only
GRASPER's learning runs look again and refit; a run with learning off uses the offset
its knowledge base holds for the workcell, as it uses the learned preferences.

This module is planner side: it never imports ``grasper.sim`` (design.md, "the wall").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from grasper import geometry
from grasper.perception.facts import PerceptionResult
from grasper.perception.pipeline import SENSING_ERROR_MM
from grasper.workcell import PAD_WIDTH_MM

__all__ = ["Look", "Fit", "HandEye", "fit_offset", "put_back_offset", "shifted",
           "WINDOW_LOOKS", "PRIOR_SD_MM", "LOOK_SD_MM", "GATE_MM"]

WINDOW_LOOKS = 50  # looks kept per workcell, the latest (a bumped camera is relearned)
PRIOR_SD_MM = 2.0  # mm per axis: the offset before any look (the calibration's typical 1-2 mm, and the arm's)
LOOK_SD_MM = SENSING_ERROR_MM / 2.0  # mm: one look's error (the mean of two sensed edges, each within 1.5 mm)
GATE_MM = 2.0 * SENSING_ERROR_MM  # mm: a look further than this from the fit is not a piece the pads centred
_REFITS = 3  # rounds of fitting and gating (the kept set is stable after one or two)


@dataclass(frozen=True, slots=True)
class Look:
    """One put-back look: after ``trial`` the piece lay ``offset_mm`` from the commanded
    grasp point along the closing axis at ``axis_deg`` (table frame, CCW from +x)."""

    trial: int
    axis_deg: float
    offset_mm: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.axis_deg) and math.isfinite(self.offset_mm)):
            raise ValueError(f"a look's axis and offset must be finite, got {self.axis_deg!r}, {self.offset_mm!r}")


@dataclass(frozen=True, slots=True)
class Fit:
    """The offset ``(dx_mm, dy_mm)`` to add to what the camera sees, fitted to ``used`` looks."""

    dx_mm: float = 0.0
    dy_mm: float = 0.0
    used: int = 0


def _axis(deg: float) -> tuple[float, float]:
    a = math.radians(deg)
    return math.cos(a), math.sin(a)


def fit_offset(looks: Sequence[Look]) -> Fit:
    """The offset that best explains ``looks``: least squares with a zero-mean prior.

    Each look says ``-d . u = offset_mm`` (``LOOK_SD_MM``); the prior holds ``d`` near 0
    (``PRIOR_SD_MM`` per axis), so one look moves only its own axis's component and no
    look leaves ``d`` at 0.  Looks more than ``GATE_MM`` from the fit are left out and
    the rest refitted.

    >>> looks = [Look(0, 0.0, -2.0), Look(1, 90.0, -1.0), Look(2, 45.0, -2.1), Look(3, 0.0, 9.0)]
    >>> f = fit_offset(looks)
    >>> round(f.dx_mm, 1), round(f.dy_mm, 1), f.used    # the fourth look is not a centred piece
    (1.8, 1.0, 3)
    """
    if not looks:
        return Fit()
    u = np.array([_axis(k.axis_deg) for k in looks])
    m = np.array([k.offset_mm for k in looks])
    keep = np.ones(len(looks), dtype=bool)
    d = np.zeros(2)
    for _ in range(_REFITS):
        a, b = u[keep], m[keep]
        info = np.eye(2) / PRIOR_SD_MM**2 + a.T @ a / LOOK_SD_MM**2
        d = np.linalg.solve(info, a.T @ -b / LOOK_SD_MM**2)
        new = np.abs(m + u @ d) <= GATE_MM
        if not new.any() or (new == keep).all():
            break
        keep = new
    return Fit(float(d[0]), float(d[1]), int(keep.sum()))


def put_back_offset(objects: Sequence[Any], x_mm: float, y_mm: float, angle_deg: float) -> float | None:
    """Where the seen piece put back at the grasp ``(x_mm, y_mm, angle_deg)`` lies along the
    closing axis: its extent's centre in the pad band, from the grasp point (mm).

    The piece is the one perceived object whose part in the pad band reaches across the
    grasp point along the closing axis, as the part the pads closed on does (the grasp
    point itself may lie off a small piece, where the pads were shifted along its faces);
    ``None`` if no object or more than one does (the piece was not put back where it was
    grasped, or it cannot be told apart).

    >>> class O:
    ...     vertices_mm = ((8.0, -5.0), (28.0, -5.0), (28.0, 5.0), (8.0, 5.0))
    >>> put_back_offset([O()], 20.0, 0.0, 0.0)     # x from -12 to +8 of the grasp point
    -2.0
    >>> put_back_offset([O()], 20.0, 8.0, 0.0)     # 3 mm off the piece, the band still on it
    -2.0
    """
    spans = []
    for o in objects:
        plus, minus, _, _ = geometry.grasp_site(list(o.vertices_mm), [], x_mm, y_mm, angle_deg,
                                                PAD_WIDTH_MM, 1, 1, 0.0, 0.0)
        if plus > 0.0 and minus > 0.0:
            spans.append((plus - minus) / 2.0)
    return spans[0] if len(spans) == 1 else None


def shifted(seen: PerceptionResult, dx_mm: float, dy_mm: float) -> PerceptionResult:
    """``seen`` with every object's n-gon and contour moved by ``(dx_mm, dy_mm)``."""
    if dx_mm == 0.0 and dy_mm == 0.0:
        return seen
    d = np.array([dx_mm, dy_mm])
    objects = tuple(replace(o, vertices_mm=tuple((x + dx_mm, y + dy_mm) for x, y in o.vertices_mm),
                            contour_mm=o.contour_mm + d) for o in seen.objects)
    return replace(seen, objects=objects)


class HandEye:
    """One workcell's hand-eye offset, kept in a knowledge base (``kb.hand_eye_*``).

    Args:
        kb: The open :class:`~grasper.kb.KnowledgeBase` (it loaded ``hand_eye.pl``).
        workcell: The workcell's name in the file (``RigConfig.workcell``).
    """

    def __init__(self, kb: Any, workcell: str) -> None:
        if not workcell:
            raise ValueError("`workcell` must be a non-empty name")
        self.kb, self.workcell = kb, workcell
        self.looks = [Look(t, a, m) for t, a, m in kb.hand_eye_looks(workcell)]
        self.fit = fit_offset(self.looks)

    def correct(self, seen: PerceptionResult) -> PerceptionResult:
        """``seen`` moved into the arm's frame by the workcell's offset."""
        return shifted(seen, self.fit.dx_mm, self.fit.dy_mm)

    def observe(self, trial: int, seen: PerceptionResult, x_mm: float, y_mm: float,
                angle_deg: float) -> dict[str, Any]:
        """Learn from the look ``seen`` after ``trial`` put its piece back at the grasp.

        The look joins the workcell's latest ``WINDOW_LOOKS``, the offset is refitted and
        both are saved (atomically).  Returns what the trial record keeps of it.
        """
        before = self.fit
        offset = put_back_offset(seen.objects, x_mm, y_mm, angle_deg)
        if offset is not None:
            look = Look(trial, round(float(angle_deg), 3), round(offset, 3))  # 1 um: far below a look's error
            self.looks = [*self.looks, look][-WINDOW_LOOKS:]
            self.fit = fit_offset(self.looks)
            self.kb.save_hand_eye(self.workcell, [(k.trial, k.axis_deg, k.offset_mm) for k in self.looks],
                                  (round(self.fit.dx_mm, 3), round(self.fit.dy_mm, 3), self.fit.used))
        return {"look_mm": offset, "axis_deg": float(angle_deg),
                "applied_mm": [before.dx_mm, before.dy_mm],
                "fitted_mm": [self.fit.dx_mm, self.fit.dy_mm], "looks_used": self.fit.used}
