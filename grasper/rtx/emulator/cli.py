"""``grasper emulator``: the emulated RTX controller on a pseudo-terminal, for any client.

``main(argv)`` prints the pty's device path and serves until interrupted; ``make_backend``
builds the mechanism (the MuJoCo workcell of :mod:`grasper.sim` or the kinematic stand-in).
"""

from __future__ import annotations

import argparse
import logging
import logging.handlers
import queue
import signal
import sys
import time
from pathlib import Path

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.rtx.emulator.faults import FaultPlan
from grasper.rtx.emulator.framing import STRICT_TOLERANCE_S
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
                   help="at exit, write the time.monotonic() of every reply sent, one a line (for "
                        "latency benchmarks: the clock is system-wide)")
    p.add_argument("-v", "--verbose", action="count", default=0, help="-v info, -vv every frame")
    args = p.parse_args(argv)
    if args.strict_timing and args.deterministic:
        p.error("--strict-timing needs the wall clock (drop --deterministic)")
    return args


def _logging(verbose: int) -> logging.handlers.QueueListener:
    """Log records go through a queue to a thread that writes them: the server only enqueues."""
    records: queue.SimpleQueue[logging.LogRecord] = queue.SimpleQueue()
    out = logging.StreamHandler(sys.stderr)
    out.setFormatter(logging.Formatter("%(asctime)s %(name)s %(message)s"))
    listener = logging.handlers.QueueListener(records, out)
    root = logging.getLogger()
    root.handlers[:] = [logging.handlers.QueueHandler(records)]
    root.setLevel(logging.WARNING - 10 * min(2, verbose))
    listener.start()
    return listener


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``grasper emulator``: print the pty path, serve until interrupted."""
    args = _parse_args(argv)
    signal.signal(signal.SIGTERM, _interrupt)  # `kill` ends it like Ctrl-C: stats, then exit
    listener = _logging(args.verbose)
    faults = FaultPlan(drop_rate=args.drop, delay_rate=args.delay, corrupt_rate=args.corrupt,
                       delay_s=args.delay_ms / 1000.0, silent_after=args.silent_after,
                       seed=args.fault_seed)
    emu = RtxEmulator(make_backend(args.backend, args.seed),
                      clock="deterministic" if args.deterministic else "realtime",
                      tick_s=args.tick_ms / 1000.0, faults=faults, strict_timing=args.strict_timing,
                      strict_tolerance_s=args.strict_tolerance_ms / 1000.0)
    replies = emu.keep_reply_times() if args.timing_log is not None else None
    try:
        with emu:
            print(emu.port, flush=True)
            try:
                while True:
                    time.sleep(1.0)
            except KeyboardInterrupt:
                pass
        if replies is not None:
            args.timing_log.write_text("".join(f"{t:.6f}\n" for t in replies))
        s = emu.stats
        print(f"frames {s.frames}, bytes in {s.bytes_in}, out {s.bytes_out}, "
              f"controller time {s.sim_time_s:.2f} s, overruns {s.overruns}", file=sys.stderr)
    finally:
        listener.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
