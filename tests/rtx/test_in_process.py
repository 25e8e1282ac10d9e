"""The in-process line carries exactly the bytes the pty does, with the same outcomes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from grasper.experiment import RunConfig, make_planner, one_trial, open_rig
from grasper.kb import KnowledgeBase
from grasper.rtx.emulator.faults import FaultPlan
from grasper.rtx.emulator.in_process import InProcessLine
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm
from grasper.rtx.host.arm import RtxArm
from grasper.rtx.host.driver import RtxDriver
from grasper.rtx.protocol import Code, Op
from grasper.sim.rig import SIM_REPLY_TIMEOUT_S
from grasper.workcell import WORKSPACE_CENTER_MM

from .conftest import piece_floor

SEED = 7  # demo settings: trial 0 violates an expectation (a stub at the minimum opening)
TRIALS = 2


def _trials(tmp: Path, line: str) -> tuple[list[dict[str, Any]], bytes, bytes]:
    kb_dir = tmp / line
    kb_dir.mkdir()
    cfg = RunConfig(trials=TRIALS, seed=SEED, kb_dir=kb_dir, fresh=True, clutter="low", progress=False)
    kb = KnowledgeBase(kb_dir, fresh=True)
    planner = make_planner(cfg, kb)
    with open_rig(cfg.rig(), line=line) as rig:
        records = [one_trial(i, cfg, kb, planner, rig) for i in range(TRIALS)]
        box = rig.emulator.box
        rx, tx = bytes(box.rx), bytes(box.tx)
    keep = ("piece", "success", "outcome", "params", "readings", "violation", "tuned", "refused")
    return [{k: getattr(r, k) for k in keep} for r in records], rx, tx


def test_a_seeded_trial_puts_the_same_bytes_on_the_in_process_line_and_the_pty(tmp_path: Path) -> None:
    direct, rx_direct, tx_direct = _trials(tmp_path, "in-process")
    pty, rx_pty, tx_pty = _trials(tmp_path, "pty")
    assert len(rx_direct) > 7_000 and len(tx_direct) > 7_000  # homing (~3700 commands) and two trials
    assert rx_direct == rx_pty  # every byte the host wrote, in order
    assert tx_direct == tx_pty  # every byte the controller answered, in order
    assert direct == pty
    assert any(r["violation"] is not None for r in direct)  # a violation and its back-off too


def _session(port: Any, backend: KinematicArm) -> list[Any]:
    # as open_rig does: on the deterministic controller a reply is never late in controller
    # time, so the host's wall-clock reply timeout only has to outlast a stalled machine (the
    # default 0.1 s does not under load: the host resyncs and the bytes differ); the
    # in-process line keeps its own (line-time) read timeout whatever this says
    with RtxArm.open(port, spacing_s=0.0, clock="commands", reply_timeout_s=SIM_REPLY_TIMEOUT_S) as arm:
        arm.home()
        x, y = WORKSPACE_CENTER_MM
        traces = [arm.move_to(x, y, 40.0, 30.0), arm.open_to(60.0), arm.descend(0.0), arm.lift(40.0),
                  arm.close(), arm.park()]
    return traces


def test_the_driver_sees_the_same_controller_on_both_lines() -> None:
    line = InProcessLine(KinematicArm(floor_zed_mm=piece_floor))
    direct = _session(line, line.controller.mech.backend)  # type: ignore[arg-type]
    with RtxEmulator(KinematicArm(floor_zed_mm=piece_floor)) as emu:
        pty = _session(emu.port, emu.controller.mech.backend)  # type: ignore[arg-type]
        rx, tx = bytes(emu.box.rx), bytes(emu.box.tx)
    assert direct == pty
    assert direct[2].stalled  # the descent met the piece
    assert (bytes(line.box.rx), bytes(line.box.tx)) == (rx, tx)
    assert line.closed


def test_frame_timeout_and_faults_on_the_in_process_line() -> None:
    line = InProcessLine(KinematicArm(), timeout_s=0.05)
    line.write(b"\x00")
    assert line.read(1) == b"\x00"
    line.write(b"\x70")  # a partial frame: the read waits, the frame times out
    assert line.in_waiting == 0 and line.read(1) == bytes([Code.FRAME_TIMEOUT])
    line.write(b"\x01\x01")  # two frames in one write: two replies
    assert line.read(2) == b"\x20\x20"
    with RtxDriver.open(line, reply_timeout_s=0.05) as drv:
        drv.both(Op.FREE_OFF)
        inj = line.set_faults(FaultPlan(drop_at=frozenset({2}), delay_at=frozenset({6}), delay_s=0.2))
        drv.move({"zed": -300})
        assert [kind for _, kind in inj.injected] == ["drop", "delay"]
        assert drv.traffic.resyncs + drv.traffic.handshake_retries >= 2  # both faults recovered from
        assert abs(drv.actual("zed") + 300) <= 1


def test_a_closed_line_refuses_bytes() -> None:
    line = InProcessLine(KinematicArm())
    line.close()
    with pytest.raises(OSError, match="closed"):
        line.write(b"\x01")
