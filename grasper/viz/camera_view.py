"""The camera panel: the picture, what perception made of it, and three pad layers.

* **planned approach**: the pads at the pose of ``move_to`` and the opening of ``open_to``
  (where the plan lowers the open gripper);
* **planned grip**: the same pose at the opening the ``close`` monitor expects (the centre
  of its ``|opening - c| =< tol`` band: where the pads should stop on the faces);
* **actual grip**: the arm's own pose after the descent (nominal kinematics of the
  encoders) at the final opening of ``close`` (the gripper encoder), or of the descent
  when the plan stopped there.  These are what the arm measured, not the simulator's
  truth: a pose error the encoders cannot see does not show, a grip that closed or
  stalled elsewhere than planned does.

Every layer is named in a legend drawn in the image's corner.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import rerun as rr

from grasper.viz import paths
from grasper.viz.plot2d import format_number, text_column
from grasper.viz.readings import parse_expectation
from grasper.workcell import PAD_THICKNESS_MM, PAD_WIDTH_MM

__all__ = ["pad_footprints_mm", "face_segments_mm", "planned_grip_opening_mm", "camera_layers",
           "COLORS"]

COLORS = {
    "contours": [150, 150, 150], "ngons": [40, 110, 230], "faces": [205, 195, 110],
    "chosen_faces": [240, 150, 20], "planned_approach": [40, 170, 60],
    "planned_grip": [0, 165, 200], "actual_grip": [215, 30, 30],
}
_LEGEND_X_PX = 165.0  # centre of the legend's column, image pixels from the left
ToPx = Callable[[npt.NDArray[np.float64]], npt.NDArray[np.float64]]


def pad_footprints_mm(x_mm: float, y_mm: float, angle_deg: float,
                      opening_mm: float) -> list[npt.NDArray[np.float64]]:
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


def face_segments_mm(vertices: Sequence[Sequence[float]]) -> list[npt.NDArray[np.float64]]:
    """Face i of an n-gon is the segment from vertex i to vertex i+1 ((2,2) mm)."""
    p = np.asarray(vertices, dtype=np.float64)
    return [np.array([p[i], p[(i + 1) % len(p)]]) for i in range(len(p))]


def planned_grip_opening_mm(operators: Sequence[Any]) -> float | None:
    """Where the ``close`` monitor expects the opening to end (its band's centre), or None.

    >>> from types import SimpleNamespace as S
    >>> planned_grip_opening_mm([S(name="close", monitor=S(expectation="|opening - 27.3| =< 4.0"))])
    27.3
    """
    for op in operators:
        if op.name == "close" and op.monitor is not None:
            parsed = parse_expectation(op.monitor.expectation)
            if parsed is not None and parsed[0] == "opening" and None not in parsed[1:]:
                lo, hi = parsed[1], parsed[2]
                assert lo is not None and hi is not None
                return round(0.5 * (lo + hi), 9)
    return None


def _closed(points: npt.ArrayLike) -> list[list[float]]:
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.vstack([p, p[:1]]).tolist() if len(p) else []


def _op(operators: Sequence[Any], name: str) -> Any | None:
    return next((op for op in operators if op.name == name), None)


def _pads(to_px: ToPx, x: float, y: float, a: float, w: float, color: list[int]) -> rr.LineStrips2D:
    return rr.LineStrips2D([_closed(to_px(q)) for q in pad_footprints_mm(x, y, a, w)],
                           colors=[color], radii=1.1, draw_order=4.0)


def _actual(execution: Any) -> tuple[Any, float, str] | None:
    """The encoder pose after the descent, the final opening, and what it was."""
    descent = next((s for s in execution.steps if s.operator == "descend" and s.pose is not None), None)
    if descent is None:
        return None
    close = next((s for s in execution.steps if s.operator == "close"), None)
    if close is not None and getattr(close.trace, "final_opening_mm", None) is not None:
        how = "gripped at" if getattr(close.trace, "stalled", False) else "closed to"
        return descent.pose, float(close.trace.final_opening_mm), how
    opening = getattr(descent.trace, "final_opening_mm", None)
    return descent.pose, float(opening or 0.0), "descent stopped, open"


def camera_layers(to_px: ToPx, objects: Sequence[Any], plan: Any, execution: Any, *,
                  image_height_px: int) -> dict[str, Any]:
    """Every camera entity of a planned trial: path -> archetype (rr.Clear if absent); the
    legend goes under the image, so it hides nothing."""
    out: dict[str, Any] = {
        paths.CONTOURS: rr.LineStrips2D([_closed(to_px(np.asarray(o.contour_mm))) for o in objects],
                                        colors=[COLORS["contours"]], radii=0.4),
        paths.NGONS: rr.LineStrips2D([_closed(to_px(np.asarray(o.vertices_mm))) for o in objects],
                                     colors=[COLORS["ngons"]], radii=0.8,
                                     labels=[o.name for o in objects], show_labels=True),
    }
    target = next(o for o in objects if o.name == plan.target)
    chosen = {int(f[1:]) - 1 for f in str(plan.params.get("face_pair", "")).split("-") if f[1:].isdigit()}
    faces = face_segments_mm(target.vertices_mm)
    out[paths.FACE_PAIRS] = rr.LineStrips2D(
        [to_px(f).tolist() for f in faces], draw_order=3.0,
        colors=[COLORS["chosen_faces"] if i in chosen else COLORS["faces"] for i in range(len(faces))],
        radii=[1.3 if i in chosen else 0.5 for i in range(len(faces))])
    legend = [("contours", "sensed contours"), ("ngons", "n-gons (perception)"),
              ("faces", "target's faces"), ("chosen_faces", "chosen face pair")]
    move, open_to = _op(plan.operators, "move_to"), _op(plan.operators, "open_to")
    grip = planned_grip_opening_mm(plan.operators)
    actual = _actual(execution)
    for key, shown in ((paths.PLANNED_APPROACH, move is not None and open_to is not None),
                       (paths.PLANNED_GRIP, move is not None and grip is not None),
                       (paths.ACTUAL_GRIP, actual is not None)):
        out[key] = rr.Clear(recursive=False) if not shown else None
    if move is not None and open_to is not None:
        a = move.args
        out[paths.PLANNED_APPROACH] = _pads(to_px, a["x_mm"], a["y_mm"], a["angle_deg"],
                                            open_to.args["width_mm"], COLORS["planned_approach"])
        legend.append(("planned_approach", f"planned approach, open {format_number(open_to.args['width_mm'], 1)} mm"))
    if move is not None and grip is not None:
        a = move.args
        out[paths.PLANNED_GRIP] = _pads(to_px, a["x_mm"], a["y_mm"], a["angle_deg"], grip,
                                        COLORS["planned_grip"])
        legend.append(("planned_grip", f"planned grip, {format_number(grip, 1)} mm (close monitor)"))
    if actual is not None:
        pose, width, how = actual
        out[paths.ACTUAL_GRIP] = _pads(to_px, pose.x_mm, pose.y_mm, pose.angle_deg, width,
                                       COLORS["actual_grip"])
        legend.append(("actual_grip", f"actual grip (encoders), {how} {format_number(width, 1)} mm"))
    out[paths.CAMERA_LEGEND] = text_column(_LEGEND_X_PX, image_height_px + 16.0, [t for _, t in legend],
                                           [COLORS[k] for k, _ in legend], line=20.0)
    return out
