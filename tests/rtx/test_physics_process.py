"""The mechanism in a process of its own (what `grasper emulator` runs by default)."""

from __future__ import annotations

import select
import time

import pytest

from grasper.rtx.emulator.physics_process import RemoteBackend
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import DEFAULT_START
from grasper.rtx.protocol import Param


def _await_reading(b: RemoteBackend) -> None:
    assert select.select([b.reading_fd()], [], [], 10.0)[0], "no reading from the physics process"


def test_a_remote_stand_in_follows_its_setpoints_one_reading_per_step() -> None:
    b = RemoteBackend("standin", nice=0)
    try:
        assert b.kind == "KinematicArm"
        assert b.position("zed") == DEFAULT_START["zed"]
        assert b.fresh()  # the first reading
        assert not b.fresh()
        b.set_setpoint("zed", -200.0)
        b.set_force_limit("zed", 0.5)
        b.step(0.008)  # handed over; the reading comes when the child has stepped
        _await_reading(b)
        assert b.fresh() and not b.fresh()
        assert b.position("zed") == -200.0 and b.time() == pytest.approx(0.008)
        with pytest.raises(ValueError):
            b.set_force_limit("zed", 0.0)
    finally:
        b.close()
    assert b._proc.returncode == 0  # it ended with its pipe


def test_the_emulator_serves_a_remote_mechanism_on_the_wall_clock() -> None:
    from grasper.rtx.host.driver import RtxDriver
    from grasper.rtx.protocol import Op

    b = RemoteBackend("standin")
    try:
        with RtxEmulator(b, clock="realtime") as emu, RtxDriver.open(emu.port, spacing_s=0.008) as drv:
            drv.both(Op.FREE_OFF)
            drv.write_param("zed", Param.SPEED, 50)  # 500 counts/s
            t = time.monotonic()
            drv.move({"zed": -150})
            assert time.monotonic() - t >= 0.25  # the motion took its physical time
            assert abs(drv.actual("zed") + 150) <= 1  # the servo took the mechanism's readings
            assert abs(b.position("zed") - (DEFAULT_START["zed"] - 40.0)) < 0.5  # 150 counts = 40 mm
    finally:
        b.close()


def test_the_line_keeps_answering_when_the_physics_process_dies() -> None:
    from grasper.rtx.host.driver import RtxDriver
    from grasper.rtx.protocol import Op

    b = RemoteBackend("standin")
    try:
        with RtxEmulator(b, clock="realtime") as emu, RtxDriver.open(emu.port, spacing_s=0.008) as drv:
            drv.both(Op.FREE_OFF)
            b._proc.kill()
            b._proc.wait()
            t0 = time.process_time()
            for _ in range(25):
                drv.send(1, Op.GENERAL_STATUS)
            assert b.gone and b.reading_fd() is None
            assert time.process_time() - t0 < 0.5  # the serving thread does not spin on the dead pipe
            assert emu.stats.frames > 25
    finally:
        b.close()
