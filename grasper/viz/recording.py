"""rerun recordings of grasp trials: the stream, its timelines, the learning curve.

One :class:`TrialRecorder` writes one ``.rrd`` file for a run (an explicit stream, no
global state) with the default layout of :mod:`grasper.viz.blueprint`; entity paths are
in :mod:`grasper.viz.paths`; what one trial logs is :func:`grasper.viz.trial_view.log_trial`.

Timelines:

* ``trial`` (sequence): the trial index.  Every per-trial entity is logged at its trial.
* ``sim_time`` (duration): controller time of the recorded operator traces, counted on
  across the run (trial k starts where trial k-1's traces ended), so a run's readings form
  one line instead of restarting at 0 s each trial.
* ``step`` (sequence): every executed operator of the run, counted from 0.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import rerun as rr

from grasper.viz import paths
from grasper.viz.blueprint import default_blueprint

__all__ = ["APP_ID", "TrialRecorder"]

APP_ID = "grasper_trials"
_GREEN, _RED, _BLUE = [40, 170, 60], [215, 30, 30], [40, 110, 230]
_TUNING_LEVEL = 1.25  # y of the tuning markers in the success plot (above the 0/1 dots)
_TRIAL_GAP_S = 0.5  # sim_time between two trials' traces (s)
_PARAMETER_COLORS = ([235, 140, 20], [150, 60, 190], [0, 150, 170], [120, 90, 40], [200, 60, 140])
# Entities a trial without a plan (refused, or an error) must not show from an earlier trial.
PER_TRIAL = (paths.CAMERA, paths.READINGS_MM, paths.READINGS_FORCE, paths.EXPLANATION_GRAPH,
             paths.TUNING_GRAPH, paths.QUALITY)


class TrialRecorder:
    """Writes one ``.rrd`` file for a run of trials.

    Args:
        path: the ``.rrd`` file to write.
        recording_id: rerun's recording id (random if None).
        parameters: the theory's plan parameters (``name``, ``kind``, ``unit``;
            :meth:`grasper.kb.KnowledgeBase.parameters`): one quality view each.
    """

    def __init__(self, path: str | os.PathLike[str], *, recording_id: str | None = None,
                 parameters: Sequence[Any] = ()) -> None:
        self.path = os.fspath(path)
        os.makedirs(os.path.dirname(self.path) or ".", exist_ok=True)
        self.rec = rr.RecordingStream(APP_ID, recording_id=recording_id)
        self.rec.save(self.path, default_blueprint=default_blueprint(parameters))
        self.sim_time_s = 0.0  # where the next trial's traces start on sim_time
        self.step = 0  # the run's next operator on the step timeline
        self.readings_duration_s = 6.0  # the readings plots' time axis (grows, never shrinks)
        self.quality_range: dict[str, tuple[float, float]] = {}  # per parameter, grows
        self.planned_trials: set[int] = set()  # trials whose plan, readings and proofs were logged
        self.parameter_names = [p.name for p in parameters]
        self._log_styles()

    def _log_styles(self) -> None:
        log = self.rec.log
        log(paths.SUCCESS_RATE, rr.SeriesLines(colors=[_BLUE], names="rolling success rate", widths=2),
            static=True)
        log(paths.SUCCESS, rr.SeriesPoints(colors=[_GREEN], names="success", markers="Circle",
                                           marker_sizes=4), static=True)
        log(paths.FAILURE, rr.SeriesPoints(colors=[_RED], names="failure", markers="Circle",
                                           marker_sizes=4), static=True)

    # -- time --------------------------------------------------------------------------
    def set_trial(self, trial: int) -> None:
        """Log at this trial (and at its start on sim_time and step)."""
        self.rec.set_time("trial", sequence=int(trial))
        self.rec.set_time("sim_time", duration=self.sim_time_s)
        self.rec.set_time("step", sequence=self.step)

    # -- logging -----------------------------------------------------------------------
    def log(self, path: str, *entity: Any) -> None:
        self.rec.log(path, *entity)

    def log_all(self, prefix: str, entities: Mapping[str, Any]) -> None:
        """Log ``{name: archetype}`` under ``prefix``."""
        for name, entity in entities.items():
            self.rec.log(f"{prefix}/{name}", entity)

    def log_run_series(self, trial: int, name: str, times_s: npt.ArrayLike, values: npt.ArrayLike,
                       steps: npt.ArrayLike) -> None:
        """A trace on the run's sim_time (times within the trial, s), columnar."""
        t = np.asarray(times_s, dtype=np.float64)
        if not len(t):
            return
        self.rec.send_columns(
            f"{paths.READINGS_RUN}/{name}",
            indexes=[rr.TimeColumn("trial", sequence=np.full(len(t), int(trial), dtype=np.int64)),
                     rr.TimeColumn("sim_time", duration=self.sim_time_s + t),
                     rr.TimeColumn("step", sequence=np.asarray(steps, dtype=np.int64))],
            columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)),
        )

    def end_trial_time(self, duration_s: float, operators: int) -> None:
        """Move sim_time and step on past a trial's traces and operators."""
        self.sim_time_s += float(duration_s) + _TRIAL_GAP_S
        self.step += int(operators)

    def parameter_color(self, parameter: str) -> list[int]:
        """A colour per parameter (the theory's order, then first seen), for tuning markers."""
        if parameter not in self.parameter_names:
            self.parameter_names.append(parameter)
        return _PARAMETER_COLORS[self.parameter_names.index(parameter) % len(_PARAMETER_COLORS)]

    def log_tunings(self, trial: int, tuned: Sequence[Mapping[str, str]]) -> None:
        """A marker in the success plot for each tuning of this trial: the parameter's colour,
        pointing up for an increase and down for a decrease, named in the legend."""
        self.set_trial(trial)
        for t in tuned:
            path = paths.tuning_marker(t["parameter"], t["direction"])
            up = t["direction"] == "increase"
            self.rec.log(path, rr.SeriesPoints(colors=[self.parameter_color(t["parameter"])],
                                               markers="Up" if up else "Down", marker_sizes=7,
                                               names=f"tuned {t['parameter']}: {t['direction']}"),
                         static=True)
            self.rec.log(path, rr.Scalars(_TUNING_LEVEL))
            self.rec.log(paths.LOG, rr.TextLog(f"trial {trial}: tuned {t['parameter']} ({t['direction']})",
                                               level=rr.TextLogLevel.INFO))

    def log_hand_eye(self, trial: int, look: Mapping[str, Any]) -> None:
        """The workcell's hand-eye offset after this trial's put-back look (grasper.hand_eye)."""
        if "fitted_mm" not in look:
            return
        self.set_trial(trial)
        for axis, value in zip(("dx_mm", "dy_mm"), look["fitted_mm"], strict=True):
            self.rec.log(f"{paths.HAND_EYE}/{axis}", rr.Scalars(float(value)))

    def log_outcome(self, trial: int, success: bool, rolling_rate: float, text: str) -> None:
        """The trial's point on the learning curve and its log line; a trial that had no plan
        (refused, or an error) clears what an earlier trial showed."""
        self.set_trial(trial)
        self.rec.log(paths.SUCCESS if success else paths.FAILURE, rr.Scalars(1.0 if success else 0.0))
        self.rec.log(paths.SUCCESS_RATE, rr.Scalars(float(rolling_rate)))
        self.rec.log(paths.LOG, rr.TextLog(text, level=rr.TextLogLevel.INFO if success else rr.TextLogLevel.WARN))
        if trial not in self.planned_trials:
            for path in PER_TRIAL:
                self.rec.log(path, rr.Clear(recursive=True))
            doc = rr.TextDocument(f"### Trial {trial}: no plan recorded\n\n{text}",
                                  media_type=rr.MediaType.MARKDOWN)
            self.rec.log(paths.EXPLANATION_TEXT, doc)
            self.rec.log(paths.TUNING_TEXT, rr.TextDocument(f"### Trial {trial}: no tuning this trial",
                                                            media_type=rr.MediaType.MARKDOWN))

    def close(self) -> None:
        """Write every logged chunk to the file (waiting for it), then close the file."""
        self.rec.flush()
        self.rec.disconnect()
