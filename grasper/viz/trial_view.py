"""What one trial puts into the rerun recording (entity paths: grasper.viz.recording)."""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from grasper.errors import GrasperError
from grasper.records import TrialRecord
from grasper.viz.recording import TrialRecorder
from grasper.workcell import PAD_THICKNESS_MM, PAD_WIDTH_MM

__all__ = ["pad_footprints_mm", "log_trial", "TUNABLE_PARAMETERS"]

logger = logging.getLogger(__name__)

TUNABLE_PARAMETERS = ("opening_width", "grasp_faces")  # quality functions drawn per trial


def pad_footprints_mm(x_mm: float, y_mm: float, angle_deg: float, opening_mm: float) -> list[npt.NDArray[np.float64]]:
    """The two pad footprints (each (4,2) mm, table frame) of a grasp pose.

    `angle_deg` is the closing axis; the pads' inner faces are `opening_mm` apart.

    >>> [p.round(1).tolist() for p in pad_footprints_mm(0, 0, 0, 10)][0]
    [[5.0, -10.0], [13.0, -10.0], [13.0, 10.0], [5.0, 10.0]]
    """
    a = math.radians(angle_deg)
    u = np.array([math.cos(a), math.sin(a)])  # closing axis
    v = np.array([-u[1], u[0]])  # along the grasped face
    c = np.array([x_mm, y_mm], dtype=np.float64)
    pads = []
    for side in (1.0, -1.0):
        inner = c + side * u * opening_mm / 2.0
        outer = inner + side * u * PAD_THICKNESS_MM
        w = v * PAD_WIDTH_MM / 2.0
        pads.append(np.array([inner - w, outer - w, outer + w, inner + w]))
    return pads


def _faces(vertices: Sequence[Sequence[float]]) -> list[npt.NDArray[np.float64]]:
    p = np.asarray(vertices, dtype=np.float64)
    return [np.array([p[i], p[(i + 1) % len(p)]]) for i in range(len(p))]


def log_trial(rec: TrialRecorder, record: TrialRecord, *, image: npt.NDArray[Any], calibration: Any,
              objects: Sequence[Any], plan: Any, execution: Any, refinement: Any, kb: Any) -> None:
    """Log a finished trial: scene, plan, readings, proofs and quality functions."""
    rec.set_trial(record.index)
    to_px = calibration.table_to_pixel
    rec.log_scene(image, to_px, [o.contour_mm for o in objects], [o.vertices_mm for o in objects],
                  [o.name for o in objects])
    target = next(o for o in objects if o.name == plan.target)
    faces = _faces(target.vertices_mm)
    chosen = [int(f[1:]) - 1 for f in str(plan.params.get("face_pair", "")).split("-") if f[1:].isdigit()]
    rec.log_face_pairs([to_px(f) for f in faces], chosen)
    p = plan.params
    if {"grasp_x_mm", "grasp_y_mm", "grasp_angle_deg", "opening_width_mm"} <= set(p):
        planned = pad_footprints_mm(p["grasp_x_mm"], p["grasp_y_mm"], p["grasp_angle_deg"], p["opening_width_mm"])
        rec.log_fingers("planned", [to_px(q) for q in planned])
    actual = [s for s in execution.steps if s.pose is not None]
    if actual:
        s = actual[-1]
        pads = pad_footprints_mm(s.pose.x_mm, s.pose.y_mm, s.pose.angle_deg, s.trace.final_opening_mm)
        rec.log_fingers("actual", [to_px(q) for q in pads])
    _log_traces(rec, execution)
    text, graph = kb.explanation(plan)
    rec.log_graph("explanation", graph.node_ids, graph.labels, graph.edges, text)
    if refinement is not None:
        g = refinement.tuning_proof_graph
        rec.log_graph("tuning", g.node_ids, g.labels, g.edges, refinement.tuning_proof_text)
    for param in TUNABLE_PARAMETERS:
        try:
            q = kb.quality_function(param)
        except GrasperError as err:  # a parameter without a quality function in this context
            logger.debug("no quality function for %s: %s", param, err)
            continue
        rec.log_quality(param, q.x, q.quality)


def _log_traces(rec: TrialRecorder, execution: Any) -> None:
    """The monitored readings of each operator on one continuous sim_time axis."""
    offset = 0.0
    for step in execution.steps:
        samples = getattr(step.trace, "samples", ())
        if not samples:
            continue
        t = np.array([s.t_s for s in samples]) + offset
        rec.log_series("zed_height_mm", t, [s.height_mm for s in samples])
        rec.log_series("zed_force", t, [s.force for s in samples])
        rec.log_series("opening_mm", t, [s.opening_mm for s in samples])
        rec.log_series("grip_force", t, [s.grip_force for s in samples])
        offset = float(t[-1]) + 0.01
