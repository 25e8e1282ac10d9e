"""The emulated RTX controller on a pseudo-terminal, for any client (``grasper emulator``).

:class:`RtxEmulator` opens a pty and serves a :class:`~grasper.rtx.emulator.box.ControllerBox`
on it from one background thread, which does, in order of urgency:

1. read whatever bytes have arrived and answer every frame they complete *at once* (the
   reply is computed from the controller state of the last servo tick and written before
   anything else happens; replies the fault plan delays are queued, never slept on);
2. send queued replies whose time has come, and time out a partial frame;
3. with ``clock="realtime"``, run **one** servo tick (controller + mechanism physics) when
   one is due, then look at the line again, so a reply waits for at most one tick's
   computation; if the thread fell more than ``MAX_LAG_S`` behind (the process was
   stopped), the backlog is dropped rather than run in a burst.  A mechanism in another
   process (:mod:`grasper.rtx.emulator.physics_process`) only gets the tick's set-points
   here; its readings are taken when they come (the thread waits on their pipe too);
4. log the frames it answered (after the replies went out; ``grasper emulator -vv`` hands
   the lines to a process of their own, so even a slow terminal never delays a reply).

With ``priority="high"`` the thread asks the scheduler for precedence over ordinary
processes, so that a busy machine does not delay a reply either: the real-time policy
``SCHED_FIFO`` where permitted (root, CAP_SYS_NICE, an RLIMIT_RTPRIO), else a negative
nice, else nothing (:attr:`RtxEmulator.priority` says which).  ``grasper emulator`` also
runs the physics in another process (:mod:`grasper.rtx.emulator.physics_process`), so the
thread only computes the controller.

``clock="deterministic"`` (the default here, for tests and benches) advances controller
time by ``tick_s`` per frame instead; ``grasper emulator`` runs the realtime clock unless
told ``--deterministic``.  :meth:`RtxEmulator.attach` swaps the backend between trials,
keeping the controller state.  Drive scale: MAX_FORCE and CURRENT_FORCE use 0..100 =
0..peak actuator force; SPEED s = 10 s counts per second.
"""

from __future__ import annotations

import heapq
import logging
import os
import select
import threading
import time
import tty
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Literal

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.rtx.emulator.box import Clock, ControllerBox, EmulatorStats, Served
from grasper.rtx.emulator.controller import Controller
from grasper.rtx.emulator.faults import FaultInjector, FaultPlan
from grasper.rtx.emulator.framing import STRICT_TOLERANCE_S
from grasper.rtx.protocol import FRAME_S

__all__ = ["RtxEmulator", "EmulatorStats", "MAX_LAG_S", "RT_PRIORITY", "raise_thread_priority"]

logger = logging.getLogger(__name__)

IDLE_WAIT_S = 0.05  # select timeout when nothing is due
MAX_LAG_S = 0.25  # realtime: a backlog of servo ticks longer than this is dropped
RT_PRIORITY = 20  # SCHED_FIFO priority of a priority="high" serving thread (1..99)
HIGH_NICE = -10  # its niceness where the real-time policy is not permitted
Priority = Literal["normal", "high"]


def raise_thread_priority(rt_priority: int = RT_PRIORITY, nice: int = HIGH_NICE) -> str:
    """Give the calling thread precedence over ordinary processes, as far as permitted.

    Tries SCHED_FIFO at `rt_priority` (reset on fork, so no child inherits it), then the
    niceness `nice`; returns what it got ("SCHED_FIFO 20", "nice -10" or "normal ...").
    """
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO | os.SCHED_RESET_ON_FORK, os.sched_param(rt_priority))
        return f"SCHED_FIFO {rt_priority}"
    except (AttributeError, OSError):
        pass
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), nice)
        return f"nice {nice}"
    except (AttributeError, OSError):
        return "normal (raising the priority is not permitted)"


