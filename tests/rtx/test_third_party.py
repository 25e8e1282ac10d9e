"""Design to the protocol: an independent Shearer-style client drives the emulator."""

from __future__ import annotations

from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm

from .client import ThirdPartyRtx


def test_third_party_client_identifies_homes_and_moves(emulator: RtxEmulator, standin: KinematicArm) -> None:
    c = ThirdPartyRtx(emulator.port)
    try:
        c.select(0)
        assert c.ip == 0
        c.select(1)
        assert c.ip == 1
        for ip in (0, 1):  # FREE_OFF "allow power" on both IPs
            assert c.cmd(ip, b"\x27") == b"\x00"
        for j in ("zed", "shoulder", "elbow", "yaw", "gripper"):
            c.write_param(j, 4, 150)  # SPEED 150
            c.write_param(j, 10, 30)  # MAX_FORCE 30
        # home the zed the Shearer way: manual forward, wait for tasks, set max, move to 0
        c.manual(1, 0x0010)
        c.wait()
        assert c.cmd(1, b"\x12")[1] & 0x08  # motor status: axis reset at the end stop
        c.set_position("zed", 0)
        c.manual(1, 0x0000)
        assert abs(standin.position("zed")) < 0.5  # at the top of travel
        # numeric move of zed and shoulder (relative to where they are now)
        c.set_position("shoulder", 0)
        c.write_param("zed", 3, -375)  # NEW_POSITION: 100 mm down
        c.write_param("shoulder", 3, 292)  # +10 deg
        s0 = standin.position("shoulder")
        c.go(1, 0x02 | 0x04)
        c.wait()
        assert abs(c.read_position("zed") + 375) <= 1
        assert abs(standin.position("zed") + 100.0) < 0.5
        assert abs(standin.position("shoulder") - s0 - 10.0) < 0.1
    finally:
        c.close()
