"""What one trial puts into the rerun recording (entity paths: :mod:`grasper.viz.paths`).

Everything is logged at the trial's index on the ``trial`` timeline: the camera layers
(:mod:`grasper.viz.camera_view`), the readings over the trial (:mod:`grasper.viz.readings`),
the proofs as text and as readable graphs (:mod:`grasper.viz.proof_view`), one quality
function per parameter the theory declares (:mod:`grasper.viz.quality_view`) and a marker
per tuning in the success plot.  A trial without a tuning says so in both tuning tabs.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

import numpy as np
import rerun as rr

from grasper.errors import GrasperError
from grasper.records import TrialRecord
from grasper.viz import paths
from grasper.viz.blueprint import QUALITY_SIZE, READINGS_SIZE
from grasper.viz.camera_view import camera_layers, pad_footprints_mm
from grasper.viz.proof_view import node_tags, readable_graph, round_numbers
from grasper.viz.quality_view import quality_plot
from grasper.viz.readings import SIGNALS, readings_plot, trial_readings
from grasper.viz.recording import TrialRecorder

__all__ = ["log_trial", "pad_footprints_mm", "explanation_document", "tuning_document"]

logger = logging.getLogger(__name__)

_MD = rr.MediaType.MARKDOWN
NO_TUNING = "no tuning this trial"


def log_trial(rec: TrialRecorder, record: TrialRecord, *, image: Any, calibration: Any,
              objects: Sequence[Any], plan: Any, execution: Any, refinement: Any, kb: Any) -> None:
    """Log a finished trial that had a plan: scene, readings, proofs, quality functions."""
    rec.set_trial(record.index)
    rec.planned_trials.add(record.index)
    rec.log(paths.IMAGE, rr.Image(image))
    layers = camera_layers(calibration.table_to_pixel, objects, plan, execution,
                           image_height_px=int(getattr(image, "shape", (0,))[0]))
    for path, entity in layers.items():
        rec.log(path, entity)
    _log_readings(rec, record.index, plan, execution)
    _log_proofs(rec, record, plan, execution, refinement, kb)
    _log_quality(rec, kb)
    rec.log_tunings(record.index, record.tuned)


def _log_readings(rec: TrialRecorder, trial: int, plan: Any, execution: Any) -> None:
    monitors = [op.monitor for op in plan.operators]
    readings = trial_readings(execution, monitors)
    rec.readings_duration_s = max(rec.readings_duration_s, readings.duration_s)
    for unit, prefix in (("mm", paths.READINGS_MM), ("force", paths.READINGS_FORCE)):
        rec.log_all(prefix, readings_plot(readings, unit, duration_s=rec.readings_duration_s,
                                          width=READINGS_SIZE[0], height=READINGS_SIZE[1]))
    steps = np.concatenate([np.full(len(getattr(s.trace, "samples", ()) or ()), rec.step + i)
                            for i, s in enumerate(execution.steps)] or [np.zeros(0)])
    for key, (t, v) in readings.signals.items():
        rec.log_run_series(trial, SIGNALS[key][3], t, v, steps)
    rec.end_trial_time(readings.duration_s, len(execution.steps))


def explanation_document(record: TrialRecord, plan: Any, text: str, violation: Any) -> str:
    """The explanation tab: what was planned and violated, then the proof (rounded)."""
    how = "a stored generalized plan" if plan.from_stored_plan else "a full proof"
    lines = [f"### Trial {record.index}: explanation of grasp_object for `{plan.target}`",
             f"From {how}: {plan.proof_nodes} proof nodes, depth {plan.proof_depth}.  "
             f"Outcome: {record.outcome or ('success' if record.success else 'failure')}."]
    if violation is not None:
        lines.append(f"Violated at step {violation.step} (`{violation.operator}`): "
                     f"`{violation.expectation}`, justified by `{round_numbers(violation.justification)}`.")
    lines += ["Numbers rounded (exact values in the JSON results).", "", "```",
              round_numbers(text).rstrip(), "```"]
    return "\n".join(lines)


def tuning_document(record: TrialRecord, refinement: Any) -> str:
    """The tuning tab: the tuning proof of this trial, or why there is none."""
    v = record.violation
    if refinement is None:
        why = ("No expectation was violated." if v is None
               else f"`{v.expectation}` was violated, but not refined (learning is off).")
        return f"### Trial {record.index}: {NO_TUNING}\n\n{why}"
    if not refinement.tuned:
        head = f"### Trial {record.index}: {NO_TUNING}\n\n`{v.expectation if v else ''}` was violated "
        head += "but is unexplained: no test under its justification was within its error bound."
    else:
        tuned = ", ".join(f"{p} {d}" for p, d in refinement.tuned)
        head = f"### Trial {record.index}: tuning proof\n\nTuned: **{tuned}**."
        if refinement.preferences:
            head += "  Posted: " + "; ".join(f"`{round_numbers(p)}`" for p in refinement.preferences) + "."
    notes = "".join(f"\n\nNote: {round_numbers(n)}" for n in refinement.notes)
    return f"{head}{notes}\n\n```\n{round_numbers(refinement.tuning_proof_text).rstrip()}\n```"


def _log_graph(rec: TrialRecorder, path: str, graph: Any) -> None:
    rec.log(path, rr.GraphNodes(list(graph.node_ids), labels=list(graph.labels),
                                positions=[list(p) for p in graph.positions], colors=list(graph.colors)),
            rr.GraphEdges([list(e) for e in graph.edges], graph_type="directed"))


def _log_proofs(rec: TrialRecorder, record: TrialRecord, plan: Any, execution: Any,
                refinement: Any, kb: Any) -> None:
    text, graph = kb.explanation(plan)
    violation = execution.violation
    tuned = {p for p, _ in refinement.tuned} if refinement is not None else set()
    just = violation.justification if violation is not None else None
    expl = readable_graph(graph.node_ids, graph.labels, graph.edges, tags=node_tags(text, graph.labels),
                          start=lambda label, tag: label == just,
                          targets=lambda label, tag: any(tag.startswith(f"[parameter {p},") for p in tuned))
    _log_graph(rec, paths.EXPLANATION_GRAPH, expl)
    rec.log(paths.EXPLANATION_TEXT, rr.TextDocument(explanation_document(record, plan, text, violation),
                                                    media_type=_MD))
    rec.log(paths.TUNING_TEXT, rr.TextDocument(tuning_document(record, refinement), media_type=_MD))
    if refinement is not None and refinement.tuned:
        g = refinement.tuning_proof_graph
        tg = readable_graph(g.node_ids, g.labels, g.edges,
                            targets=lambda label, tag: label.startswith("pp(")
                            and any(f",{p})" in label for p in tuned))
        _log_graph(rec, paths.TUNING_GRAPH, tg)
    else:
        rec.log(paths.TUNING_GRAPH, rr.GraphNodes(["none"], labels=[NO_TUNING], colors=[[150, 160, 175]]),
                rr.GraphEdges([], graph_type="directed"))


def _log_quality(rec: TrialRecorder, kb: Any) -> None:
    """One plot per parameter the theory declares (none is named here)."""
    prefs = kb.preferences()
    for p in kb.parameters():
        try:
            q = kb.quality_function(p.name)
        except GrasperError as err:  # no plan gave this parameter a context yet
            logger.debug("no quality function for %s: %s", p.name, err)
            rec.log(paths.quality(p.name), rr.Clear(recursive=True))
            continue
        lo, hi = rec.quality_range.get(p.name, (-0.5, 1.5))
        lo, hi = min(lo, min(q.quality, default=0.0) - 0.5), max(hi, max(q.quality, default=0.0) + 0.5)
        rec.quality_range[p.name] = (lo, hi)
        rec.log_all(paths.quality(p.name), quality_plot(p, q, prefs, y_range=(lo, hi),
                                                        width=QUALITY_SIZE[0], height=QUALITY_SIZE[1]))
