"""An object perception cannot make a valid simple polygon of is refused with the reason, and
the trial is a refusal saying so, not an error (issue 16, requirement 1)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import grasper.experiment as experiment
from grasper.experiment import RunConfig, run_trials
from grasper.perception import PerceptionResult, RefusedObject

REASON = "no valid simple n-gon within 1.5 mm (injected)"


def _refusing(which: str, trials: set[int]) -> Any:
    """`perceive`, except that on the calls in `trials` object `which` is refused."""
    real, calls = experiment.perceive, [0]

    def perceive(image: Any, calibration: Any) -> PerceptionResult:
        seen = real(image, calibration)
        calls[0] += 1
        if calls[0] - 1 not in trials:
            return seen
        refused = tuple(RefusedObject(o.name, REASON, o.contour_mm) for o in seen.objects if o.name == which)
        kept = tuple(o for o in seen.objects if o.name != which)
        return PerceptionResult(kept, seen.merged, seen.at_edge, seen.specks, refused)

    return perceive


@pytest.mark.parametrize(("which", "outcome"), [("o1", "target_refused"), ("o2", "neighbour_refused")])
def test_a_refused_object_makes_the_trial_a_refusal_with_the_reason(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, which: str, outcome: str) -> None:
    monkeypatch.setattr(experiment, "perceive", _refusing(which, {0}))
    kb = tmp_path / "kb"
    kb.mkdir()
    cfg = RunConfig(trials=2, seed=3, kb_dir=kb, fresh=True, clutter="low", progress=False, learn=False,
                    json_path=tmp_path / "run.json")
    result = run_trials(cfg)
    first, second = result.records
    assert first.refused == f"perception: {outcome}: {which}: {REASON}"
    assert first.outcome == f"refused ({outcome})" and first.error is None and not first.success
    assert second.refused is None and second.params, "the next scene is planned as usual"
    doc = json.loads((tmp_path / "run.json").read_text())
    assert doc["summary"]["refusals"] == 1 and doc["summary"]["errors"] == 0


@pytest.mark.parametrize("method", ["grasper", "montecarlo", "guaranteed", "tabular"])
def test_a_geometry_error_makes_the_trial_a_refusal_with_the_reason(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, method: str) -> None:
    import grasper.geometry as geometry
    from grasper.errors import GeometryError

    real, calls = geometry.face_pairs, [0]
    why = "face_pairs: the object is not a simple polygon: Self-intersection[1 2] (injected)"

    def face_pairs(vertices: Any) -> Any:
        calls[0] += 1
        if calls[0] == 1:
            raise GeometryError(why)
        return real(vertices)

    monkeypatch.setattr(geometry, "face_pairs", face_pairs)
    kb = tmp_path / "kb"
    kb.mkdir()
    cfg = RunConfig(trials=2, seed=3, kb_dir=kb, fresh=True, clutter="low", progress=False, learn=False,
                    method=method)
    first, second = run_trials(cfg).records
    assert first.error is None and first.refused is not None and why in first.refused
    assert first.outcome == "refused (the planner found no acceptable grasp)"
    assert second.error is None and why not in (second.refused or ""), "the next scene is planned as usual"
