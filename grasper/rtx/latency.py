"""Reply latency of ``grasper emulator`` as an outside driver sees it, idle and under load.

:func:`run_latency_bench` starts ``grasper emulator`` in its own process with its
defaults (the wall clock, the MuJoCo workcell if it builds), connects a raw pyserial
client that keeps the real arm's 8 ms spacing and, while the zed moves back and forth
(so the physics runs), times each command from the end of its write to the last byte of
its reply (a blocking read: the client's own wake-up is included, so these are upper
bounds of the emulator's latency).  It does so idle, with ``load`` busy processes on the
machine, and with that load and ``-vv`` (every frame logged, to a file).

The real arm needs about 3.1 ms to send 3 bytes at 9600 baud; a read-once client such as
Shearer's reads 10 ms after writing, so ``over_10ms`` counts the replies it would miss.
Not a test: the figures depend on the machine.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

__all__ = ["run_latency_bench", "latency_summary"]

SPACING_S = 0.008  # the real arm's command spacing
REPO = Path(__file__).resolve().parents[2]


def latency_summary(seconds: list[float]) -> dict[str, float | int]:
    """p50, p99 and max (ms) and the count over 5 and 10 ms of a list of latencies (s)."""
    xs = sorted(seconds)
    n = len(xs)
    if not n:
        return {"n": 0}
    return {"n": n, "p50_ms": 1e3 * xs[n // 2], "p99_ms": 1e3 * xs[min(n - 1, int(0.99 * n))],
            "max_ms": 1e3 * xs[-1], "over_5ms": sum(x > 0.005 for x in xs),
            "over_10ms": sum(x > 0.010 for x in xs)}


@contextmanager
def _emulator(args: list[str], log: Path | None) -> Iterator[str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH")) if p))
    err = open(log, "w") if log is not None else subprocess.DEVNULL  # noqa: SIM115 (closed below)
    proc = subprocess.Popen([sys.executable, "-m", "grasper.rtx.emulator.cli", *args],
                            stdout=subprocess.PIPE, stderr=err, text=True, env=env)
    try:
        assert proc.stdout is not None
        port = proc.stdout.readline().strip()
        if not port.startswith("/dev/"):
            raise RuntimeError(f"grasper emulator did not start (args {args})")
        yield port
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        if log is not None:
            err.close()  # type: ignore[union-attr]


@contextmanager
def _busy(processes: int) -> Iterator[None]:
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(processes)]
    try:
        yield
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()


def _client(port: str, commands: int) -> tuple[list[float], list[float], int]:
    """`commands` commands at 8 ms spacing while the zed moves up and down.

    Returns the write times (time.monotonic, after each write) of every command sent, the
    round trips (write to the reply's last byte) of the measured ones, and how many
    set-up commands came first.
    """
    import serial

    s = serial.Serial(port, 9600, timeout=0.5)
    lat: list[float] = []
    writes: list[float] = []
    last = 0.0

    def send(frame: bytes, n: int) -> bytes:
        nonlocal last
        wait = last + SPACING_S - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        last = time.monotonic()
        s.write(frame)
        t0 = time.monotonic()
        writes.append(t0)
        reply = s.read(n)
        lat.append(time.monotonic() - t0)
        return reply

    try:
        for frame in (b"\x00", b"\x29", b"\x00", b"\x27", b"\x29", b"\x27", b"\x29"):  # GO, FREE_OFF on both
            send(frame, 1)
        send(bytes([0x72, 4, 0xCC]), 1)
        send(bytes([0x7A, 100, 0]), 1)  # zed SPEED 100: 1000 counts/s
        setup = len(writes)
        lat.clear()
        k = 0
        while len(lat) < commands:
            goal = -400 if k % 2 else -40  # counts below the power-up position
            send(bytes([0x72, 3, 0xCC]), 1)
            send(bytes([0x7A, goal & 0xFF, (goal >> 8) & 0xFF]), 1)
            send(b"\xa4", 1)  # numeric go, zed
            for _ in range(60):  # poll, read the position and the force while it moves
                status = send(b"\x12", 3)
                if len(lat) >= commands or len(status) < 3 or not status[1] & 1:
                    break
                send(b"\x4a", 3)
                send(bytes([0x62, 11, 0xCC]), 1)
                send(b"\x6a", 3)
            k += 1
    finally:
        s.close()
    return writes, lat, setup


def run_latency_bench(commands: int = 1000, load: int = 2, backend: str = "auto") -> dict[str, Any]:
    """Reply latency (ms) idle, with `load` busy processes, and with that load and -vv.

    ``reply`` is the emulator's: from the client's write to the emulator's write of the
    reply (both on the system-wide monotonic clock, the emulator's from
    ``--timing-log``); ``round_trip`` is the client's, to the reply's last byte read.
    """
    out: dict[str, Any] = {"spacing_ms": 1e3 * SPACING_S, "load_processes": load, "backend": backend}
    with tempfile.TemporaryDirectory() as tmp:
        for name, busy, verbose in (("idle", 0, False), (f"load{load}", load, False),
                                    (f"load{load}_vv", load, True)):
            times = Path(tmp) / f"{name}.times"
            args = ["--backend", backend, "--timing-log", str(times)] + (["-vv"] if verbose else [])
            log = Path(tmp) / f"{name}.log" if verbose else None
            with _emulator(args, log) as port, _busy(busy):
                writes, trips, setup = _client(port, commands)
            replies = [float(v) for v in times.read_text().split()]
            if len(replies) != len(writes):
                raise RuntimeError(f"{len(writes)} commands but {len(replies)} replies")
            out[name] = {"reply": latency_summary([r - w for r, w in zip(replies, writes, strict=True)][setup:]),
                         "round_trip": latency_summary(trips)}
            if log is not None:
                out[name]["log_lines"] = sum(1 for _ in log.open())
    return out


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run_latency_bench(), indent=1))
