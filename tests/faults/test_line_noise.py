"""Requirement 6: the driver never learns from line noise (issue 13).

Status replies carry no checksum, so a flipped bit read as a stall: with 5% of status
replies corrupted, 12 of 30 free-air descents were reported as stalls (the issue saw 9),
and a stall is what the KB learns from.  The driver now reads a status that would end or
fail an operation again (and a third time when the two disagree).  The handshake used to
end a run on one dropped reply; its steps are now retried a bounded number of times.
"""

from __future__ import annotations

import random
import time
from collections.abc import Iterator

import pytest

from grasper.rtx.emulator.faults import FaultPlan
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm
from grasper.rtx.errors import SerialTimeoutError
from grasper.rtx.host.arm import RtxArm
from grasper.rtx.host.driver import RtxDriver
from grasper.rtx.host.link import LinkConfig, SerialPort, open_serial
from grasper.rtx.protocol import Status
from tests.rtx.conftest import PIECE_CENTRE_MM, piece_floor

NOISE = 0.05  # share of status replies with one bit flipped
FREE_AIR_MM = (250.0, 100.0)  # no piece under the fingers here


class NoisyPort:
    """A serial port whose status replies get one bit flipped at a seeded rate."""

    def __init__(self, port: SerialPort, seed: int) -> None:
        self.port, self.rng, self.rate = port, random.Random(seed), 0.0
        self.flips = self.statuses = 0
        self._status_byte_next = False

    @property
    def in_waiting(self) -> int:
        return self.port.in_waiting

    def write(self, data: bytes) -> int | None:
        return self.port.write(data)

    def close(self) -> None:
        self.port.close()

    def read(self, size: int = 1) -> bytes:
        data = self.port.read(size)
        if self._status_byte_next and data:
            self._status_byte_next = False
            if self.rng.random() < self.rate:  # the status byte: no checksum guards it
                flipped = bytearray(data)
                flipped[0] ^= 1 << self.rng.randrange(8)
                data, self.flips = bytes(flipped), self.flips + 1
        elif size == 1 and data and data[0] >> 4 == 0x1:  # the first byte of a status reply
            self._status_byte_next = True
            self.statuses += 1
        return data


@pytest.fixture(scope="module")
def noisy_arm() -> Iterator[tuple[RtxArm, NoisyPort]]:
    with RtxEmulator(KinematicArm(floor_zed_mm=piece_floor)) as emu:
        port = NoisyPort(open_serial(emu.port, LinkConfig(spacing_s=0.0)), seed=13)
        port.rate = NOISE  # homing runs through the noise as well
        arm = RtxArm.open(port, spacing_s=0.0, clock="commands")
        arm.home()
        yield arm, port
        arm.disconnect()


def test_free_air_descents_through_status_noise_are_never_stalls(noisy_arm: tuple[RtxArm, NoisyPort]) -> None:
    arm, port = noisy_arm
    arm.move_to(*FREE_AIR_MM, 40.0, 0.0)
    flips0, statuses0 = port.flips, port.statuses
    stalls = []
    for _ in range(30):
        trace = arm.descend(1.0, max_force=60)
        if trace.stalled:
            stalls.append(trace.reason)
        arm.lift(40.0)
    statuses, flips = port.statuses - statuses0, port.flips - flips0
    assert statuses >= 200 and flips >= 0.03 * statuses, (statuses, flips)  # the noise was injected
    assert stalls == []


def test_real_stalls_are_still_reported_through_the_noise(noisy_arm: tuple[RtxArm, NoisyPort]) -> None:
    arm, port = noisy_arm
    arm.move_to(*PIECE_CENTRE_MM, 40.0, 0.0)
    reasons = []
    for _ in range(10):
        trace = arm.descend(1.0, max_force=60)  # the piece is 6 mm thick: the fingers land on it
        reasons.append(trace.reason)
        arm.lift(40.0)
    assert all(r.startswith("stall:") for r in reasons), reasons


@pytest.mark.parametrize(("reads", "expected"), [
    ([Status.TASK_IN_PROGRESS], Status.TASK_IN_PROGRESS),  # moving, nothing decided: one read
    ([Status.TASK_IN_PROGRESS | Status.ERROR_LIMIT, Status.TASK_IN_PROGRESS, Status.TASK_IN_PROGRESS],
     Status.TASK_IN_PROGRESS),  # a false stall outvoted
    ([0, Status.TASK_IN_PROGRESS, Status.TASK_IN_PROGRESS], Status.TASK_IN_PROGRESS),  # a false "done"
    ([Status.ERROR_LIMIT, Status.ERROR_LIMIT], Status.ERROR_LIMIT),  # a stall, confirmed
    ([0, 0], 0),  # done, confirmed
])
def test_a_deciding_status_is_confirmed_by_reading_it_again(reads: list[int], expected: int) -> None:
    pending = list(reads)
    assert RtxDriver.confirmed(lambda: int(pending.pop(0))) == expected
    assert pending == []  # no more reads than needed


def test_a_handshake_survives_dropped_replies() -> None:
    with RtxEmulator(KinematicArm(), faults=FaultPlan(drop_at=frozenset({0, 3}))) as emu, \
            RtxDriver.open(emu.port, spacing_s=0.0, reply_timeout_s=0.05) as drv:
        assert drv.link.traffic.handshake_retries >= 1
        assert drv.identify(0) == 0 and drv.identify(1) == 1


def test_a_handshake_with_a_silent_controller_gives_up_after_its_retries() -> None:
    with RtxEmulator(KinematicArm(), faults=FaultPlan(silent_after=0)) as emu:
        t0 = time.monotonic()
        with pytest.raises(SerialTimeoutError, match="no complete reply to TOGGLE_OFF"):
            RtxDriver.open(emu.port, spacing_s=0.0, reply_timeout_s=0.05, handshake_retries=2)
        assert time.monotonic() - t0 < 10.0
