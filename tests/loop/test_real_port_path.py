"""`--port` + `--images`: the real-arm code path, run against the emulator on a pty.

The planner side is the same as on the simulated workcell; only the camera (an image
folder) and the scoring (monitors only, no simulator) differ.
"""

from __future__ import annotations

from pathlib import Path

import cv2

from grasper.experiment import RunConfig, run_trials
from grasper.rtx.emulator.cli import make_backend
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.sim.rig import simulated_picture


def test_a_trial_runs_over_a_serial_port_with_pictures_from_a_folder(tmp_path: Path) -> None:
    frames = tmp_path / "frames"
    frames.mkdir()
    cv2.imwrite(str(frames / "0001.png"), simulated_picture(seed=3, trial=0).image)
    kb = tmp_path / "kb"
    kb.mkdir()
    with RtxEmulator(make_backend("standin")) as emulator:
        result = run_trials(RunConfig(trials=1, kb_dir=kb, fresh=True, port=emulator.port, images=frames,
                                      progress=False, serial_spacing_s=0.0))
    (record,) = result.records
    assert record.refused is None and record.plan, record.outcome
    # no simulator: success is what the monitors saw (the stand-in has no piece to hold,
    # so the closing fingers meet nothing and an expectation is violated)
    assert record.success == (record.violation is None)
    assert record.violation is not None and record.tuned
