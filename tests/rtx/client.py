"""An independent, third-party-style RTX client (Shearer/Wilson style), for the tests.

Written from rtx-protocol.md only, not from GRASPER's driver: write the frame, sleep a
fixed 10 ms, read *once* whatever is buffered, and never resync, so a reply that is not
there by then makes it lose sync for good (an assertion fails).  Non-toggle IP switching
by TOGGLE_ONCE + IDENTIFY, when the wanted IP is not the one last identified.
"""

from __future__ import annotations

import time

import serial

READ_AFTER_S = 0.010  # the one read, this long after the write
CTRLS = {"elbow": (1, 0), "shoulder": (1, 1), "zed": (1, 2), "yaw": (1, 3), "gripper": (1, 4),
         "wrist1": (0, 2), "wrist2": (0, 3)}


def _ck(lo: int, hi: int) -> int:
    return (lo & 15) ^ (lo >> 4) ^ (hi & 15) ^ (hi >> 4)


class ThirdPartyRtx:
    def __init__(self, path: str) -> None:
        self.s = serial.Serial(path, 9600, serial.EIGHTBITS, serial.PARITY_NONE,
                               serial.STOPBITS_ONE, timeout=0, xonxoff=False, rtscts=False)
        self.ip = -1
        self.commands = 0
        self.times: list[tuple[float, float]] = []  # per command: before its write, at its read
        self.raw(b"\x00")  # GO to whoever listens, reply flushed (as Shearer does)

    def raw(self, frame: bytes) -> bytes:
        t = time.monotonic()
        self.s.write(frame)
        time.sleep(READ_AFTER_S)
        self.commands += 1
        self.times.append((t, time.monotonic()))
        return self.s.read(64)

    def identify(self) -> int:
        r = self.raw(b"\x01")
        if r and r[0] in (0x0E, 0x0F):
            self.raw(b"\x00")
            r = self.raw(b"\x01")
        self.ip = r[0] - 0x20 if r else -1
        return self.ip

    def select(self, ip: int) -> None:
        if self.ip == ip:
            return
        for _ in range(4):
            if self.identify() == ip:
                return
            assert self.raw(b"\x29") == b"\x00"
        raise RuntimeError(f"cannot select IP{ip}")

    def cmd(self, ip: int, frame: bytes) -> bytes:
        self.select(ip)
        return self.raw(frame)

    def write_param(self, joint: str, code: int, value: int) -> None:
        ip, ctl = CTRLS[joint]
        lo, hi = value & 0xFF, (value >> 8) & 0xFF
        assert self.cmd(ip, bytes([0x70 + ctl, code, 0xCC])) == b"\xe0"
        assert self.cmd(ip, bytes([0x78 + ctl, lo, hi])) == bytes([0xF0 | _ck(lo, hi)])

    def read_position(self, joint: str) -> int:
        ip, ctl = CTRLS[joint]
        r = self.cmd(ip, bytes([0x48 + ctl]))
        assert len(r) == 3 and r[0] == 0x80 | _ck(r[1], r[2])
        v = r[1] | r[2] << 8
        return v - 0x10000 if v & 0x8000 else v

    def set_position(self, joint: str, value: int) -> None:
        ip, ctl = CTRLS[joint]
        lo, hi = value & 0xFF, (value >> 8) & 0xFF
        assert self.cmd(ip, bytes([0x58 + ctl, lo, hi])) == bytes([0xA0 | _ck(lo, hi)])

    def motor_status(self, joint: str) -> int:
        ip, ctl = CTRLS[joint]
        r = self.cmd(ip, bytes([0x10 + ctl]))
        assert len(r) == 3 and r[0] == 0x10 + ctl, r
        return r[1]

    def read_error(self, joint: str) -> int:
        ip, ctl = CTRLS[joint]
        r = self.cmd(ip, bytes([0x40 + ctl]))
        assert len(r) == 3 and r[0] == 0x80 | _ck(r[1], r[2]), r
        v = r[1] | r[2] << 8
        return v - 0x10000 if v & 0x8000 else v

    def busy(self) -> bool:
        busy = False
        for ip in (0, 1):
            r = self.cmd(ip, b"\x17")
            busy |= bool(r[1] & 1)
        return busy

    def wait(self) -> None:
        for _ in range(3000):
            if not self.busy():
                return
        raise RuntimeError("still busy")

    def manual(self, ip: int, word: int) -> None:
        assert self.cmd(ip, bytes([0x80, word & 0xFF, word >> 8])) == b"\x00"

    def go(self, ip: int, mask: int) -> None:
        for _ in range(500):
            r = self.cmd(ip, bytes([0xA0 | mask]))
            if r == b"\x00":
                return
            assert r == b"\x03"

    def close(self) -> None:
        self.s.close()
