"""``grasper emulator``: the emulated RTX controller on a pseudo-terminal, for any client.

``main(argv)`` prints the pty's device path and serves until interrupted; ``make_backend``
builds the mechanism (the MuJoCo workcell of :mod:`grasper.sim` or the kinematic stand-in).

Nothing but the controller runs on the reply path.  The process that owns the pty has one
working thread, which answers every command at once from the state of the last servo
tick and runs the servo ticks in between; with the default ``--priority high`` it asks for
the real-time scheduling policy (or a negative nice) so that busy processes on the machine
do not delay it.  The mechanism and its physics run in a child process at a lower priority
(``--physics process``, :mod:`grasper.rtx.emulator.physics_process`); the log lines
(``-vv``: one per frame) are written by another child, to which the working thread hands
each line with a non-blocking pipe write after the replies went out (a line that does
not fit, behind a stalled terminal, is dropped and counted).  The main thread only waits
for a signal.
"""

from __future__ import annotations

import argparse
import gc
import logging
import os
import signal
import subprocess
import sys
from pathlib import Path

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.rtx.emulator.faults import FaultPlan
from grasper.rtx.emulator.framing import STRICT_TOLERANCE_S
from grasper.rtx.emulator.physics_process import PHYSICS_NICE, RemoteBackend
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.protocol import FRAME_S

__all__ = ["main", "make_backend"]

logger = logging.getLogger(__name__)


def make_backend(kind: str = "auto", seed: int = 0) -> ArmBackend:
    """The MuJoCo workcell's backend (``grasper.sim.Workcell``) or the kinematic stand-in."""
    if kind in ("auto", "mujoco"):
        try:
            from grasper.sim import Workcell  # type: ignore[attr-defined]

            return Workcell(seed).backend  # type: ignore[no-any-return]
        except Exception as err:  # ImportError, or a workcell that failed to build
            if kind == "mujoco":
                raise
            logger.warning("MuJoCo workcell unavailable (%s); using the kinematic stand-in", err)
    from grasper.rtx.emulator.standin import KinematicArm

    return KinematicArm()


def _parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="grasper emulator",
        description="Emulate the UMI RTX controller (two IPs) on a pseudo-terminal. The servos run on "
                    "the wall clock; a command is answered as soon as it is read, from the last servo "
                    "tick's state, and the physics and the log (-vv) wait until the reply is out (the real "
                    "arm's 9600 baud line takes ~3 ms for a 3-byte reply).",
        epilog="Drive scale: MAX_FORCE/CURRENT_FORCE 0..100 = 0..peak force; SPEED s = 10 s counts/s. "
               "INIT and the soak commands run the IPs' built-in programs; a stalled move reports the "
               "axis-stopped bit (see grasper/rtx/emulator/programs.py and axis.py for what is assumed).",
    )
    p.add_argument("--backend", choices=("auto", "mujoco", "standin"), default="auto",
                   help="mechanism: the MuJoCo workcell (auto: if importable) or the kinematic stand-in")
    p.add_argument("--seed", type=int, default=0, help="workcell seed for the MuJoCo backend")
    p.add_argument("--physics", choices=("process", "inline"), default="process",
                   help="run the mechanism in a child process (the default: its physics never delays "
                        "a reply; the servos take its readings when they come, a fraction of a tick "
                        "after the set-points went) or in the serving thread (a reply may wait for one "
                        "tick's physics); --deterministic always runs it inline")
    p.add_argument("--physics-nice", type=int, default=PHYSICS_NICE,
                   help="--physics process: niceness added to the physics process")
    p.add_argument("--priority", choices=("high", "normal"), default="high",
                   help="high: the serving thread asks for SCHED_FIFO, else a negative nice, where "
                        "permitted (the default); normal: it runs as any process")
    p.set_defaults(deterministic=False)
    clock = p.add_mutually_exclusive_group()
    clock.add_argument("--realtime", dest="deterministic", action="store_false",
                       help="servos paced by the wall clock (the default)")
    clock.add_argument("--deterministic", action="store_true",
                       help="controller time advances one tick per frame received, not with the wall clock "
                            "(reproducible runs; a client that sleeps sees no motion meanwhile)")
    p.add_argument("--tick-ms", type=float, default=FRAME_S * 1000, help="controller time per servo tick")
    p.add_argument("--strict-timing", action="store_true",
                   help="answer FRAME_OVERRUN (0x0C) to a command that starts less than 8 ms after the "
                        "previous one started, and discard its bytes, as we assume the real IP does")
    p.add_argument("--strict-tolerance-ms", type=float, default=STRICT_TOLERANCE_S * 1000,
                   help="--strict-timing: how much earlier than 8 ms a command may start (arrival jitter)")
    p.add_argument("--drop", type=float, default=0.0, help="fault: fraction of replies dropped")
    p.add_argument("--delay", type=float, default=0.0, help="fault: fraction of replies delayed")
    p.add_argument("--delay-ms", type=float, default=200.0, help="fault: delay of delayed replies")
    p.add_argument("--corrupt", type=float, default=0.0, help="fault: fraction with a flipped bit")
    p.add_argument("--silent-after", type=int, default=None, help="fault: no replies after N frames")
    p.add_argument("--fault-seed", type=int, default=0)
    p.add_argument("--timing-log", type=Path, default=None, metavar="FILE",
                   help="at exit, write for every reply sent the time.monotonic() when it was written "
                        "and when its command's last bytes were read, one reply a line (for latency "
                        "benchmarks: the clock is system-wide)")
    p.add_argument("-v", "--verbose", action="count", default=0, help="-v info, -vv every frame")
    args = p.parse_args(argv)
    if args.strict_timing and args.deterministic:
        p.error("--strict-timing needs the wall clock (drop --deterministic)")
    return args


_LOG_PUMP = ("import os, signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n"
             "while b := os.read(0, 65536):\n    os.write(2, b)\n")


class _PipeHandler(logging.Handler):
    """Log lines to a pipe, never blocking: a line that does not fit is dropped and counted."""

    def __init__(self, fd: int) -> None:
        super().__init__()
        self.fd = fd
        self.dropped = 0

    def emit(self, record: logging.LogRecord) -> None:
        try:
            line = (self.format(record) + "\n").encode(errors="replace")
        except Exception:
            self.handleError(record)
            return
        try:
            if self.dropped and os.write(self.fd, f"[{self.dropped} log lines dropped]\n".encode()):
                self.dropped = 0
            os.write(self.fd, line)
        except BlockingIOError:
            self.dropped += 1
        except OSError:
            pass


class _Logging:
    """Log records are written to stderr by a child process (see the module doc)."""

    def __init__(self, verbose: int) -> None:
        self.pump = subprocess.Popen([sys.executable, "-c", _LOG_PUMP], stdin=subprocess.PIPE)
        assert self.pump.stdin is not None
        os.set_blocking(self.pump.stdin.fileno(), False)
        self.handler = _PipeHandler(self.pump.stdin.fileno())
        self.handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(message)s"))
        root = logging.getLogger()
        root.handlers[:] = [self.handler]
        root.setLevel(logging.WARNING - 10 * min(2, verbose))

    def stop(self) -> None:
        """Flush (blocking now), end the pump and wait until it has written everything."""
        logging.getLogger().handlers[:] = []
        assert self.pump.stdin is not None
        os.set_blocking(self.pump.stdin.fileno(), True)
        if self.handler.dropped:
            try:
                os.write(self.pump.stdin.fileno(), f"[{self.handler.dropped} log lines dropped]\n".encode())
            except OSError:
                pass
        try:
            self.pump.stdin.close()
        except OSError:
            pass
        self.pump.wait()


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``grasper emulator``: print the pty path, serve until interrupted."""
    args = _parse_args(argv)
    signal.signal(signal.SIGTERM, _interrupt)  # `kill` ends it like Ctrl-C: stats, then exit
    log = _Logging(args.verbose)
    faults = FaultPlan(drop_rate=args.drop, delay_rate=args.delay, corrupt_rate=args.corrupt,
                       delay_s=args.delay_ms / 1000.0, silent_after=args.silent_after,
                       seed=args.fault_seed)
    remote: RemoteBackend | None = None
    try:
        if args.physics == "process" and not args.deterministic:
            remote = RemoteBackend(args.backend, args.seed, nice=args.physics_nice)
            backend: ArmBackend = remote
            physics = f"process {remote.kind}, nice +{args.physics_nice}"
        else:
            backend = make_backend(args.backend, args.seed)
            physics = f"inline {type(backend).__name__}"
        emu = RtxEmulator(backend, clock="deterministic" if args.deterministic else "realtime",
                          tick_s=args.tick_ms / 1000.0, faults=faults, strict_timing=args.strict_timing,
                          strict_tolerance_s=args.strict_tolerance_ms / 1000.0, priority=args.priority)
        replies = emu.keep_reply_times() if args.timing_log is not None else None
        gc.collect()
        gc.freeze()  # the start-up objects are never scanned again: short collections on the reply path
        with emu:
            print(emu.port, flush=True)
            print(f"grasper emulator on {emu.port}: serving thread {emu.priority}; physics {physics}",
                  file=sys.stderr, flush=True)
            try:
                while True:
                    signal.pause()  # the main thread holds nothing while the serving thread works
            except KeyboardInterrupt:
                pass
        if replies is not None:
            args.timing_log.write_text("".join(f"{w:.6f} {r:.6f}\n" for r, w in replies))
        s = emu.stats
        print(f"frames {s.frames}, bytes in {s.bytes_in}, out {s.bytes_out}, "
              f"controller time {s.sim_time_s:.2f} s, overruns {s.overruns}, lost {emu.lost_s:.3f} s",
              file=sys.stderr)
    finally:
        if remote is not None:
            remote.close()
        log.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
