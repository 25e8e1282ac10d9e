"""Requirement 4: outputs are written atomically (the old file or the whole new one).

``--json`` goes through :func:`grasper.atomic.atomic_write_text`; the learning-curve PNG
and the rerun recording, written by libraries that want a path, through
:class:`grasper.atomic.AtomicOutput`: a temp file beside the target, renamed over it
once complete.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import matplotlib.figure
import pytest

from grasper.atomic import AtomicOutput
from grasper.experiment import RunConfig, run_trials
from grasper.records import TrialRecord
from grasper.viz.curve import plot_learning_curve
from tests.faults.conftest import REPO, assert_nothing_lost, learned_bytes


def _temps(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".tmp" in p.name)


def test_a_committed_output_replaces_the_old_one_and_leaves_no_temp(tmp_path: Path) -> None:
    target = tmp_path / "run.rrd"
    target.write_bytes(b"old")
    with AtomicOutput(target, keep_suffix=True) as out:
        assert out.temp.name.endswith(".tmp.rrd") and out.temp.parent == tmp_path
        out.temp.write_bytes(b"new recording")
        assert target.read_bytes() == b"old"  # nothing visible until the commit
    assert target.read_bytes() == b"new recording"
    assert _temps(tmp_path) == []


def test_a_writer_that_fails_leaves_the_old_output(tmp_path: Path) -> None:
    target = tmp_path / "curve.png"
    target.write_bytes(b"old png")
    with pytest.raises(RuntimeError), AtomicOutput(target, keep_suffix=True) as out:
        out.temp.write_bytes(b"half a p")
        raise RuntimeError("the plot failed")
    assert target.read_bytes() == b"old png"
    assert _temps(tmp_path) == []


def test_a_killed_writer_leaves_the_old_output_and_the_next_write_removes_its_temp(tmp_path: Path) -> None:
    target = tmp_path / "run.rrd"
    target.write_bytes(b"old")
    code = textwrap.dedent("""
        import os, sys
        from grasper.atomic import AtomicOutput
        out = AtomicOutput(sys.argv[1], keep_suffix=True)
        out.temp.write_bytes(b"torn")
        os._exit(9)  # killed before the commit
    """)
    done = subprocess.run([sys.executable, "-c", code, str(target)], env=dict(os.environ, PYTHONPATH=str(REPO)))
    assert done.returncode == 9
    assert target.read_bytes() == b"old"
    assert len(_temps(tmp_path)) == 1  # the dead writer's temp
    with AtomicOutput(target) as out:
        out.temp.write_bytes(b"new")
    assert target.read_bytes() == b"new" and _temps(tmp_path) == []


def test_a_symlinked_output_target_keeps_its_link(tmp_path: Path) -> None:
    real = tmp_path / "real.png"
    real.write_bytes(b"old")
    link = tmp_path / "link.png"
    link.symlink_to(real)
    with AtomicOutput(link, keep_suffix=True) as out:
        out.temp.write_bytes(b"new")
    assert link.is_symlink() and real.read_bytes() == b"new"


def test_the_learning_curve_png_is_the_old_one_if_the_plot_fails(tmp_path: Path,
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    png = tmp_path / "curve.png"
    records = [TrialRecord(index=i, piece="p", scene={}, success=i % 2 == 0, outcome="") for i in range(6)]
    plot_learning_curve(records, png)
    good = png.read_bytes()
    assert good.startswith(b"\x89PNG")

    def torn_savefig(self: object, fname: object, **kwargs: object) -> None:
        Path(str(fname)).write_bytes(good[:100])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", torn_savefig)
    with pytest.raises(OSError, match="No space left"):
        plot_learning_curve(records[:3], png)
    assert png.read_bytes() == good and _temps(tmp_path) == []


def test_a_run_writes_its_json_png_and_recording_whole(learned_kb: Path, tmp_path: Path) -> None:
    before = learned_bytes(learned_kb)
    out = tmp_path / "out"
    cfg = RunConfig(trials=1, seed=3, kb_dir=learned_kb, learn=False, json_path=out / "run.json",
                    rerun_path=out / "run.rrd", progress=False)
    result = run_trials(cfg)
    assert result.json_path == out / "run.json" and result.json_path.read_text().startswith("{")
    assert (out / "run.png").read_bytes().startswith(b"\x89PNG")
    assert (out / "run.rrd").stat().st_size > 0
    assert _temps(out) == []
    assert_nothing_lost(before, learned_kb)
