"""An in-process serial line whose far end is the emulated controller (simulated trials).

:class:`InProcessLine` is a serial port (the part of ``serial.Serial`` the host's link
uses: ``write``, ``read``, ``in_waiting``, ``close``) wired straight to a
:class:`~grasper.rtx.emulator.box.ControllerBox` with the deterministic clock: every byte
the host writes goes through the same command decoder, the same two IPs and the same
fault injection as on the pseudo-terminal of ``grasper emulator --deterministic``, and the
replies come back in the same order, so a seeded trial puts exactly the same bytes on
both lines (``tests/rtx/test_in_process.py``).  What it saves is the pty: two system
calls and two thread hand-overs per round trip.

Time on the line is the controller's: a frame costs one 8 ms tick, and a read that finds
nothing waits up to the port's ``timeout_s`` (pyserial's read timeout): a partial frame
then times out (FRAME_TIMEOUT), a reply the fault plan delays by less than that arrives
within the read, and one delayed longer arrives just after the read that gave up on it
(with the replies queued behind it: the line is first in, first out), where the host's
resync drains it, as on a real line.
"""

from __future__ import annotations

from collections import deque

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.rtx.emulator.box import ControllerBox, EmulatorStats, Served
from grasper.rtx.emulator.controller import Controller
from grasper.rtx.emulator.faults import FaultInjector, FaultPlan

__all__ = ["InProcessLine"]

READ_TIMEOUT_S = 0.1  # the port's read timeout (LinkConfig.reply_timeout_s)


class InProcessLine:
    """A serial port with the emulated controller at its other end, in this process."""

    def __init__(self, backend: ArmBackend, *, faults: FaultPlan | None = None, initial_ip: int = 0,
                 timeout_s: float = READ_TIMEOUT_S) -> None:
        if timeout_s <= 0:
            raise ValueError(f"`timeout_s` must be > 0, got {timeout_s}")
        self.box = ControllerBox(backend, clock="deterministic", faults=faults, initial_ip=initial_ip)
        self.timeout_s = timeout_s
        self._rx = bytearray()  # bytes the host can read
        self._late: deque[tuple[float, bytes]] = deque()  # (line time due, bytes): delayed replies
        self._waited_s = 0.0  # line time spent in reads that found nothing
        self._overdue = bytearray()  # late replies, readable once the current read is over
        self.closed = False

    # -- the serial port --------------------------------------------------------------------
    @property
    def in_waiting(self) -> int:
        return len(self._rx)

    def write(self, data: bytes) -> int:
        if self.closed:
            raise OSError("write to a closed in-process line")
        served = self.box.receive(data, self._now())
        self._deliver(served)
        self.box.log(served)
        return len(data)

    def read(self, size: int = 1) -> bytes:
        if not self._rx:
            self._wait()
        out = bytes(self._rx[:size])
        del self._rx[:size]
        if self._overdue:  # late replies land after the read that gave up on them
            self._rx += self._overdue
            self._overdue.clear()
        return out

    def close(self) -> None:
        self.closed = True

    def __enter__(self) -> InProcessLine:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- the emulator's runtime API ---------------------------------------------------------
    @property
    def controller(self) -> Controller:
        return self.box.controller

    @property
    def frames(self) -> deque[tuple[int, bytes, bytes]]:
        return self.box.frames

    def attach(self, backend: ArmBackend) -> None:
        """Swap the mechanism between trials; the controller state carries over."""
        self.box.attach(backend)

    def set_faults(self, plan: FaultPlan | None) -> FaultInjector:
        return self.box.set_faults(plan)

    @property
    def stats(self) -> EmulatorStats:
        return self.box.stats

    # -- time on the line -------------------------------------------------------------------
    def _now(self) -> float:
        return self.box.controller.time_s + self._waited_s

    def _deliver(self, served: list[Served]) -> None:
        now = self._now()
        for s in served:
            if s.reply is None:
                continue
            if s.delay_s > 0 or self._late:  # late, or queued behind a late one (the line is FIFO)
                due = max(now + s.delay_s, self._late[-1][0] if self._late else now)
                self._late.append((due, s.reply))
            else:
                self._rx += s.reply
                self.box.sent(s.reply)

    def _wait(self) -> None:
        """A read found nothing: up to the read timeout passes on the line, until bytes arrive."""
        t0 = self._now()
        t1 = t0 + self.timeout_s
        deadline = self.box.deadline()
        if deadline is not None and deadline <= t1:  # the partial frame times out meanwhile
            self._waited_s += max(0.0, deadline - t0)
            expired = self.box.expire(max(deadline, self._now()))
            self._deliver(expired)
            self.box.log(expired)
            if self._rx:
                return
        arrived = None
        while self._late and self._late[0][0] <= t1:  # due within the read: it returns them
            arrived, reply = self._late.popleft()
            self._rx += reply
            self.box.sent(reply)
        if arrived is not None:
            self._waited_s += max(arrived, t0) - t0
            return
        self._waited_s += self.timeout_s
        while self._late:  # later still: they arrive just after this read gave up
            reply = self._late.popleft()[1]
            self._overdue += reply
            self.box.sent(reply)
