"""Controller behaviour of issue 12: INIT and soak run, stalls are reported, bytes are a stream,
strict timing rejects commands that break the 8 ms rule."""

from __future__ import annotations

import pytest

from grasper.rtx.emulator.box import ControllerBox
from grasper.rtx.emulator.controller import Controller
from grasper.rtx.emulator.framing import FrameStream
from grasper.rtx.emulator.programs import END_COUNTS, FACTORY_COUNTS, SOAK_FRACTION
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm
from grasper.rtx.errors import ArmError
from grasper.rtx.host import homing
from grasper.rtx.host.driver import RtxDriver
from grasper.rtx.joints import MOTORS
from grasper.rtx.protocol import Code, Op, Param, Status

TICK = 0.008


def _running() -> Controller:
    """Both IPs out of the restarted state, IP1 selected, nothing powered."""
    c = Controller(KinematicArm())
    for _ in range(2):
        c.handle(b"\x00")
        c.handle(b"\x29")
    c.handle(b"\x29")
    assert c.selected == 1
    return c


def _on(c: Controller, ip: int, frame: bytes) -> bytes:
    if c.selected != ip:
        assert c.handle(b"\x29") == b"\x00"
    return c.handle(frame)


def _run_until_idle(c: Controller, ips: tuple[int, ...], max_s: float) -> float:
    t = 0.0
    while any(_on(c, ip, b"\x17")[1] & Status.TASK_IN_PROGRESS for ip in ips):
        c.advance(TICK)
        t += TICK
        assert t < max_s, "the program did not end"
    return t


def _counts(c: Controller) -> dict[str, int]:
    return {m: c.axis(m).read(Param.CURRENT_POSITION) for m in MOTORS}


def test_init_homes_each_ip_and_clears_the_reset_bit() -> None:
    c = _running()
    assert _on(c, 1, b"\x17")[1] & Status.RESET and _on(c, 0, b"\x17")[1] & Status.RESET
    assert _on(c, 1, b"\x08") == b"\x00" and _on(c, 0, b"\x08") == b"\x00"  # INIT to both IPs
    c.advance(TICK)
    assert _on(c, 1, b"\x17")[1] & Status.TASK_IN_PROGRESS
    assert _on(c, 1, b"\xa4") == bytes([Code.AXIS_BUSY])  # motion refused while it runs
    seconds = _run_until_idle(c, (0, 1), max_s=200.0)
    assert 5.0 < seconds < 120.0  # end stop to end stop at homing speeds (UvA waits ~80 s)
    for ip in (0, 1):
        assert not _on(c, ip, b"\x17")[1] & (Status.RESET | Status.ERROR_LIMIT)  # "initialised"
    assert _counts(c) == END_COUNTS
    assert c.axis("zed").read(Param.SPEED) == 50  # defaults restored


def test_init_ends_where_the_host_homing_sequence_ends() -> None:
    host = KinematicArm()
    with RtxEmulator(host) as emu, RtxDriver.open(emu.port, spacing_s=0.0, clock="commands") as drv:
        homing.home(drv)
    c = _running()
    for ip in (1, 0):
        _on(c, ip, b"\x08")
    _run_until_idle(c, (0, 1), max_s=200.0)
    ip_init = c.mech.backend
    assert all(abs(ip_init.position(j) - host.position(j)) < 0.2 for j in ("zed", "shoulder", "elbow", "yaw"))
    assert FACTORY_COUNTS == homing.REFERENCE_COUNTS and END_COUNTS == homing.END_POSITION_COUNTS


def test_soak_exercises_the_axes_until_stop_soak() -> None:
    c = _running()
    start = c.axis("shoulder").actual
    assert _on(c, 1, b"\x09") == b"\x00"  # START_SOAK
    seen = []
    for _ in range(1500):  # 12 s
        c.advance(TICK)
        seen.append(c.axis("shoulder").actual - start)
    amplitude = SOAK_FRACTION * (MOTORS["shoulder"].max_counts - MOTORS["shoulder"].min_counts)
    assert max(seen) == pytest.approx(amplitude, abs=2) and min(seen) == pytest.approx(-amplitude, abs=2)
    crossings = sum(1 for a, b in zip(seen, seen[1:], strict=False) if a < 0 <= b)
    assert crossings >= 2  # back and forth, more than once
    assert _on(c, 1, b"\x0b") == b"\x00"  # STOP_SOAK
    held = c.axis("shoulder").actual
    for _ in range(50):
        c.advance(TICK)
    assert c.axis("shoulder").actual == pytest.approx(held, abs=1)
    assert not _on(c, 1, b"\x17")[1] & Status.TASK_IN_PROGRESS


def test_a_stop_aborts_init_soak_and_stop_soak_cancels_the_soak_after_init() -> None:
    c = _running()
    _on(c, 1, b"\x0a")  # INIT_SOAK
    for _ in range(20):
        c.advance(TICK)
    assert _on(c, 1, b"\x24") == b"\x00"  # DEAD_STOP: the program ends, still uninitialised
    assert not _on(c, 1, b"\x17")[1] & Status.TASK_IN_PROGRESS
    assert _on(c, 1, b"\x17")[1] & Status.RESET
    _on(c, 0, b"\x0a")
    assert _on(c, 0, b"\x0b") == b"\x00"  # STOP_SOAK during the INIT part: no soak afterwards
    _run_until_idle(c, (0,), max_s=200.0)
    assert not _on(c, 0, b"\x17")[1] & Status.RESET


