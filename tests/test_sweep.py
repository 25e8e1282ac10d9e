"""`grasper sweep` on a local Ray with 2 workers and a tiny grid (issue 14).

A cell's trials are those of `grasper trials` with the same options (run here, in-process,
with :func:`grasper.experiment.run_trials`), the merged document has the shape the issue
asks for, and a worker process killed in the middle of a cell does not lose that cell: Ray
runs it again in a fresh process and its trials are still those of `grasper trials`.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from grasper.compare import FIXED, LEARNING, format_table
from grasper.experiment import run_trials
from grasper.sweep import SweepConfig, cells_for, run_sweep, table_doc

pytestmark = pytest.mark.slow

CFG = SweepConfig(seeds=(2,), trials=3, clutter=("low",), methods=("grasper", "fixed"), workers=2,
                  progress=False)


def _descends_from_us(pid: int) -> bool:
    """Whether `pid` is a descendant of this test process (the local Ray it started)."""
    while pid > 1:
        try:
            pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            return False
        if pid == os.getpid():
            return True
    return False


def _task_pids() -> list[int]:
    """Worker processes of our own Ray running a sweep cell (their title is ``ray::_task``)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if (entry / "cmdline").read_bytes().startswith(b"ray::_task") and _descends_from_us(int(entry.name)):
                    pids.append(int(entry.name))
            except OSError:
                continue
    return pids


def _kill_one_cell(killed: list[int], stop: threading.Event) -> None:
    """Kill the first worker process seen running a cell (SIGKILL, by its pid), once."""
    while not stop.is_set():
        pids = _task_pids()
        if pids:
            time.sleep(1.0)  # into the cell: Prolog loaded, trials running
            if pids[0] in _task_pids():
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])
                return
        time.sleep(0.05)


def _view(trials: list[dict]) -> list[tuple]:
    return [(t["index"], t["piece"], t["success"], t["outcome"], t["params"],
             None if t["violation"] is None else t["violation"]["expectation"],
             [(u["parameter"], u["direction"]) for u in t["tuned"]]) for t in trials]


def test_sweep_cells_equal_grasper_trials_and_survive_a_killed_worker(tmp_path: Path) -> None:
    killed: list[int] = []
    stop = threading.Event()
    killer = threading.Thread(target=_kill_one_cell, args=(killed, stop), daemon=True)
    killer.start()
    try:
        doc = run_sweep(CFG)
    finally:
        stop.set()
        killer.join()
    assert killed, "no worker was killed: the retry was not exercised"
    assert doc["failed_cells"] == []

    # the shape: a top-level `cells` list, one per grid cell, with what `grasper trials --json` writes
    assert [(c["seed"], c["clutter"], c["pieces"], c["method"]) for c in doc["cells"]] == \
        [(2, "low", "train", "grasper"), (2, "low", "train", "fixed")]
    for c in doc["cells"]:
        assert set(c) == {"seed", "clutter", "pieces", "method", "config", "trials", "summary"}
        assert c["config"]["seed"] == 2 and c["config"]["trials"] == 3 and c["config"]["fresh"] is True
        assert c["config"]["learn"] is (c["method"] == "grasper")
        assert len(c["trials"]) == 3 and c["summary"]["trials"] == 3

    # each cell equals `grasper trials` of the same cell, run here
    for cell, got in zip(cells_for(CFG), doc["cells"], strict=True):
        kb_dir = tmp_path / cell.method
        kb_dir.mkdir()
        want = run_trials(cell.run_config(kb_dir)).document
        assert _view(got["trials"]) == _view(want["trials"]), cell
        assert got["summary"]["successes"] == want["summary"]["successes"]
    learned = doc["cells"][0]["trials"]
    assert any(t["tuned"] for t in learned), "the learning cell should tune, or params prove little"

    # the paired rows and the table of grasper.compare
    assert {r["row"] for r in doc["rows"]} == {LEARNING, FIXED}
    (pair,) = doc["paired"]
    assert pair["seeds"] == [2] and pair["comparison"] == "learning - fixed"
    assert "learning - fixed" in format_table(table_doc(doc))

    # timing: at most `workers` cells at once, so the cells' own time fits in workers x wall time
    t = doc["timing"]
    assert t["workers"] == 2 and len(t["cell_s"]) == 2
    assert 0.0 <= t["overhead_per_task_s"] and sum(t["cell_s"]) <= 2 * t["wall_s"]


def test_each_cell_runs_in_a_fresh_worker_process() -> None:
    """Two cells on one worker run one after the other, each in a process of its own in which
    SWI-Prolog was never embedded before (``max_calls=1``); a reused worker would show the
    first cell's pid and its embedded Prolog to the second."""
    cfg = SweepConfig(seeds=(1, 2), trials=1, clutter=("low",), methods=("fixed",), workers=1, progress=False)
    doc = run_sweep(cfg)
    assert doc["failed_cells"] == [] and len(doc["cells"]) == 2
    first, second = doc["timing"]["processes"]
    assert first["pid"] != second["pid"], "the second cell ran in the first cell's worker process"
    assert not first["prolog_preloaded"] and not second["prolog_preloaded"]


def test_sweep_config_refuses_an_unknown_method() -> None:
    with pytest.raises(ValueError, match="methods"):
        SweepConfig(methods=("grasper", "bogus"))
