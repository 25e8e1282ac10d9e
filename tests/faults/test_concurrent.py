"""Requirement 2: two learners on one KB never lose a tuning (issue 13).

Before, two runs on one KB each saved their whole snapshot: the last writer won, both
exited 0.  Now the first learner holds the KB folder's lock and a second learning run
is refused before its first trial, naming the holder; a process that read the KB and
then finds it rewritten refuses to save over it.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from grasper.kb import KnowledgeBase
from grasper.kb_lock import KbBusyError, held, hold_kb, kb_lock
from tests.faults.conftest import REPO, SQUEEZED, STUB, ellipse

_ENV = dict(os.environ, PYTHONPATH=str(REPO))

# A learning run (`grasper trials`, in process) that stops after its first trial until told
# to go on, so a second run can be started while it holds the KB.
_PAUSED_RUN = """
import sys, time
from pathlib import Path
from grasper.experiment import RunConfig, run_trials

kb_dir, sync = Path(sys.argv[1]), Path(sys.argv[2])

def pause(record):
    if record.index == 0:
        (sync / "first-trial-done").touch()
        while not (sync / "go-on").exists():
            time.sleep(0.02)

result = run_trials(RunConfig(trials=2, seed=7, kb_dir=kb_dir, clutter="low", progress=False),
                    on_trial=pause)
print(sum(len(r.tuned) for r in result.records))
"""

# A learner that plans from the KB as it is, then refines when told to.
_LEARNER = """
import json, sys, time
from pathlib import Path
from grasper.kb import KnowledgeBase
from tests.faults.conftest import ellipse, wedge

kb_dir, name, step, readings, sync, piece = sys.argv[1:]
kb = KnowledgeBase(Path(kb_dir))
kb.assert_scene([wedge() if piece == "wedge" else ellipse()], "o1", 10.0)
plan = kb.plan("o1")
Path(sync, "ready-" + name).touch()
while not Path(sync, "go-" + name).exists():
    time.sleep(0.01)
try:
    ref = kb.refine(plan, int(step), json.loads(readings), trial_id=name)
    print(json.dumps({"tuned": ref.tuned}))
except Exception as err:
    print(json.dumps({"error": type(err).__name__, "message": str(err)}))
Path(sync, "done-" + name).touch()
while not Path(sync, "exit-" + name).exists():
    time.sleep(0.01)
