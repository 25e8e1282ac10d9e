"""Shared fixtures: emulators on real ptys (in this process or as `grasper emulator`), homed
arms, the kinematic stand-in, a CPU load."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm
from grasper.rtx.host.arm import RtxArm
from grasper.workcell import PIECE_THICKNESS_MM, ZED_TOP_TIP_HEIGHT_MM

PIECE_CENTRE_MM = (330.0, 0.0)
PIECE_HALF_MM = 20.0  # a 40 x 40 mm piece, PIECE_THICKNESS_MM thick


def piece_floor(pos: dict[str, float]) -> float | None:
    """Zed floor of a piece at PIECE_CENTRE_MM (nominal kinematics of the stand-in joints)."""
    from grasper.rtx.host.kinematics import JointAngles, forward

    p = forward(JointAngles(pos["zed"], pos["shoulder"], pos["elbow"], pos["yaw"]))
    inside = (abs(p.x_mm - PIECE_CENTRE_MM[0]) <= PIECE_HALF_MM
              and abs(p.y_mm - PIECE_CENTRE_MM[1]) <= PIECE_HALF_MM)
    top = PIECE_THICKNESS_MM if inside else 0.0
    return top - ZED_TOP_TIP_HEIGHT_MM


@pytest.fixture
def standin() -> KinematicArm:
    return KinematicArm(floor_zed_mm=piece_floor)


@pytest.fixture
def emulator(standin: KinematicArm) -> Iterator[RtxEmulator]:
    with RtxEmulator(standin) as emu:
        yield emu


@pytest.fixture(scope="module")
def homed() -> Iterator[tuple[RtxEmulator, KinematicArm, RtxArm]]:
    """One homed arm per test module (homing costs ~4500 commands)."""
    backend = KinematicArm(floor_zed_mm=piece_floor)
    with RtxEmulator(backend) as emu:
        arm = RtxArm.open(emu.port, spacing_s=0.0, clock="commands")
        arm.home()
        yield emu, backend, arm
        arm.disconnect()


@contextmanager
def cpu_load(processes: int = 2) -> Iterator[list[subprocess.Popen[bytes]]]:
    """`processes` busy processes on the machine while the block runs (ended by their pids).

    Each is in a session of its own, as independently started programs are: with the kernel's
    autogroup scheduling, one session's processes would share one session's CPU share."""
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"], start_new_session=True)
            for _ in range(processes)]
    try:
        yield hogs
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()


@contextmanager
def emulator_process(*args: str, stderr: Path | None = None) -> Iterator[str]:
    """`grasper emulator ARGS` in its own process, as outside drivers run it; yields the pty path.

    Its stderr goes to the file `stderr` if given (readable once the block has ended)."""
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    err = open(stderr, "w") if stderr is not None else subprocess.PIPE  # noqa: SIM115 (closed below)
    proc = subprocess.Popen([sys.executable, "-m", "grasper.rtx.emulator.cli", *args],
                            stdout=subprocess.PIPE, stderr=err, text=True, env=env)
    try:
        assert proc.stdout is not None
        port = proc.stdout.readline().strip()
        if not port.startswith("/dev/"):
            proc.wait(timeout=10)
            text = stderr.read_text() if stderr is not None else proc.stderr.read() if proc.stderr else ""
            raise AssertionError(f"grasper emulator did not start: {text}")
        yield port
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        if stderr is not None:
            err.close()  # type: ignore[union-attr]
