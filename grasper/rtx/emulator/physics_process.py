"""The mechanism in a process of its own, so that its physics never delays a reply.

``grasper emulator`` answers the serial line from one process and runs the mechanism (the
MuJoCo workcell, or the stand-in) in a child process started by :class:`RemoteBackend`.
The two talk through two pipes of fixed-size records, each one write (atomic: smaller
than ``PIPE_BUF``):

* commands, line -> physics: ``dt`` to simulate, then the five joint set-points and force
  limits (:data:`~grasper.rtx.emulator.arm_backend.JOINTS` order);
* readings, physics -> line: a sequence number, the five encoder positions and efforts,
  the simulated time and the wall time spent in physics so far.

:class:`RemoteBackend` is an :class:`~grasper.rtx.emulator.arm_backend.ArmBackend`:
``step`` hands a command to the child and returns at once (non-blocking; if the pipe is
full the time is added to the next command), ``position`` and ``effort`` give the latest
reading the child has published.  It also has ``reading_fd()``, the pipe the readings
come on, and ``fresh()``, whether a new reading came since last asked: the controller
(``Controller.advance`` / ``Controller.sense``) sends a tick's set-points, and its servos
take the readings of that step when they come, a fraction of a millisecond later, while
the line waits on both the serial port and that pipe.  So the servo tick of the line's
process costs a pipe write and, later, a read.  A child that falls behind catches up by
simulating the time of all the commands that queued up in one step (at most
``MAX_CATCH_UP_S``; more is dropped, with a warning), and the servos see one reading for
those ticks, not a mechanism that stood still.

The child runs at a lower priority (``nice``, which any process may raise), so that on a
busy machine the scheduler prefers the line; it exits when the line's end of the command
pipe closes (the emulator exited or died).
"""

from __future__ import annotations

import argparse
import logging
import os
import select
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

from grasper.rtx.emulator.arm_backend import JOINTS

__all__ = ["RemoteBackend", "PHYSICS_NICE", "MAX_CATCH_UP_S"]

logger = logging.getLogger(__name__)

PHYSICS_NICE = 5  # niceness added to the physics process
MAX_CATCH_UP_S = 0.25  # most simulated time one catch-up step runs
START_TIMEOUT_S = 120.0  # building the MuJoCo workcell takes a few seconds
_N = len(JOINTS)
_CMD = struct.Struct(f"<d{_N}d{_N}d")  # dt, set-points, force limits
_STATE = struct.Struct(f"<Q{_N}d{_N}ddd")  # seq, positions, efforts, sim time, physics wall time
_REPO = Path(__file__).resolve().parents[3]


