"""End to end: seeded trials on the simulated workcell, through the emulated RTX.

Checks the mechanics of the loop (issue 6): a violated expectation produces a tuning
proof and a persisted preference; reloading the KB from disk gives the same choice;
the JSON validates; the rerun recording holds what it should and `rerun rrd verify`
accepts it.  No outcome is asserted beyond what the seeded run itself produced.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from grasper.experiment import RunConfig, run_trials
from grasper.kb import KnowledgeBase
from grasper.records import validate_results

SEED = 3
TRIALS = 4


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    tmp = tmp_path_factory.mktemp("trials")
    kb_dir = tmp / "kb"
    kb_dir.mkdir()
    cfg = RunConfig(trials=TRIALS, seed=SEED, kb_dir=kb_dir, fresh=True, clutter="none",
                    json_path=tmp / "run.json", rerun_path=tmp / "run.rrd", progress=False)
    return cfg, run_trials(cfg)


def test_a_violation_produces_a_tuning_proof_and_a_persisted_preference(run) -> None:  # type: ignore[no-untyped-def]
    cfg, result = run
    violated = [r for r in result.records if r.violation is not None]
    assert violated, "the seeded run should contain at least one violated expectation"
    for r in violated:
        assert r.tuned, f"trial {r.index}: a violation without a tuning result"
        assert r.tuning_proof_id is not None
        assert r.preferences_posted
    learned = (cfg.kb_dir / "learned.pl").read_text()
    for r in violated:
        for t in r.tuned:
            assert t["parameter"] in learned
    assert result.preferences_learned == sum(len(r.preferences_posted) for r in violated)


def test_reloading_the_kb_gives_the_same_choice(run) -> None:  # type: ignore[no-untyped-def]
    cfg, _ = run
    from grasper.perception import perceive
    from grasper.sim import Workcell
    from grasper.sim.camera import OverheadCamera

    world = Workcell(SEED, trial=TRIALS)
    seen = perceive(*OverheadCamera(SEED).capture(world.piece_outlines_mm()))
    first = KnowledgeBase(cfg.kb_dir)
    first.assert_scene(seen.objects, seen.target, 0.0)
    before = first.plan(seen.target).params
    again = KnowledgeBase(cfg.kb_dir)  # reads learned.pl from disk again
    again.assert_scene(seen.objects, seen.target, 0.0)
    after = again.plan(seen.target).params
    assert after == before  # same scene, same learned rules: the same choice, exactly


def test_the_json_validates_and_matches_the_records(run) -> None:  # type: ignore[no-untyped-def]
    cfg, result = run
    doc = json.loads(Path(cfg.json_path).read_text())
    assert validate_results(doc) == []
    assert [t["index"] for t in doc["trials"]] == list(range(TRIALS))
    assert doc["summary"]["successes"] == sum(r.success for r in result.records)
    assert Path(cfg.json_path).with_suffix(".png").stat().st_size > 1000


def test_the_rerun_recording_holds_the_trial_views(run) -> None:  # type: ignore[no-untyped-def]
    cfg, _ = run
    from rerun.chunk import RrdReader

    paths = {c.entity_path for c in RrdReader(str(cfg.rerun_path)).stream()}
    for expected in ("/camera/image", "/camera/contours", "/camera/ngons", "/camera/face_pairs",
                     "/camera/fingers/planned_approach", "/camera/fingers/actual_grip",
                     "/readings/run/zed_force", "/readings/force/signals/force", "/proof/explanation",
                     "/proof/explanation_text", "/metrics/success_rate", "/log",
                     "/quality/opening_width/curve"):
        assert expected in paths, f"{expected} missing from the recording"
    assert "/proof/tuning" in paths  # the run had a violation (see the first test)
    rerun = shutil.which("rerun") or str(Path(__file__).resolve().parents[2] / ".venv" / "bin" / "rerun")
    proc = subprocess.run([rerun, "rrd", "verify", str(cfg.rerun_path)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
