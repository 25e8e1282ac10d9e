"""The learning is real: on the same seeded scenes, learning fails less than --no-learn.

A small deterministic paired run (issue 9): the same workcell seed and scene sequence,
once from a fresh KB with learning and once from the initial KB with learning off, both
from the rest state.  Nothing here decides an outcome; physics and sensing noise do.
"""

from __future__ import annotations

from pathlib import Path

from grasper.experiment import RunConfig, run_trials

SEED = 21
TRIALS = 8


def _run(tmp: Path, learn: bool):  # type: ignore[no-untyped-def]
    kb_dir = tmp / ("learn" if learn else "fixed")
    kb_dir.mkdir()
    return run_trials(RunConfig(trials=TRIALS, seed=SEED, kb_dir=kb_dir, fresh=True, learn=learn,
                                clutter="low", progress=False)).records


def test_learning_fails_less_than_no_learn_on_the_same_scenes(tmp_path: Path) -> None:
    learning, fixed = _run(tmp_path, True), _run(tmp_path, False)
    assert [r.piece for r in learning] == [r.piece for r in fixed], "not the same scenes"
    failures = {name: sum(not r.success for r in rs) for name, rs in (("learning", learning), ("fixed", fixed))}
    assert failures["learning"] < failures["fixed"], failures
    assert any(r.tuned for r in learning), "learning should have tuned after a violation"
    assert not any(r.tuned for r in fixed) and not any(r.preferences_posted for r in fixed)
    # the first trial sees the same initial theory in both runs: the same plan
    assert learning[0].params == fixed[0].params
