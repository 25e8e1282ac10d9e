"""Injected faults: the driver resyncs and continues, or stops both IPs and raises."""

from __future__ import annotations

import random
from collections.abc import Iterator

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from grasper.rtx.emulator.faults import FaultPlan
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm
from grasper.rtx.errors import ArmError, SerialTimeoutError
from grasper.rtx.host.arm import ArmConfig, RtxArm
from grasper.rtx.host.driver import DriverConfig, RtxDriver
from grasper.rtx.host.link import RtxLink
from grasper.rtx.joints import MOTORS, check_targets, motor_at
from grasper.rtx.protocol import (
    Command,
    Op,
    Param,
    Reply,
    ReplyKind,
    checksum,
    command_length,
    encode_reply,
)


@pytest.fixture
def powered(emulator: RtxEmulator) -> Iterator[RtxDriver]:
    with RtxDriver.open(emulator.port, spacing_s=0.0, reply_timeout_s=0.1) as drv:
        drv.both(Op.FREE_OFF)
        yield drv


@pytest.mark.parametrize(
    "plan",
    [FaultPlan(drop_at=frozenset({3, 11})), FaultPlan(corrupt_at=frozenset({2, 30, 60})),
     FaultPlan(delay_at=frozenset({4}), delay_s=0.25), FaultPlan(drop_rate=0.02, corrupt_rate=0.02, seed=7)],
    ids=["drop", "corrupt", "delay", "mixed"],
)
def test_driver_resyncs_and_continues(emulator: RtxEmulator, standin: KinematicArm,
                                      powered: RtxDriver, plan: FaultPlan) -> None:
    inj = emulator.set_faults(plan)
    powered.move({"zed": -200, "shoulder": 500})
    powered.move({"zed": -300})
    assert inj.injected, "no fault was injected"
    assert powered.traffic.resyncs >= 1
    emulator.set_faults(None)
    assert abs(powered.actual("zed") + 300) <= 1 and abs(powered.actual("shoulder") - 500) <= 1
    assert abs(standin.position("zed") - (-150.0 - 300 / 3.75)) < 0.5


def test_silent_controller_stops_both_ips_and_raises(emulator: RtxEmulator, powered: RtxDriver) -> None:
    n = len(emulator.frames)
    emulator.set_faults(FaultPlan(silent_after=0))
    with pytest.raises(SerialTimeoutError, match=r"failed after 2 resyncs .*DEAD_STOP was sent to both IPs"):
        powered.move({"zed": -100})
    stops = {ip for ip, frame, _ in list(emulator.frames)[n:] if frame == b"\x24"}
    assert stops == {0, 1}


# -- fuzz: random replies never make the driver send an out-of-range move ----------------


class RandomPort:
    """Answers every frame with random bytes or a random reply of a plausible type."""

    def __init__(self, seed: int, garbage: float) -> None:
        self.rng = random.Random(seed)
        self.garbage = garbage
        self.pending = bytearray()
        self.sel = 0  # IDENTIFY and TOGGLE_ONCE answer consistently, the rest is random

    @property
    def in_waiting(self) -> int:
        return 0

    def write(self, frame: bytes) -> int:
        assert len(frame) == command_length(frame[0])
        self.pending = bytearray(self._reply(frame))
        return len(frame)

    def read(self, size: int = 1) -> bytes:
        out, self.pending = bytes(self.pending[:size]), self.pending[size:]
        return out

    def close(self) -> None:
        pass

    def _reply(self, frame: bytes) -> bytes:
        r = self.rng
        if r.random() < self.garbage:
            return bytes(r.randrange(256) for _ in range(r.randrange(4)))
        v = r.randrange(-0x8000, 0x8000) if r.random() < 0.3 else r.randrange(-3000, 3000)
        op = frame[0]
        if op == 0x29:
            self.sel = 1 - self.sel
            return b"\x00"
        kinds = {0x01: Reply(ReplyKind.IDENT, self.sel), 0x00: Reply(ReplyKind.IDENT, self.sel),
                 0x38: Reply(ReplyKind.VERSION, self.sel, 1, 2)}
        if op in kinds:
            return encode_reply(kinds[op])
        if 0x10 <= op <= 0x17:
            return encode_reply(Reply(ReplyKind.STATUS, op & 7, r.randrange(256), 1))
        if 0x40 <= op <= 0x4F:
            return encode_reply(Reply(ReplyKind.IMM_READ, checksum(v), v))
        if 0x68 <= op <= 0x6F:
            return encode_reply(Reply(ReplyKind.DEF_READ, checksum(v), v))
        if 0x58 <= op <= 0x5F or 0x78 <= op <= 0x7F:
            w = frame[1] | frame[2] << 8
            return bytes([(0xA0 if op < 0x60 else 0xF0) | checksum(w)])
        if 0x60 <= op <= 0x67:
            return b"\xc0"
        if 0x70 <= op <= 0x77:
            return b"\xe0"
        return bytes([r.choice([0] * 20 + [3, 0x0F])])


class RecordingLink(RtxLink):
    """Records every NEW_POSITION write with the IP the driver believed it addressed."""

    def __init__(self, *a: object, **k: object) -> None:
        super().__init__(*a, **k)  # type: ignore[arg-type]
        self.moves: list[tuple[int | None, int, int]] = []
        self._code: int | None = None

    def exchange(self, cmd: Command):  # type: ignore[no-untyped-def]
        if cmd.op is Op.WRITE_SELECT:
            self._code = cmd.value
        elif cmd.op is Op.WRITE_VALUE and self._code == Param.NEW_POSITION:
            self.moves.append((self.selected, cmd.index, cmd.value))
        return super().exchange(cmd)


def _pretend_homed(arm: RtxArm) -> None:
    from grasper.rtx.host.kinematics import JointAngles, to_counts

    arm.joints = JointAngles(-280.0, 10.0, 80.0, 0.0)
    arm.drv.targets.update(to_counts(arm.joints), gripper=300)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), garbage=st.sampled_from([0.0, 0.02, 0.2, 1.0]))
def test_random_replies_never_cause_an_out_of_range_move(seed: int, garbage: float) -> None:
    from grasper.rtx.host.link import LinkConfig

    link = RecordingLink(RandomPort(seed, garbage),
                         LinkConfig(spacing_s=0.0, max_resyncs=1, resync_quiet_s=0.0, clock="commands"))
    drv = RtxDriver(link, DriverConfig(busy_retries=20, max_polls=30, move_timeout_s=2.0))
    arm = RtxArm(drv, ArmConfig(max_polls=30, op_timeout_s=2.0))
    ops = [link.handshake, arm.home, lambda: _pretend_homed(arm),
           lambda: arm.move_to(330.0, 0.0, 40.0, 90.0), lambda: arm.open_to(60.0),
           lambda: arm.descend(0.0), arm.close, lambda: arm.lift(60.0), lambda: arm.hold(0.2),
           arm.release, arm.park, lambda: arm.move_to(250.0, -100.0, 30.0, -170.0)]
    for op in ops:
        try:
            op()
        except ArmError:
            pass
    for ip, ctl, value in link.moves:
        spec = motor_at(ip, ctl) if ip is not None else None
        assert spec is not None, f"NEW_POSITION to an unknown controller IP{ip}/{ctl}"
        assert spec.min_counts <= value <= spec.max_counts, (spec.name, value)
        check_targets({spec.name: value}, None if spec.name != "yaw" else drv.targets.get("elbow"))
    assert link.traffic.commands > 0
    assert all(MOTORS[m].min_counts <= v <= MOTORS[m].max_counts for m, v in drv.targets.items())
