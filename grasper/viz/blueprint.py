"""The default layout of a trial recording: where a researcher starts.

It opens paused on the ``trial`` timeline (at the first trial, where the viewer puts the
cursor when it is paused), with the camera, the trial's readings, the text of its proof,
the quality functions and the success curve in view at once::

    | camera + fingers     | readings (mm)             | explanation (text) | tuning (text) |
    |                      | readings (force)          |   | graphs | readings | hand-eye |
    | success, tunings     | quality: one per parameter| trial log                          |

The 2-D plots have fixed visual bounds (:func:`grasper.viz.plot2d.visual_bounds`), the proof
graphs are laid out in code (:mod:`grasper.viz.proof_view`), so their force layout is off.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import rerun.blueprint as rrb

from grasper.viz import paths
from grasper.viz.plot2d import visual_bounds
from grasper.viz.quality_view import axis_title
from grasper.viz.readings import LEGEND_WIDTH

__all__ = ["default_blueprint", "READINGS_SIZE", "QUALITY_SIZE", "EXPLANATION_TEXT_TAB"]

READINGS_SIZE = (600.0, 170.0)  # view units of a readings plot (width, height)
QUALITY_SIZE = (600.0, 130.0)  # view units of a quality-function plot
EXPLANATION_TEXT_TAB = "Explanation (text)"
_GRAPH_BOUNDS = rrb.VisualBounds2D(x_range=[-420.0, 520.0], y_range=[-40.0, 1100.0])  # the top rows


def _graph_view(origin: str, name: str, bounds: rrb.VisualBounds2D | None) -> rrb.GraphView:
    ba = rrb.archetypes
    return rrb.GraphView(
        origin=origin, name=name, visual_bounds=bounds,
        force_link=ba.ForceLink(enabled=False), force_many_body=ba.ForceManyBody(enabled=False),
        force_position=ba.ForcePosition(enabled=False),
        force_collision_radius=ba.ForceCollisionRadius(enabled=False),
        force_center=ba.ForceCenter(enabled=False))


def _success_view() -> rrb.TimeSeriesView:
    """Successes at 1, failures at 0, tunings above; the legend below 0, where no data are."""
    return rrb.TimeSeriesView(
        origin=paths.METRICS, name="Success per trial, rolling rate, tunings (▲ increase, ▼ decrease)",
        axis_y=rrb.ScalarAxis(range=[-1.25, 1.5], zoom_lock=True),
        plot_legend=rrb.PlotLegend(corner="LeftBottom"))


def _plot_view(origin: str, name: str, size: tuple[float, float],
               right: float = 40.0) -> rrb.Spatial2DView:
    return rrb.Spatial2DView(origin=origin, name=name, background=[255, 255, 255],
                             visual_bounds=visual_bounds(*size, right=right))


def _log_view() -> rrb.TextLogView:
    """Level and text only: each line names its trial."""
    e = rrb.encodings
    return rrb.TextLogView(origin=paths.LOG, name="Trial log", columns=rrb.TextLogColumns(
        timeline_columns=[e.TimelineColumn(t, visible=False) for t in ("trial", "sim_time", "step", "log_time")],
        text_log_columns=[e.TextLogColumn("LogLevel"), e.TextLogColumn("Body"),
                          e.TextLogColumn("EntityPath", visible=False)]))


def _quality_views(parameters: Sequence[Any]) -> list[rrb.Spatial2DView]:
    return [_plot_view(paths.quality(p.name), f"Quality: {axis_title(p)}", QUALITY_SIZE)
            for p in parameters]


def default_blueprint(parameters: Sequence[Any] = ()) -> rrb.Blueprint:
    """The layout above; one quality view per parameter the theory declares (``name``,
    ``kind``, ``unit``: :class:`grasper.kb.Parameter`)."""
    middle: list[Any] = [
        _plot_view(paths.READINGS_MM, "Readings (mm) over the trial", READINGS_SIZE, LEGEND_WIDTH),
        _plot_view(paths.READINGS_FORCE, "Readings (force: drive units, MAX_FORCE scale) over the trial",
                   READINGS_SIZE, LEGEND_WIDTH),
        *_quality_views(parameters),
    ]
    proofs = rrb.Tabs(
        rrb.TextDocumentView(origin=paths.EXPLANATION_TEXT, name=EXPLANATION_TEXT_TAB),
        rrb.TextDocumentView(origin=paths.TUNING_TEXT, name="Tuning proof (text)"),
        _graph_view(paths.EXPLANATION_GRAPH, "Explanation (graph)", _GRAPH_BOUNDS),
        _graph_view(paths.TUNING_GRAPH, "Tuning proof (graph)", None),
        rrb.TimeSeriesView(origin=paths.READINGS_RUN, name="Readings over the run (sim_time)"),
        rrb.TimeSeriesView(origin=paths.HAND_EYE, name="Hand-eye offset learned (mm) over the trials"),
        active_tab=EXPLANATION_TEXT_TAB,
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(origin=paths.CAMERA, name="Camera: contours, n-gons, faces, pads"),
                _success_view(),
                row_shares=[1.6, 1.0]),
            rrb.Vertical(*middle, row_shares=[1.0, 1.0] + [0.9] * len(parameters)),
            rrb.Vertical(proofs, _log_view(), row_shares=[3.0, 1.0]),
            column_shares=[1.0, 1.25, 0.95]),
        rrb.TimePanel(timeline="trial", play_state="paused", state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )
