"""The recording a researcher opens, read back with rerun's Python API (issue 15).

A synthetic three-trial run (tests/viz/synthetic.py: a violated close monitor and a tuning,
a success, a refusal) goes through the real TrialRecorder and log_trial; the tests read the
.rrd file back and check what the viewer would show at each trial, and the default blueprint.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from grasper.viz import paths
from grasper.viz.recording import TrialRecorder
from grasper.viz.trial_view import log_trial

from . import synthetic as syn
from .readback import at_trial, blueprint_rows, recording_rows


@pytest.fixture(scope="module")
def rrd(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("viz") / "run.rrd"
    rec = TrialRecorder(path, recording_id="viz-test", parameters=syn.PARAMETERS)
    image, cal = syn.image_and_calibration()
    runs = [(syn.execution(12.8, violated=True), syn.refinement(), False),
            (syn.execution(syn.FACES_MM, violated=False), None, True)]
    kb = syn.StandInKB()
    for trial, (ex, ref, ok) in enumerate(runs):
        kb.tuned = kb.tuned or ref is not None
        record = syn.record(trial, ok, ex, tuned=ref is not None)
        log_trial(rec, record, image=image, calibration=cal, objects=syn.objects(), plan=syn.plan(),
                  execution=ex, refinement=ref, kb=kb)
        rec.log_outcome(trial, ok, 0.5 * trial, f"trial {trial}: {record.outcome}")
    rec.log_outcome(2, False, 1 / 3, "trial 2: refused (perception: touching)")
    rec.close()
    return path


@pytest.fixture(scope="module")
def rows(rrd: Path) -> dict:
    return recording_rows(rrd)


def test_every_readings_entity_is_on_the_trial_timeline(rows: dict) -> None:
    readings = [e for e in rows if e.startswith("/readings/")]
    assert any(e.startswith("/readings/mm/") for e in readings)
    assert any(e.startswith("/readings/force/") for e in readings)
    assert any(e.startswith("/readings/run/") for e in readings)
    for e in readings:
        for r in rows[e]:
            assert "trial" in r.timelines and r.trial is not None, f"{e} logged off the trial timeline"


def test_readings_restart_on_the_trials_own_axis_but_not_on_sim_time(rrd: Path) -> None:
    from rerun.chunk import RrdReader

    by_trial: dict[int, list[float]] = {}
    for c in RrdReader(str(rrd)).stream():
        if c.entity_path == "/readings/run/tip_height_mm":
            rb = c.to_record_batch()
            ns = rb.column("sim_time").cast("int64").to_pylist()
            for t, s in zip(rb.column("trial").to_pylist(), ns, strict=True):
                by_trial.setdefault(t, []).append(s * 1e-9)
    assert sorted(by_trial) == [0, 1]
    assert min(by_trial[1]) > max(by_trial[0])  # trial 1 starts after trial 0 ended on sim_time


def test_tuning_entities_say_no_tuning_on_a_trial_without_one(rows: dict) -> None:
    tuned = at_trial(rows, paths.TUNING_GRAPH, 0)
    assert len(tuned["GraphNodes:node_ids"]) == 2 and tuned["GraphEdges:edges"]  # leaf folded: 3 -> 2
    assert at_trial(rows, paths.TUNING_TEXT, 0)["TextDocument:text"][0].startswith("### Trial 0: tuning proof")
    none = at_trial(rows, paths.TUNING_GRAPH, 1)
    assert none["GraphNodes:labels"] == ["no tuning this trial"] and none["GraphEdges:edges"] == []
    text = at_trial(rows, paths.TUNING_TEXT, 1)["TextDocument:text"][0]
    assert text.startswith("### Trial 1: no tuning this trial") and "No expectation was violated" in text


def test_a_trial_without_a_plan_clears_what_the_last_trial_showed(rows: dict) -> None:
    for entity in (paths.CAMERA, paths.READINGS_MM, paths.READINGS_FORCE, paths.EXPLANATION_GRAPH,
                   paths.TUNING_GRAPH, paths.QUALITY):
        assert at_trial(rows, entity, 2) == {"Clear:is_recursive": [True]}, entity
    assert "no plan recorded" in at_trial(rows, paths.EXPLANATION_TEXT, 2)["TextDocument:text"][0]
    assert "no tuning this trial" in at_trial(rows, paths.TUNING_TEXT, 2)["TextDocument:text"][0]


def _pads(rows: dict, entity: str, trial: int) -> np.ndarray:
    return np.array(at_trial(rows, entity, trial)["LineStrips2D:strips"], dtype=float)


def test_actual_grip_differs_visibly_when_the_fingers_closed_elsewhere(rows: dict) -> None:
    planned, actual = _pads(rows, paths.PLANNED_GRIP, 0), _pads(rows, paths.ACTUAL_GRIP, 0)
    # closed to 12.8 mm where 27.3 was planned: each pad's inner face 7.25 mm further in
    assert np.abs(planned - actual).max() > 10.0  # pixels (0.8 px/mm nominally)
    same_planned, same_actual = _pads(rows, paths.PLANNED_GRIP, 1), _pads(rows, paths.ACTUAL_GRIP, 1)
    assert np.abs(same_planned - same_actual).max() < 1e-3  # closed where planned: one footprint
    approach = _pads(rows, paths.PLANNED_APPROACH, 1)
    assert np.abs(approach - same_planned).max() > 10.0  # open 60 mm vs the 27.3 mm grip


def test_every_camera_layer_is_named_in_the_legend(rows: dict) -> None:
    legend = " ".join(at_trial(rows, paths.CAMERA_LEGEND, 0)["Points2D:labels"])
    for name in ("sensed contours", "n-gons", "target's faces", "chosen face pair",
                 "planned approach, open 60 mm", "planned grip, 27.3 mm", "actual grip (encoders), gripped at 12.8 mm"):
        assert name in legend


def test_the_violation_is_marked_where_it_was_read(rows: dict) -> None:
    mark = at_trial(rows, f"{paths.READINGS_MM}/violation", 0)
    assert mark["Points2D:labels"] == ["violated: opening = 12.8"]
    lines = at_trial(rows, f"{paths.READINGS_MM}/expectations", 0)["LineStrips2D:strips"]
    (x_mark, y_mark), = mark["Points2D:positions"]
    assert any(abs(s[1][0] - x_mark) < 1e-3 for s in lines)  # at the end of the close operator's band
    assert at_trial(rows, f"{paths.READINGS_MM}/violation", 1) == {"Clear:is_recursive": [False]}
    legend = at_trial(rows, f"{paths.READINGS_FORCE}/legend", 0)["Points2D:labels"]
    assert "2 descend: force(zed) < 30" in legend


def test_quality_plots_are_the_theorys_parameters(rows: dict) -> None:
    for p in syn.PARAMETERS:
        assert at_trial(rows, f"{paths.quality(p.name)}/curve", 0)
    assert at_trial(rows, f"{paths.quality('toy_width')}/chosen_label", 1)["Points2D:labels"] == ["chosen 60 mm"]
    assert at_trial(rows, f"{paths.quality('toy_faces')}/chosen_label", 1)["Points2D:labels"] == ["chosen 60"]
    prefs = at_trial(rows, f"{paths.quality('toy_width')}/preferences", 1)
    assert prefs["LineStrips2D:labels"] == ["toy_width_pref_1: increasing (trial 0)"]
    titles = at_trial(rows, f"{paths.quality('toy_width')}/axes/titles", 1)["Points2D:labels"]
    assert titles == ["toy_width (mm)", "quality"]


def test_the_success_plot_separates_failures_and_marks_tunings(rows: dict) -> None:
    assert [r.trial for r in rows[paths.SUCCESS]] == [1]
    assert sorted(r.trial for r in rows[paths.FAILURE]) == [0, 2]
    assert [r.trial for r in rows[paths.tuning_marker("toy_width", "increase")]] == [0]


def test_graph_labels_round_their_numbers(rows: dict) -> None:
    labels = " ".join(at_trial(rows, paths.EXPLANATION_GRAPH, 0)["GraphNodes:labels"])
    assert "3.14" in labels and not re.search(r"\d\.\d{3,}", labels)
    assert "lt(60,90.0)" in labels  # a leaf folded into its rule node, rounded


def _view(bp: dict, name: str) -> tuple[str, dict]:
    return next((e, v) for e, v in bp.items() if v.get("ViewBlueprint:display_name") == [name])


def test_the_blueprint_opens_paused_on_trial_with_the_text_tab_active(rrd: Path) -> None:
    bp = blueprint_rows(rrd)
    assert bp["/time_panel"]["TimePanelBlueprint:timeline"] == ["trial"]
    assert bp["/time_panel"]["TimePanelBlueprint:play_state"] == [1]  # Paused
    text_view, _ = _view(bp, "Explanation (text)")
    tabs = [v for v in bp.values() if v.get("ContainerBlueprint:container_kind") == [1]]  # Tabs
    assert [t["ContainerBlueprint:active_tab"] for t in tabs] == [[text_view.lstrip("/")]]
    for name in ("Camera: contours, n-gons, faces, pads", "Readings (mm) over the trial",
                 "Quality: toy_width (mm)", "Quality: toy_faces"):
        _view(bp, name)  # present, and not inside the tabs: in view with the text
        assert not any(_view(bp, name)[0].lstrip("/") in t["ContainerBlueprint:contents"] for t in tabs)
