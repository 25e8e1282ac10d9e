"""No error inside one trial ends the run; an error that makes further trials meaningless does,
with what ran so far written out (issue 16, requirement 3)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import grasper.experiment as experiment
from grasper.errors import RunAbortedError, SerialTimeoutError
from grasper.experiment import RunConfig, run_trials


class _Flaky:
    """The run's planner, except that planning raises `error` on the trials in `bad`."""

    def __init__(self, inner: Any, error: Exception, bad: set[int]) -> None:
        self.inner, self.error, self.bad, self.calls = inner, error, bad, 0

    def plan(self, *args: Any) -> Any:
        self.calls += 1
        if self.calls - 1 in self.bad:
            raise self.error
        return self.inner.plan(*args)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


def _patch(monkeypatch: pytest.MonkeyPatch, error: Exception, bad: set[int]) -> None:
    real = experiment.make_planner
    monkeypatch.setattr(experiment, "make_planner", lambda cfg, kb: _Flaky(real(cfg, kb), error, bad))


def _cfg(tmp: Path, trials: int) -> RunConfig:
    kb = tmp / "kb"
    kb.mkdir()
    return RunConfig(trials=trials, seed=3, kb_dir=kb, fresh=True, clutter="none", progress=False,
                     json_path=tmp / "run.json")


def test_an_error_inside_a_trial_is_recorded_and_the_run_goes_on(tmp_path: Path,
                                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    # what shapely raises on an invalid polygon is no GrasperError: it must not end the run either
    _patch(monkeypatch, RuntimeError("TopologyException: side location conflict"), {1})
    result = run_trials(_cfg(tmp_path, 3))
    assert [r.index for r in result.records] == [0, 1, 2]
    bad = result.records[1]
    assert not bad.success and bad.error == "RuntimeError: TopologyException: side location conflict"
    assert bad.refused is None
    assert result.records[2].error is None and result.records[2].params, "the next trial planned as usual"
    doc = json.loads((tmp_path / "run.json").read_text())
    assert doc["summary"]["errors"] == 1 and doc["summary"]["aborted"] is None
    assert doc["trials"][1]["error"].startswith("RuntimeError")


def test_a_dead_line_ends_the_run_with_what_ran_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _patch(monkeypatch, SerialTimeoutError("no reply from the RTX (injected)"), {1})
    with pytest.raises(RunAbortedError, match="trial 1: SerialTimeoutError") as info:
        run_trials(_cfg(tmp_path, 3))
    assert [r.index for r in info.value.result.records] == [0]
    doc = json.loads((tmp_path / "run.json").read_text())
    assert len(doc["trials"]) == 1 and "SerialTimeoutError" in doc["summary"]["aborted"]