class RtxEmulator:
    """The emulated controller on a pty; use as a context manager or start()/stop()."""

    def __init__(
        self,
        backend: ArmBackend,
        *,
        clock: Clock = "deterministic",
        tick_s: float = FRAME_S,
        frame_timeout_s: float = FRAME_S,
        faults: FaultPlan | None = None,
        initial_ip: int = 0,
        strict_timing: bool = False,
        strict_tolerance_s: float = STRICT_TOLERANCE_S,
        priority: Priority = "normal",
    ) -> None:
        if priority not in ("normal", "high"):
            raise ValueError(f"`priority` must be 'normal' or 'high', got {priority!r}")
        self.box = ControllerBox(backend, clock=clock, tick_s=tick_s, frame_timeout_s=frame_timeout_s,
                                 faults=faults, initial_ip=initial_ip, strict_timing=strict_timing,
                                 strict_tolerance_s=strict_tolerance_s)
        self.clock, self.tick_s = clock, tick_s
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._master = self._slave = -1
        self._pending: list[tuple[float, int, bytes]] = []  # (due, seq, bytes): delayed replies
        self._seq = 0
        self._last_due = 0.0
        self.lost_s = 0.0  # realtime: controller time dropped after the thread fell behind
        self.reply_times: deque[tuple[float, float]] | None = None  # (read, written) per reply, if kept
        self._read_at = 0.0  # when the bytes last read were read (monotonic)
        self.port = ""
        self.want_priority: Priority = priority
        self.priority = "normal"  # what the serving thread got (see raise_thread_priority)
        self._started = threading.Event()

    # -- lifecycle ------------------------------------------------------------------------
    def start(self) -> str:
        """Open the pty and start answering; returns the device path clients open."""
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self._master, False)
        self.port = os.ttyname(self._slave)
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="rtx-emulator", daemon=True)
        self._started.clear()
        self._thread.start()
        self._started.wait(timeout=2.0)
        logger.info("RTX emulator on %s (%s clock, tick %.3f s, serving thread: %s)", self.port,
                    self.clock, self.tick_s, self.priority)
        return self.port

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        for fd in (self._master, self._slave):
            if fd >= 0:
                os.close(fd)
        self._master = self._slave = -1

    def __enter__(self) -> RtxEmulator:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- runtime API ----------------------------------------------------------------------
    @property
    def controller(self) -> Controller:
        return self.box.controller

    @property
    def frames(self) -> deque[tuple[int, bytes, bytes]]:
        """The last frames answered: (ip, frame in, reply out)."""
        return self.box.frames

    def keep_reply_times(self, n: int = 100_000) -> deque[tuple[float, float]]:
        """Record, for each reply written (the last `n`), the monotonic clock (system-wide) when
        the bytes that completed its frame were read and when the reply was written."""
        self.reply_times = deque(maxlen=n)
        return self.reply_times

    @contextmanager
    def paused(self) -> Iterator[ControllerBox]:
        """Hold the serving thread (e.g. to inspect or change the controller consistently)."""
        with self._lock:
            yield self.box

    def attach(self, backend: ArmBackend) -> None:
        """Swap the mechanism between trials; the controller state carries over."""
        with self._lock:
            self.box.attach(backend)

    def set_faults(self, plan: FaultPlan | None) -> FaultInjector:
        """Install a fault plan (frame indices count from now); returns its injector."""
        with self._lock:
            return self.box.set_faults(plan)

    @property
    def stats(self) -> EmulatorStats:
        with self._lock:
            return self.box.stats

    # -- the loop -------------------------------------------------------------------------
    def _run(self) -> None:
        if self.want_priority == "high":
            self.priority = raise_thread_priority()
        self._started.set()
        realtime = self.clock == "realtime"
        next_tick = time.monotonic() + self.tick_s
        while not self._stop.is_set():
            readings = self.box.reading_fd()  # a mechanism in another process: its readings' pipe
            watch = [self._master] if readings is None else [self._master, readings]
            now = time.monotonic()
            due = [IDLE_WAIT_S]
            deadline = self.box.deadline()
            if deadline is not None:
                due.append(deadline - now)
            if self._pending:
                due.append(self._pending[0][0] - now)
            if realtime:
                due.append(next_tick - now)
            try:
                ready, _, _ = select.select(watch, [], [], max(0.0, min(due)))
            except (OSError, ValueError):
                break
            served = self._read_and_answer() if self._master in ready else []
            if readings is not None and readings in ready:
                with self._lock:
                    self.box.sense()
            now = time.monotonic()
            with self._lock:
                expired = self.box.expire(now)
            self._send(expired, now)
            self._flush_pending(now)
            if realtime and now >= next_tick:
                next_tick = self._tick(next_tick, now)
            self.box.log(served + expired)

    def _read_and_answer(self) -> list[Served]:
        """Read what has arrived and answer the frames it completes, at once."""
        try:
            chunk = os.read(self._master, 4096)
        except BlockingIOError:
            return []
        except OSError:
            time.sleep(IDLE_WAIT_S)  # no client has the slave open
            return []
        now = self._read_at = time.monotonic()
        with self._lock:
            served = self.box.receive(chunk, now)
        self._send(served, now)
        return served

    def _send(self, served: list[Served], now: float) -> None:
        """Write the replies of `served` in order; a delayed one holds back those after it."""
        for s in served:
            if s.reply is None:
                continue
            due = max(now + s.delay_s, self._last_due)
            if due > now or self._pending:
                self._last_due = due
                self._seq += 1
                heapq.heappush(self._pending, (due, self._seq, s.reply))
            else:
                self._write(s.reply)

    def _flush_pending(self, now: float) -> None:
        while self._pending and self._pending[0][0] <= now:
            self._write(heapq.heappop(self._pending)[2])

    def _write(self, data: bytes) -> None:
        # The reply goes into the transcript *before* it is written: once it is on the pty
        # the client may read it, act on it and look at the transcript (the tests compare it
        # byte for byte) while this thread has not run again yet (a loaded machine), so
        # recording it after the write let the transcript lag behind the line.  What could
        # not be written is taken back out.
        with self._lock:
            self.box.sent(data)
        try:
            n = os.write(self._master, data)
        except OSError as err:
            n, lost = 0, err
        else:
            lost = None
        if n < len(data):
            with self._lock:
                self.box.unsent(len(data) - n)
            logger.warning("reply lost: %s", lost or f"{len(data) - n} of {len(data)} bytes not written")
            if n == 0:
                return
        if self.reply_times is not None:
            self.reply_times.append((self._read_at, time.monotonic()))

    def _tick(self, next_tick: float, now: float) -> float:
        if now - next_tick > MAX_LAG_S:
            behind = now - next_tick
            self.lost_s += behind
            logger.warning("emulator fell %.0f ms behind the wall clock; that time is dropped", 1e3 * behind)
            next_tick = now
        with self._lock:
            self.box.tick()
        return next_tick + self.tick_s
