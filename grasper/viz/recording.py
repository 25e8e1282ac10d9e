"""rerun recordings of grasp trials: entity paths, the default blueprint, loggers.

Entity paths mirror the data flow (perception -> plan -> execution -> refinement)::

    camera/image               the overhead image (static per trial)
    camera/contours            sensed contours (pixels)
    camera/ngons               n-gon approximations (pixels)
    camera/face_pairs          the target's faces (candidate pairs), the chosen pair highlighted
    camera/fingers/planned     planned pad footprints
    camera/fingers/actual      pad footprints from the encoder readings
    readings/<name>            monitored readings as time series (timeline sim_time)
    proof/explanation          the explanation as a graph (+ proof/explanation_text)
    proof/tuning               the qualitative tuning proof (+ proof/tuning_text)
    quality/<parameter>        each parameter's quality function as it changes
    metrics/success, metrics/success_rate   the learning curve (timeline trial)
    log                        one text line per trial event

Timelines: ``trial`` (sequence), ``step`` (operator index) and ``sim_time``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import rerun as rr
import rerun.blueprint as rrb

__all__ = ["APP_ID", "default_blueprint", "TrialRecorder"]

APP_ID = "grasper_trials"
_GREEN, _RED, _BLUE, _ORANGE, _GREY = [40, 180, 60], [220, 50, 40], [40, 110, 230], [240, 150, 20], [150, 150, 150]


def default_blueprint() -> rrb.Blueprint:
    """Camera + fingers on the left, readings and curve in the middle, proofs on the right."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(origin="/camera", name="Camera, contours, n-gons, fingers"),
                rrb.Spatial2DView(origin="/quality", name="Quality functions"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="/readings", name="Monitored readings"),
                rrb.TimeSeriesView(origin="/metrics", name="Success"),
                rrb.TextLogView(origin="/log", name="Trial log"),
            ),
            rrb.Tabs(
                rrb.GraphView(origin="/proof/explanation", name="Explanation"),
                rrb.GraphView(origin="/proof/tuning", name="Tuning proof"),
                rrb.TextDocumentView(origin="/proof/explanation_text", name="Explanation (text)"),
                rrb.TextDocumentView(origin="/proof/tuning_text", name="Tuning proof (text)"),
            ),
        ),
        collapse_panels=True,
    )


def _closed(points: npt.ArrayLike) -> list[list[float]]:
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.vstack([p, p[:1]]).tolist() if len(p) else []


class TrialRecorder:
    """Writes one `.rrd` file for a run of trials (an explicit stream, no global state)."""

    def __init__(self, path: str | os.PathLike[str], *, recording_id: str | None = None) -> None:
        self.path = os.fspath(path)
        os.makedirs(os.path.dirname(self.path) or ".", exist_ok=True)
        self.rec = rr.RecordingStream(APP_ID, recording_id=recording_id)
        self.rec.save(self.path, default_blueprint=default_blueprint())
        self.rec.log("metrics/success_rate", rr.SeriesLines(colors=[_BLUE], names="rolling success"), static=True)
        self.rec.log("metrics/success", rr.SeriesPoints(colors=[_GREEN], names="trial success"), static=True)

    # -- time --------------------------------------------------------------------------
    def set_trial(self, trial: int) -> None:
        self.rec.set_time("trial", sequence=trial)

    def set_sim_time(self, seconds: float, step: int | None = None) -> None:
        self.rec.set_time("sim_time", duration=float(seconds))
        if step is not None:
            self.rec.set_time("step", sequence=step)

    # -- perception --------------------------------------------------------------------
    def log_scene(self, image: npt.NDArray[Any], to_px: Any, contours_mm: Sequence[npt.ArrayLike],
                  ngons_mm: Sequence[npt.ArrayLike], labels: Sequence[str]) -> None:
        """Image plus contours and n-gons; `to_px` maps (N,2) table mm to (N,2) pixels."""
        self.rec.log("camera/image", rr.Image(image))
        self.rec.log("camera/contours", rr.LineStrips2D(
            [_closed(to_px(np.asarray(c))) for c in contours_mm], colors=[_GREY], radii=0.4))
        self.rec.log("camera/ngons", rr.LineStrips2D(
            [_closed(to_px(np.asarray(v))) for v in ngons_mm], colors=[_BLUE], radii=0.8,
            labels=list(labels), show_labels=True))

    def log_face_pairs(self, faces_px: Sequence[npt.ArrayLike], chosen: Sequence[int]) -> None:
        """The target's faces (each a (2,2) segment in pixels): every pair of them is a
        candidate grasping pair; the faces of the chosen pair are highlighted."""
        strips = [np.asarray(f, dtype=np.float64).reshape(2, 2).tolist() for f in faces_px]
        colors = [_ORANGE if i in chosen else [200, 200, 120] for i in range(len(strips))]
        radii = [1.2 if i in chosen else 0.5 for i in range(len(strips))]
        self.rec.log("camera/face_pairs", rr.LineStrips2D(strips, colors=colors, radii=radii))

    def log_fingers(self, which: str, pads_px: Sequence[npt.ArrayLike]) -> None:
        """Pad footprints (each a (4,2) polygon in pixels); `which` is planned or actual."""
        color = _GREEN if which == "planned" else _RED
        self.rec.log(f"camera/fingers/{which}", rr.LineStrips2D(
            [_closed(p) for p in pads_px], colors=[color], radii=1.0))

    # -- execution ---------------------------------------------------------------------
    def log_reading(self, name: str, t_s: float, value: float) -> None:
        self.set_sim_time(t_s)
        self.rec.log(f"readings/{name}", rr.Scalars(float(value)))

    def log_series(self, name: str, times_s: Sequence[float], values: Sequence[float]) -> None:
        """A whole trace at once (columnar; cheap for hundreds of samples)."""
        if not len(times_s):
            return
        self.rec.send_columns(
            f"readings/{name}",
            indexes=[rr.TimeColumn("sim_time", duration=np.asarray(times_s, dtype=np.float64))],
            columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)),
        )

    # -- reasoning ---------------------------------------------------------------------
    def log_graph(self, which: str, node_ids: Sequence[str], labels: Sequence[str],
                  edges: Sequence[tuple[str, str]], text: str) -> None:
        """A proof (`which` = explanation | tuning) as a graph and as text."""
        self.rec.log(f"proof/{which}", rr.GraphNodes(list(node_ids), labels=list(labels)),
                     rr.GraphEdges([tuple(e) for e in edges], graph_type="directed"))
        self.rec.log(f"proof/{which}_text", rr.TextDocument(f"```\n{text}\n```",
                                                             media_type=rr.MediaType.MARKDOWN))

    def log_quality(self, parameter: str, xs: Sequence[float], qs: Sequence[float]) -> None:
        """A parameter's quality function, x = parameter value, y = quality (scaled for view)."""
        if not len(xs):
            return
        pts = np.column_stack([np.asarray(xs, float), -40.0 * np.asarray(qs, float)])
        self.rec.log(f"quality/{parameter}", rr.LineStrips2D([pts.tolist()], colors=[_ORANGE],
                                                             labels=[parameter], show_labels=True))

    def log_outcome(self, trial: int, success: bool, rolling_rate: float, text: str) -> None:
        self.set_trial(trial)
        self.rec.log("metrics/success", rr.Scalars(1.0 if success else 0.0))
        self.rec.log("metrics/success_rate", rr.Scalars(float(rolling_rate)))
        self.rec.log("log", rr.TextLog(text, level=rr.TextLogLevel.INFO if success else rr.TextLogLevel.WARN))

    def close(self) -> None:
        self.rec.disconnect()