def _go_to(c: Controller, motor: str, counts: int, max_ticks: int = 2000) -> int:
    """Numeric move of one IP1 motor; the motor status byte once the task has ended."""
    ctl = MOTORS[motor].ctl
    _on(c, 1, bytes([0x70 + ctl, Param.NEW_POSITION, 0xCC]))
    _on(c, 1, bytes([0x78 + ctl, counts & 0xFF, (counts >> 8) & 0xFF]))
    assert _on(c, 1, bytes([0xA0 | 1 << ctl])) == b"\x00"
    for _ in range(max_ticks):
        c.advance(TICK)
        status = _on(c, 1, bytes([0x10 + ctl]))[1]
        if not status & Status.TASK_IN_PROGRESS:
            return status
    raise AssertionError(f"{motor} move did not end")


def test_a_stalled_numeric_move_reports_the_stall_not_arrival() -> None:
    c = _running()
    _on(c, 1, b"\x27")  # FREE_OFF
    _on(c, 1, bytes([0x5C, 0, 0]))  # gripper CURRENT_POSITION := 0 where it is (40 mm open)
    open_counts = round((90.0 - 40.0) * MOTORS["gripper"].counts_per_unit)  # to the open end stop
    status = _go_to(c, "gripper", open_counts)
    assert not status & Status.STOPPED  # a free move arrives
    status = _go_to(c, "gripper", open_counts + 150)  # 150 counts beyond the end stop
    assert status & Status.STOPPED and not status & Status.ERROR_LIMIT  # stalled below the limit
    assert _on(c, 1, b"\x17")[1] & Status.STOPPED  # general status: some axes have stopped
    g = c.axis("gripper")
    assert g.read(Param.CURRENT_POSITION) == open_counts + 150  # the set-point: still pushing
    assert g.read(Param.CP_ERROR) == pytest.approx(150, abs=2)  # the shortfall
    assert g.read(Param.CURRENT_FORCE) == g.read(Param.MAX_FORCE)  # drive at its limit
    assert c.mech.backend.position("gripper") == pytest.approx(90.0)
    assert not _go_to(c, "gripper", open_counts - 100) & Status.STOPPED  # a new move clears it


def test_bytes_are_a_stream_however_they_are_split() -> None:
    frames = [b"\x00", b"\x01", bytes([0x70, 4, 0xCC]), bytes([0x78, 150, 0]), b"\x17"]
    data = b"".join(frames)
    one = FrameStream().feed(data, 0.0)
    assert [e.frame for e in one] == frames
    split = FrameStream()
    events = [e for i in range(len(data)) for e in split.feed(data[i:i + 1], 0.001 * i)]
    assert [e.frame for e in events] == frames
    box = ControllerBox(KinematicArm())
    assert box.receive(b"\x00\x01\x29", 0.0)[1].reply == b"\x20"  # GO, IDENTIFY, TOGGLE_ONCE
    assert [s.reply for s in box.receive(b"\x00\x01", 0.0)] == [b"\x00", b"\x21"]


def test_strict_timing_rejects_a_command_inside_the_8_ms_frame() -> None:
    s = FrameStream(strict=True, tolerance_s=0.0005)
    assert [e.frame for e in s.feed(b"\x01", 0.000)] == [b"\x01"]
    assert [e.frame for e in s.feed(b"\x17", 0.008)] == [b"\x17"]  # 8 ms later: fine
    late = s.feed(bytes([0x70, 4, 0xCC]), 0.011)  # 3 ms after the last start: overrun
    assert [e.error for e in late] == [Code.FRAME_OVERRUN]
    assert s.feed(b"\x01", 0.0125) == []  # still inside that frame: discarded, answered once
    assert [e.frame for e in s.feed(b"\x01", 0.0161)] == [b"\x01"]  # the frame closed
    assert (s.overruns, s.discarded) == (1, 4)
    assert [e.frame for e in FrameStream().feed(b"\x01\x01", 0.0)] == [b"\x01", b"\x01"]  # opt-in
    with pytest.raises(ValueError, match="strict_timing"):
        ControllerBox(KinematicArm(), strict_timing=True)


def test_strict_timing_on_the_wall_clock_against_two_drivers() -> None:
    # The emulator judges spacing by when it reads the bytes, and a reader that was late for
    # one command (a loaded machine) sees the next one early: the compliant driver keeps a
    # wide margin, 50 ms instead of 8.
    with RtxEmulator(KinematicArm(), clock="realtime", strict_timing=True) as emu:
        with RtxDriver.open(emu.port, spacing_s=0.05) as drv:
            drv.both(Op.FREE_OFF)
            assert drv.general_status(1) & Status.RESET
        assert emu.stats.overruns == 0
        with pytest.raises(ArmError):  # breaks it: FRAME_OVERRUN replies, resyncs, gives up
            with RtxDriver.open(emu.port, spacing_s=0.0, reply_timeout_s=0.05, max_resyncs=1) as drv:
                for _ in range(20):
                    drv.general_status(1)
                    drv.position("zed")
        assert emu.stats.overruns >= 1
