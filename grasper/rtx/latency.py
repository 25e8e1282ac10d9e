"""Reply latency of ``grasper emulator`` as an outside driver sees it, idle and under load.

:func:`run_latency_bench` starts ``grasper emulator`` in its own process with its
defaults (the wall clock, the MuJoCo workcell if it builds, physics in a child process,
the serving thread's priority raised where permitted), connects a raw pyserial client
that keeps the real arm's 8 ms spacing and, while the zed moves back and forth (so the
physics runs), times each command.  It does so under several conditions (``VARIANTS``):
idle; with ``load`` busy processes (``while True: pass``, at the default nice, each in
a session of its own) on the machine; with that load and ``-vv`` (every frame logged, to a
file); and with that load and ``--priority normal`` (what an unprivileged user gets).

Two figures per command:

* ``reply``: from just *before* the client's write to the emulator's write of the reply
  (both on the system-wide monotonic clock, the emulator's from ``--timing-log``).  So it
  includes the client's write, the pty's hand-over and the emulator's wake-up: an upper
  bound of what the emulator adds.  This is the figure the bounds of issue 12 are about.
  It is split in two: ``line``, from before the write to the emulator's read of the
  command's bytes (the kernel's hand-over through the pty and the emulator's wake-up),
  and ``compute``, from that read to the reply's write (the emulator's own time).
* ``floor_*`` conditions: the same client against a trivial server on a pty (no
  controller: it frames the bytes and answers each command at once with fixed bytes of
  the expected length, from one thread at the emulator's priority).  It is what any
  emulator on a pty can do on this machine: the pty hands bytes over through a kernel
  worker thread, which runs at normal priority, so busy processes delay it.
* ``round_trip``: from before the write to the reply's last byte read by the client (a
  blocking read: the client's own wake-up is in it).

The client's thread asks for SCHED_FIFO where permitted (``client_priority="high"``), so
that the instrument's own time stamps are not delayed by the load; the emulator's
threads' scheduling, the machine's load average and the CPU time stolen by the
hypervisor during the run are reported with every condition.  The real arm needs about
3.1 ms to send 3 bytes at 9600 baud; a read-once client such as Shearer's reads 10 ms
after writing, so ``over_10ms`` counts the replies it would miss.  Not a test: the
figures depend on the machine (and on whatever else runs on it).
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

__all__ = ["run_latency_bench", "latency_summary", "VARIANTS", "FLOOR_VARIANTS"]

SPACING_S = 0.008  # the real arm's command spacing
CLIENT_RT_PRIORITY = 10  # the client's SCHED_FIFO priority (below the emulator's)
REPO = Path(__file__).resolve().parents[2]
VARIANTS = ("idle", "load", "load_vv", "load_normal")  # conditions, see the module doc
FLOOR_VARIANTS = ("floor_idle", "floor_load")  # the same, against the trivial server
_THREE_BYTE_REPLIES = frozenset({0x12, 0x4A, 0x6A})  # the client's reads and status polls


def latency_summary(seconds: list[float]) -> dict[str, float | int]:
    """p50, p99, p99.9 and max (ms) and the count over 5 and 10 ms of latencies (s)."""
    xs = sorted(seconds)
    n = len(xs)
    if not n:
        return {"n": 0}
    return {"n": n, "p50_ms": 1e3 * xs[n // 2], "p99_ms": 1e3 * xs[min(n - 1, int(0.99 * n))],
            "p999_ms": 1e3 * xs[min(n - 1, int(0.999 * n))], "max_ms": 1e3 * xs[-1],
            "over_5ms": sum(x > 0.005 for x in xs), "over_10ms": sum(x > 0.010 for x in xs)}


def _floor_server(timing_log: Path, high: bool) -> None:
    """The trivial server of the ``floor_*`` conditions: print the pty path, serve until SIGTERM."""
    import select
    import signal
    import tty

    from grasper.rtx.emulator.pty_port import raise_thread_priority
    from grasper.rtx.protocol import command_length

    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)
    master, slave = os.openpty()
    tty.setraw(slave)
    print(os.ttyname(slave), flush=True)
    print(f"floor server: {raise_thread_priority() if high else 'normal'}", file=sys.stderr, flush=True)
    times: list[tuple[float, float]] = []
    buf = b""
    try:
        while True:
            if not select.select([master], [], [], 0.05)[0]:
                continue
            buf += os.read(master, 4096)
            t = time.monotonic()
            while buf and len(buf) >= command_length(buf[0]):
                first, buf = buf[0], buf[command_length(buf[0]):]
                os.write(master, b"\x80\x00\x00" if first in _THREE_BYTE_REPLIES else b"\x00")
                times.append((t, time.monotonic()))
    except KeyboardInterrupt:
        pass
    timing_log.write_text("".join(f"{w:.6f} {r:.6f}\n" for r, w in times))


@contextmanager
def _emulator(args: list[str], log: Path | None, floor: bool = False) -> Iterator[tuple[str, int]]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH")) if p))
    err = open(log, "w") if log is not None else subprocess.DEVNULL  # noqa: SIM115 (closed below)
    module = "grasper.rtx.latency" if floor else "grasper.rtx.emulator.cli"
    proc = subprocess.Popen([sys.executable, "-m", module, *(["--floor-server"] if floor else []), *args],
                            stdout=subprocess.PIPE, stderr=err, text=True, env=env)
    try:
        assert proc.stdout is not None
        port = proc.stdout.readline().strip()
        if not port.startswith("/dev/"):
            raise RuntimeError(f"grasper emulator did not start (args {args})")
        yield port, proc.pid
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        if log is not None:
            err.close()  # type: ignore[union-attr]


@contextmanager
def _busy(processes: int) -> Iterator[None]:
    # each in a session of its own, as two programs started independently would be (with the
    # kernel's autogroup scheduling, processes of one session share one session's CPU share)
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"], start_new_session=True)
            for _ in range(processes)]
    try:
        yield
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()


def _threads(pid: int) -> list[str]:
    """Each thread of `pid` and its descendants: 'comm policy/priority nice' (from /proc)."""
    policies = {0: "other", 1: "fifo", 2: "rr", 3: "batch", 5: "idle", 6: "deadline"}
    out: list[str] = []
    todo = [pid]
    while todo:
        p = todo.pop()
        try:
            for tid in sorted(os.listdir(f"/proc/{p}/task"), key=int):
                stat = Path(f"/proc/{p}/task/{tid}/stat").read_text()
                comm, rest = stat[stat.index("(") + 1: stat.rindex(")")], stat[stat.rindex(")") + 2:].split()
                nice, rt, policy = int(rest[16]), int(rest[37]), int(rest[38])
                out.append(f"{p}/{tid} {comm} {policies.get(policy, policy)}/{rt} nice {nice}")
                children = Path(f"/proc/{p}/task/{tid}/children").read_text().split()
                todo += [int(c) for c in children]
        except OSError:
            continue
    return out


def _steal_jiffies() -> tuple[int, int]:
    """(stolen, total) CPU jiffies so far, from /proc/stat (0, 1 where unavailable)."""
    try:
        fields = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    except (OSError, ValueError):
        return 0, 1
    return (fields[7] if len(fields) > 7 else 0), sum(fields[:8])


@contextmanager
def _client_priority(high: bool) -> Iterator[str]:
    """Raise the calling thread to SCHED_FIFO for the block, if asked and permitted."""
    if not high:
        yield "normal"
        return
    try:
        old = os.sched_getscheduler(0), os.sched_getparam(0)
        os.sched_setscheduler(0, os.SCHED_FIFO | os.SCHED_RESET_ON_FORK, os.sched_param(CLIENT_RT_PRIORITY))
    except (AttributeError, OSError):
        yield "normal (raising the priority is not permitted)"
        return
    try:
        yield f"SCHED_FIFO {CLIENT_RT_PRIORITY}"
    finally:
        os.sched_setscheduler(0, old[0], old[1])


def _client(port: str, commands: int) -> tuple[list[float], list[float], int]:
    """`commands` commands at 8 ms spacing while the zed moves up and down.

    Returns the times just before each write (time.monotonic) of every command sent, the
    round trips (from then to the reply's last byte) of the measured ones, and how many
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
        t0 = last = time.monotonic()
        s.write(frame)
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


def run_latency_bench(commands: int = 1000, load: int = 2, backend: str = "auto",
                      variants: tuple[str, ...] = VARIANTS, client_priority: bool = True,
                      extra_args: tuple[str, ...] = ()) -> dict[str, Any]:
    """Reply latency (ms) under the conditions `variants` (see the module doc).

    Each condition's key is its name with ``load`` replaced by ``load<N>``; it holds the
    ``reply`` and ``round_trip`` summaries, the load average before and after, the share
    of CPU time stolen by the hypervisor, the emulator's threads and, with ``-vv``, the
    number of log lines written.
    """
    out: dict[str, Any] = {"spacing_ms": 1e3 * SPACING_S, "load_processes": load, "backend": backend,
                           "cpus": os.cpu_count()}
    with tempfile.TemporaryDirectory() as tmp:
        for variant in variants:
            if variant not in VARIANTS + FLOOR_VARIANTS:
                raise ValueError(f"unknown condition {variant!r}")
            name = variant.replace("load", f"load{load}")
            floor = variant.startswith("floor_")
            busy = load if "load" in variant else 0
            times = Path(tmp) / f"{name}.times"
            args = ["--timing-log", str(times)] + ([] if floor else ["--backend", backend, *extra_args])
            args += ["-vv"] if variant.endswith("_vv") else []
            args += ["--priority", "normal"] if variant.endswith("_normal") else []
            log = Path(tmp) / f"{name}.log" if variant.endswith("_vv") else None
            load_before = os.getloadavg()
            steal0 = _steal_jiffies()
            with _emulator(args, log, floor) as (port, pid), _busy(busy):
                threads = _threads(pid)
                with _client_priority(client_priority) as client:
                    writes, trips, setup = _client(port, commands)
            steal1 = _steal_jiffies()
            rows = [[float(v) for v in line.split()] for line in times.read_text().splitlines()]
            if len(rows) != len(writes):
                raise RuntimeError(f"{len(writes)} commands but {len(rows)} replies")
            rows, sent = rows[setup:], writes[setup:]
            out[name] = {"reply": latency_summary([r[0] - w for r, w in zip(rows, sent, strict=True)]),
                         "line": latency_summary([r[1] - w for r, w in zip(rows, sent, strict=True)]),
                         "compute": latency_summary([r[0] - r[1] for r in rows]),
                         "round_trip": latency_summary(trips),
                         "loadavg_before": load_before, "loadavg_after": os.getloadavg(),
                         "steal_pct": 100.0 * (steal1[0] - steal0[0]) / max(1, steal1[1] - steal0[1]),
                         "emulator_threads": threads, "client": client}
            if log is not None:
                out[name]["log_lines"] = sum(1 for _ in log.open())
    return out


def _main(argv: list[str] | None = None) -> int:  # pragma: no cover
    import argparse
    import json

    p = argparse.ArgumentParser(prog="python -m grasper.rtx.latency", description=__doc__.split("\n")[0])
    p.add_argument("--floor-server", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--timing-log", type=Path, help=argparse.SUPPRESS)
    p.add_argument("--priority", default="high", help=argparse.SUPPRESS)
    p.add_argument("--commands", type=int, default=1000, help="measured commands per condition")
    p.add_argument("--load", type=int, default=2, help="busy processes in the loaded conditions")
    p.add_argument("--backend", default="auto", choices=("auto", "mujoco", "standin"))
    p.add_argument("--variants", default=",".join(VARIANTS),
                   help=f"comma-separated, of {', '.join(VARIANTS + FLOOR_VARIANTS)}")
    p.add_argument("--client-normal", action="store_true", help="leave the client at normal priority")
    p.add_argument("--emulator-args", default="", help="extra arguments for grasper emulator")
    a = p.parse_args(argv)
    if a.floor_server:
        _floor_server(a.timing_log, a.priority == "high")
        return 0
    out = run_latency_bench(a.commands, a.load, a.backend, tuple(a.variants.split(",")),
                            not a.client_normal, tuple(a.emulator_args.split()))
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_main())
