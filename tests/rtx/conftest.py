"""Shared fixtures: emulators on real ptys, homed arms, the kinematic stand-in."""

from __future__ import annotations

from collections.abc import Iterator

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
