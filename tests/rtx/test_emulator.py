"""The emulated controller answers byte for byte as rtx-protocol.md section 10 describes."""

from __future__ import annotations

import random
import time

import serial
from hypothesis import given, settings
from hypothesis import strategies as st

from grasper.rtx.emulator.axis import DRIVE_FULL_SCALE
from grasper.rtx.emulator.controller import Controller
from grasper.rtx.emulator.framing import FrameStream
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm
from grasper.rtx.protocol import Code, Param, reply_length


def _ctl(**kw: object) -> Controller:
    return Controller(KinematicArm(**kw))  # type: ignore[arg-type]


def test_power_up_restarted_state_and_go() -> None:
    c = _ctl()
    assert c.handle(b"\x01") == b"\x0f"  # restarted: answers 0x0F
    assert c.handle(b"\x29") == b"\x0f"  # ... and does not toggle
    assert c.handle(b"\x00") == b"\x00"  # GO: ACK, leaves the restarted state
    assert c.handle(b"\x01") == b"\x20"
    assert c.handle(b"\x00") == b"\x20"  # GO on a running IP answers its identity
    assert c.handle(b"\x29") == b"\x00" and c.selected == 1
    assert c.handle(b"\x01") == b"\x0f"  # IP1 still restarted
    c.handle(b"\x00")
    assert c.handle(b"\x01") == b"\x21"
    assert c.handle(b"\x20") == b"\x00"  # IP_RESET: restarted again
    assert c.handle(b"\x01") == b"\x0f"


def test_toggle_modes() -> None:
    c = _ctl()
    for _ in range(2):
        c.handle(b"\x00")
        c.handle(b"\x29")
    assert c.selected == 0
    assert c.handle(b"\x2a") == b"\x00" and c.selected == 1  # TOGGLE_ON on IP0 passes on
    assert c.handle(b"\x2a") == b"\x00" and c.selected == 0  # ... sent once to each IP
    assert [c.handle(b"\x01") for _ in range(4)] == [b"\x20", b"\x21", b"\x20", b"\x21"]
    assert c.handle(b"\x28") == b"\x00" and c.selected == 0  # TOGGLE_OFF on IP0
    assert [c.handle(b"\x01") for _ in range(2)] == [b"\x20", b"\x20"]


def test_error_codes_checksums_and_status_bits() -> None:
    c = _ctl()
    c.handle(b"\x00")
    assert c.handle(b"\x02") == bytes([Code.CMD_OOR])
    assert c.handle(b"\x45") == bytes([Code.SELECT_OOR])  # controller 5
    assert c.handle(bytes([0x70, 11, 0])) == bytes([Code.READ_ONLY])  # CURRENT_FORCE
    assert c.handle(bytes([0x70, 4, 0xCC])) == b"\xe0"  # SPEED, Shearer/iLab form
    assert c.handle(bytes([0x7C, 150, 0])) == b"\xff"  # worked example of section 2.2
    assert c.handle(bytes([0x60, 4, 0])) == b"\xc0"  # UvA form
    assert c.handle(b"\x6c") == bytes([0xDF, 150, 0])
    assert c.handle(bytes([0x5A, 0x34, 0x12])) == bytes([0xA0 | (4 ^ 3 ^ 2 ^ 1)])
    r = c.handle(b"\x4a")
    assert r[0] == 0x80 | (4 ^ 3 ^ 2 ^ 1) and r[1:] == b"\x34\x12"
    g = c.handle(b"\x17")
    assert g[0] == 0x17 and g[1] & 0x08  # initial general status: axes reset -> home me


def _running_ip1(**kw: object) -> Controller:
    c = _ctl(**kw)
    c.handle(b"\x00")
    c.handle(b"\x29")
    c.handle(b"\x00")
    c.handle(b"\x27")  # FREE_OFF on IP1
    return c


def test_numeric_go_axis_busy_and_completion() -> None:
    c = _running_ip1()
    c.handle(bytes([0x72, 3, 0]))
    c.handle(bytes([0x7A, 0x9C, 0xFF]))  # zed NEW_POSITION -100
    assert c.handle(b"\xa4") == b"\x00"
    c.advance(0.008)
    assert c.handle(b"\xa4") == bytes([Code.AXIS_BUSY])
    assert c.handle(b"\x12")[1] & 0x01
    for _ in range(200):
        c.advance(0.008)
    assert not c.handle(b"\x12")[1] & 0x01
    assert c.axis("zed").read(Param.CURRENT_POSITION) == -100