class RemoteBackend:
    """An ArmBackend whose mechanism runs in a child process (see the module doc)."""

    def __init__(self, kind: str = "auto", seed: int = 0, *, nice: int = PHYSICS_NICE) -> None:
        cmd_r, self._cmd_w = os.pipe()
        self._state_r, state_w = os.pipe()
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (str(_REPO), env.get("PYTHONPATH")) if p)
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "grasper.rtx.emulator.physics_process", "--backend", kind,
             "--seed", str(seed), "--nice", str(nice), "--fds", f"{cmd_r},{state_w}"],
            pass_fds=(cmd_r, state_w), stdin=subprocess.DEVNULL, env=env)
        os.close(cmd_r)
        os.close(state_w)
        self._buf = b""
        self._state: tuple[float, ...] = ()
        self._seq = self._taken = -1
        self._sp = [0.0] * _N
        self._force = [1.0] * _N
        self._owed = 0.0  # simulated time not yet handed to the child (its pipe was full)
        self.kind = ""
        self.gone = False
        try:
            self._await_first()
        except BaseException:
            self.close()
            raise
        self._sp = [self.position(j) for j in JOINTS]
        os.set_blocking(self._cmd_w, False)

    def _await_first(self) -> None:
        """Block until the child has built the mechanism and published its first reading."""
        end = time.monotonic() + START_TIMEOUT_S
        head = b""
        while not head.endswith(b"\n"):
            ready, _, _ = select.select([self._state_r], [], [], max(0.0, end - time.monotonic()))
            chunk = os.read(self._state_r, 1) if ready else b""
            if not chunk:
                raise RuntimeError(f"the physics process did not start (exit code {self._proc.poll()})")
            head += chunk
        self.kind = head.decode().strip()
        while len(self._buf) < _STATE.size:
            ready, _, _ = select.select([self._state_r], [], [], max(0.0, end - time.monotonic()))
            chunk = os.read(self._state_r, _STATE.size) if ready else b""
            if not chunk:
                raise RuntimeError("the physics process published no reading")
            self._buf += chunk
        os.set_blocking(self._state_r, False)
        self._drain()

    # -- ArmBackend -------------------------------------------------------------------------
    def set_setpoint(self, joint: str, value: float) -> None:
        self._sp[JOINTS.index(joint)] = float(value)

    def set_force_limit(self, joint: str, fraction: float) -> None:
        if not 0.0 < fraction <= 1.0:
            raise ValueError(f"force fraction must be in (0, 1], got {fraction}")
        self._force[JOINTS.index(joint)] = fraction

    def step(self, seconds: float) -> None:
        """Hand `seconds` of simulation (with the current set-points) to the child; no wait."""
        if seconds < 0:
            raise ValueError(f"seconds must be >= 0, got {seconds}")
        self._owed += seconds
        try:
            os.write(self._cmd_w, _CMD.pack(self._owed, *self._sp, *self._force))
        except BlockingIOError:  # the child is behind and its pipe is full: send it later
            return
        except OSError:  # the child died: the mechanism stands still (no fresh readings)
            self._lost()
            return
        self._owed = 0.0

    def position(self, joint: str) -> float:
        self._drain()
        return self._state[1 + JOINTS.index(joint)]

    def effort(self, joint: str) -> float:
        self._drain()
        return self._state[1 + _N + JOINTS.index(joint)]

    def time(self) -> float:
        self._drain()
        return self._state[1 + 2 * _N]

    # -- extras -----------------------------------------------------------------------------
    def fresh(self) -> bool:
        """Whether a reading has come from the child since the last call (see the module doc)."""
        self._drain()
        new, self._taken = self._seq != self._taken, self._seq
        return new

    def reading_fd(self) -> int | None:
        """The pipe the readings come on (readable: a step's readings have come); None once
        the child is gone."""
        return None if self.gone or self._state_r < 0 else self._state_r

    def _lost(self) -> None:
        if not self.gone:
            self.gone = True
            logger.error("the physics process is gone (exit code %s); the mechanism stands still",
                         self._proc.poll())

    @property
    def physics_s(self) -> float:
        """Wall time the child has spent simulating."""
        self._drain()
        return self._state[2 + 2 * _N]

    def close(self) -> None:
        """End the child (closing its command pipe) and wait for it."""
        for fd in (self._cmd_w, self._state_r):
            try:
                os.close(fd)
            except OSError:
                pass
        self._cmd_w = self._state_r = -1
        try:
            self._proc.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()

    def _drain(self) -> None:
        if self._state_r >= 0:
            try:
                while chunk := os.read(self._state_r, 65536):
                    self._buf += chunk
            except BlockingIOError:
                pass
            else:  # end of file: the child is gone; no more readings (the pipe is not waited on)
                self._lost()
        n = len(self._buf) // _STATE.size
        if n:
            last = self._buf[(n - 1) * _STATE.size: n * _STATE.size]
            self._buf = self._buf[n * _STATE.size:]
            values = _STATE.unpack(last)
            self._seq, self._state = values[0], values


# -- the child ----------------------------------------------------------------------------
def _serve(kind: str, seed: int, cmd_r: int, state_w: int) -> None:
    from grasper.rtx.emulator.cli import make_backend

    backend = make_backend(kind, seed)
    os.write(state_w, f"{type(backend).__name__}\n".encode())
    force = [0.0] * _N
    physics_s = 0.0
    seq = 0

    def publish() -> None:
        os.write(state_w, _STATE.pack(seq, *(backend.position(j) for j in JOINTS),
                                      *(backend.effort(j) for j in JOINTS), backend.time(), physics_s))

    publish()
    buf = b""
    while True:
        chunk = os.read(cmd_r, 65536)  # blocks until the line sends
        if not chunk:
            return  # the line closed its end
        buf += chunk
        n = len(buf) // _CMD.size
        if not n:
            continue
        records = [_CMD.unpack_from(buf, k * _CMD.size) for k in range(n)]
        buf = buf[n * _CMD.size:]
        dt = sum(r[0] for r in records)
        last = records[-1]
        for i, joint in enumerate(JOINTS):
            backend.set_setpoint(joint, last[1 + i])
            if last[1 + _N + i] != force[i]:
                force[i] = last[1 + _N + i]
                backend.set_force_limit(joint, force[i])
        if dt > MAX_CATCH_UP_S:
            logger.warning("physics fell %.0f ms behind; simulating %.0f ms of it", 1e3 * dt,
                           1e3 * MAX_CATCH_UP_S)
            dt = MAX_CATCH_UP_S
        t0 = time.perf_counter()
        backend.step(dt)
        physics_s += time.perf_counter() - t0
        seq += 1
        publish()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="grasper.rtx.emulator.physics_process")
    p.add_argument("--backend", default="auto")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--nice", type=int, default=PHYSICS_NICE)
    p.add_argument("--fds", required=True, help="CMD_READ,STATE_WRITE")
    args = p.parse_args(argv)
    cmd_r, state_w = (int(v) for v in args.fds.split(","))
    logging.basicConfig(level=logging.WARNING, format="%(asctime)s %(name)s %(message)s")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the line's; this ends with its pipe
    if args.nice:
        os.nice(args.nice)
    try:
        _serve(args.backend, args.seed, cmd_r, state_w)
    except BrokenPipeError:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