"""


def _wait_for(path: Path, procs: list[subprocess.Popen[str]], timeout_s: float = 120.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        for p in procs:
            if p.poll() is not None and p.returncode != 0:
                raise AssertionError(f"a child died: {p.communicate()[1][-3000:]}")
        assert time.monotonic() < deadline, f"timed out waiting for {path.name}"
        time.sleep(0.02)


def test_a_second_learning_run_is_refused_before_its_first_trial(tmp_path: Path) -> None:
    kb_dir, sync = tmp_path / "kb", tmp_path / "sync"
    kb_dir.mkdir()
    sync.mkdir()
    first = subprocess.Popen([sys.executable, "-c", textwrap.dedent(_PAUSED_RUN), str(kb_dir), str(sync)],
                             env=_ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(sync / "first-trial-done", [first])
        learned = (kb_dir / "learned.pl").read_bytes()  # seed 7 learns at its first trial
        second = subprocess.run([sys.executable, "-m", "grasper.cli", "trials", "--trials", "3", "--kb",
                                 str(kb_dir), "--no-progress"], env=_ENV, capture_output=True, text=True,
                                timeout=120)
        assert second.returncode == 2
        assert f"is being learned into by process {first.pid}" in second.stderr
        assert "Traceback" not in second.stderr
        assert "trials 0" not in second.stdout and "success by window" not in second.stdout
        assert (kb_dir / "learned.pl").read_bytes() == learned  # the refused run wrote nothing
        (sync / "go-on").touch()
        out, err = first.communicate(timeout=120)
    finally:
        first.kill()
        first.wait()
    assert first.returncode == 0, err
    assert int(out.strip().splitlines()[-1]) >= 1
    final = KnowledgeBase(kb_dir)  # loads: nothing was half-written or overwritten
    assert {p.trial for p in final.preferences()} >= {"t0"}


def _learner(kb_dir: Path, name: str, step: int, readings: dict[str, float],
             sync: Path, piece: str = "ellipse") -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(_LEARNER), str(kb_dir), name, str(step),
                             json.dumps(readings), str(sync), piece],
                            env=_ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _result(proc: subprocess.Popen[str], sync: Path, name: str) -> dict[str, object]:
    (sync / f"exit-{name}").touch()
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize("first_exits", [False, True], ids=["first-still-running", "first-finished"])
def test_two_learners_that_read_the_same_kb_never_overwrite_a_tuning(tmp_path: Path, first_exits: bool) -> None:
    kb_dir, sync = tmp_path / "kb", tmp_path / "sync"
    kb_dir.mkdir()
    sync.mkdir()
    a = _learner(kb_dir, "a", 2, STUB, sync)
    b = _learner(kb_dir, "b", 3, SQUEEZED, sync, "wedge")  # a squeeze-out that tunes the faces
    try:
        _wait_for(sync / "ready-a", [a, b])
        _wait_for(sync / "ready-b", [a, b])  # both planned from the same empty KB
        (sync / "go-a").touch()
        _wait_for(sync / "done-a", [a, b])
        saved = (kb_dir / "learned.pl").read_bytes()
        result_a = _result(a, sync, "a") if first_exits else None
        (sync / "go-b").touch()
        _wait_for(sync / "done-b", [a, b])
        result_b = _result(b, sync, "b")
        if result_a is None:
            result_a = _result(a, sync, "a")
    finally:
        for p in (a, b):
            p.kill()
            p.wait()
    assert result_a == {"tuned": [["opening_width", "increase"]]}
    if first_exits:  # b takes the free lock, but the file changed since it read it
        assert result_b["error"] == "LearnedSaveError"
        assert "changed after this process read it (another process wrote it)" in str(result_b["message"])
    else:
        assert result_b["error"] == "KbBusyError"
        assert f"being learned into by process {a.pid}" in str(result_b["message"])
    assert (kb_dir / "learned.pl").read_bytes() == saved  # a's tuning is kept, nothing overwritten
    assert [p.trial for p in KnowledgeBase(kb_dir).preferences()] == ["a"]


def test_a_holder_killed_with_sigkill_releases_the_lock(tmp_path: Path) -> None:
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom grasper.kb_lock import hold_kb\n"
         "hold_kb(sys.argv[1]); print('held', flush=True); time.sleep(60)", str(tmp_path)],
        env=_ENV, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        with pytest.raises(KbBusyError, match=f"process {holder.pid}"):
            hold_kb(tmp_path)
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait()
        with kb_lock(tmp_path):
            assert held(tmp_path)
    finally:
        holder.kill()
        holder.wait()
    assert not held(tmp_path)


def test_the_lock_is_reentrant_within_a_process_and_released_by_each_lease(tmp_path: Path) -> None:
    outer = hold_kb(tmp_path)
    with kb_lock(tmp_path):
        assert held(tmp_path)
    assert held(tmp_path)
    outer.release()
    outer.release()  # idempotent
    assert not held(tmp_path)


def test_a_fresh_start_is_refused_while_another_process_learns(tmp_path: Path) -> None:
    (tmp_path / "learned.pl").write_text("% nothing learned yet\n")
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom grasper.kb_lock import hold_kb\n"
         "hold_kb(sys.argv[1]); print('held', flush=True); time.sleep(60)", str(tmp_path)],
        env=_ENV, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        with pytest.raises(KbBusyError):
            KnowledgeBase(tmp_path, fresh=True)
        assert (tmp_path / "learned.pl").read_text() == "% nothing learned yet\n"  # not moved aside
        kb = KnowledgeBase(tmp_path)  # reading needs no lock
        kb.assert_scene([ellipse()], "o1", 10.0)
        with pytest.raises(KbBusyError):
            kb.refine(kb.plan("o1"), 2, STUB, trial_id="t1")
    finally:
        holder.kill()
        holder.wait()