def test_blocked_axis_stalls_error_grows_force_rises() -> None:
    b = KinematicArm(floor_zed_mm=-160.0)  # 10 mm below the power-up pose
    c = _running_ip1()
    c.mech.backend = b
    c.advance(0.0)
    c.handle(bytes([0x72, 10, 0]))
    c.handle(bytes([0x7A, 60, 0]))  # MAX_FORCE 60
    c.handle(bytes([0x72, 3, 0]))
    c.handle(bytes([0x7A, 0x18, 0xFC]))  # NEW_POSITION -1000 counts (-267 mm)
    c.handle(b"\xa4")
    forces, errors = [], []
    for _ in range(300):
        c.advance(0.008)
        forces.append(c.axis("zed").force)
        errors.append(abs(c.axis("zed").error))
    assert max(forces[:5]) < 10  # free motion reads low
    assert abs(max(forces) - 60) <= 1  # a stall against MAX_FORCE 60 reads about 60
    assert max(errors) > 100
    assert c.handle(b"\x12")[1] & 0x0C == 0x0C  # error limit exceeded, axis reset
    assert b.effort("zed") <= 0.6 + 1e-9  # MAX_FORCE 60 -> force limit 0.6
    assert DRIVE_FULL_SCALE == 100


def test_attach_keeps_counts_and_moves_new_mechanism() -> None:
    c = _running_ip1()
    before = {m: round(c.axis(m).actual) for m in ("zed", "shoulder", "elbow", "yaw")}
    new = KinematicArm({"zed": -300.0, "shoulder": -40.0, "elbow": 10.0, "yaw": 30.0, "gripper": 5.0})
    c.attach(new)
    assert {m: round(c.axis(m).actual) for m in before} == before
    assert abs(new.position("zed") + 150.0) < 1e-6


@settings(max_examples=200, deadline=None)
@given(st.lists(st.binary(min_size=1, max_size=8), max_size=40))
def test_random_bytes_never_crash_the_controller(chunks: list[bytes]) -> None:
    c = _ctl()
    asm = FrameStream()
    t = 0.0
    for chunk in chunks:
        for byte in chunk:  # byte by byte, so every frame reaches the handler
            for ev in asm.feed(bytes([byte]), t):
                reply = c.frame_error(ev.error) if ev.error is not None else c.handle(ev.frame)
                assert len(reply) == reply_length(reply[0], ev.frame[:1] == b"\x38")
            c.advance(0.008)
        t += 0.02
        asm.poll(t)


def test_pty_frame_timeout_stream_and_fuzz(emulator: RtxEmulator) -> None:
    s = serial.Serial(emulator.port, 9600, timeout=0.2)
    try:
        s.write(b"\x00")
        assert s.read(1) == b"\x00"
        s.write(b"\x70")  # first byte of a 3-byte frame only
        assert s.read(1) == bytes([Code.FRAME_TIMEOUT])
        s.write(b"\x01\x01\x17")  # three frames in one write: three commands, three replies
        assert s.read(5) == b"\x20\x20\x17\x08\x00"
        sent = emulator.stats.bytes_in + 2000
        s.write(random.Random(12).randbytes(2000))  # every byte a command: resets, toggles, moves
        t_end = time.monotonic() + 10.0
        while emulator.stats.bytes_in < sent and time.monotonic() < t_end:  # all of it answered
            time.sleep(0.01)
        time.sleep(0.05)  # a partial frame at the end times out
        s.reset_input_buffer()
        s.write(b"\x28")
        s.read(1)
        s.write(b"\x01")
        assert s.read(1) in (b"\x20", b"\x21", b"\x0f")  # still alive and answering
        s.write(b"\x17")
        first = s.read(1)  # 0x17 + status, or 0x0F from an IP the fuzz reset
        assert len(first + s.read(reply_length(first[0]) - 1)) == reply_length(first[0])
    finally:
        s.close()
    assert emulator._thread is not None and emulator._thread.is_alive()


def test_cli_help_and_backend_choice(capsys: object) -> None:
    import pytest

    from grasper.rtx.emulator.cli import main, make_backend

    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    assert isinstance(make_backend("standin"), KinematicArm)


def test_realtime_clock_and_live_attach() -> None:
    from grasper.rtx.host.driver import RtxDriver
    from grasper.rtx.protocol import Op

    with RtxEmulator(KinematicArm(), clock="realtime") as emu:
        with RtxDriver.open(emu.port, spacing_s=0.008) as drv:
            drv.both(Op.FREE_OFF)
            drv.write_param("zed", Param.SPEED, 50)  # 500 counts/s
            t = time.monotonic()
            drv.move({"zed": -150})
            assert time.monotonic() - t >= 0.25  # the motion took its physical time
            new = KinematicArm({"zed": 0.0, "shoulder": 0.0, "elbow": 0.0, "yaw": 0.0, "gripper": 0.0})
            emu.attach(new)
            assert abs(drv.actual("zed") + 150) <= 1  # counts carried over
            assert abs(new.position("zed") - (-150.0 - 40.0)) < 0.5  # new mechanism put in place
            drv.move({"zed": 0})
            assert abs(new.position("zed") + 150.0) < 0.5
