"""A serial port that fails mid-run (unplugged adapter, I/O error) ends the run: every later
trial would fail the same way, so it must not be recorded trial after trial (issue 16, 3)."""

from __future__ import annotations

import pytest
import serial

from grasper.errors import ArmError, LineLostError
from grasper.rig import Rig
from grasper.rtx.host.link import LinkConfig, RtxLink
from grasper.rtx.protocol import Command, Op


class _UnpluggedPort:
    in_waiting = 0

    def write(self, data: bytes) -> int:
        raise serial.SerialException("write failed: [Errno 5] Input/output error")

    def read(self, n: int = 1) -> bytes:
        raise serial.SerialException("read failed")


def test_a_failing_port_is_a_lost_line_that_ends_the_run() -> None:
    link = RtxLink(_UnpluggedPort(), LinkConfig(spacing_s=0.0))  # type: ignore[arg-type]
    with pytest.raises(LineLostError, match="serial line failed during") as info:
        link.exchange(Command(Op.VERSION, 0, 0, 0))
    assert info.value.ends_run


class _Arm:
    def __init__(self, error: Exception) -> None:
        self.error = error

    def pose(self):  # type: ignore[no-untyped-def]
        raise self.error


def test_recover_goes_on_after_an_arm_error_but_not_after_a_lost_line() -> None:
    Rig(_Arm(ArmError("blocked")), camera=None).recover()  # type: ignore[arg-type]
    Rig(_Arm(KeyError("a bug")), camera=None).recover()  # type: ignore[arg-type]
    with pytest.raises(LineLostError):
        Rig(_Arm(LineLostError("gone")), camera=None).recover()  # type: ignore[arg-type]
