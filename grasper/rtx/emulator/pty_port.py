"""``grasper emulator``: the RTX controller on a pseudo-terminal, driving an ArmBackend.

:class:`RtxEmulator` opens a pty, answers the RTX protocol byte for byte
(:mod:`grasper.rtx.emulator.controller`) in a background thread, and advances the mechanism:

* ``clock="deterministic"`` (default): every frame received advances controller time by
  ``tick_s`` (one 8 ms frame) before it is answered, so the same command stream gives the
  same trial, however fast the client sends;
* ``clock="realtime"``: the servos run in ``tick_s`` steps paced by the wall clock, so a
  client that sleeps sees motions take their physical time.

Replies go out as soon as the frame is complete (well within the ~10 ms after which
Shearer/Wilson-style clients read).  :meth:`RtxEmulator.attach` swaps the backend between
trials, keeping the controller state.  Drive scale: MAX_FORCE and CURRENT_FORCE use
0..100 = 0..peak actuator force; MAX_FORCE m is ``set_force_limit(m / 100)`` and
CURRENT_FORCE = round(100 * effort), capped at MAX_FORCE, so free motion reads < 10 and a
stall against MAX_FORCE 60 reads about 60.  SPEED s = 10 s counts per second.
"""

from __future__ import annotations

import logging
import os
import select
import threading
import time
import tty
from collections import deque
from dataclasses import dataclass
from typing import Literal

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.rtx.emulator.controller import Controller
from grasper.rtx.emulator.faults import FaultInjector, FaultPlan
from grasper.rtx.emulator.framing import FrameAssembler, FrameEvent
from grasper.rtx.protocol import FRAME_S

__all__ = ["RtxEmulator", "EmulatorStats"]

logger = logging.getLogger(__name__)

Clock = Literal["deterministic", "realtime"]
IDLE_WAIT_S = 0.05  # select timeout when nothing is due
MAX_CATCHUP_TICKS = 5  # realtime: at most this many ticks per loop (keeps replies prompt)
LOG_FRAMES = 20000  # frames kept in RtxEmulator.frames for inspection


@dataclass(frozen=True, slots=True)
class EmulatorStats:
    frames: int
    bytes_in: int
    bytes_out: int
    sim_time_s: float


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
    ) -> None:
        if clock not in ("deterministic", "realtime"):
            raise ValueError(f"clock must be 'deterministic' or 'realtime', got {clock!r}")
        if tick_s <= 0:
            raise ValueError(f"tick_s must be > 0, got {tick_s}")
        self.controller = Controller(backend, initial_ip)
        self.clock, self.tick_s = clock, tick_s
        self._assembler = FrameAssembler(frame_timeout_s)
        self._faults = FaultInjector(faults)
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._master = self._slave = -1
        self.port = ""
        self.frames: deque[tuple[int, bytes, bytes]] = deque(maxlen=LOG_FRAMES)  # (ip, in, out)
        self._n_frames = self._bytes_in = self._bytes_out = 0

    # -- lifecycle ------------------------------------------------------------------------
    def start(self) -> str:
        """Open the pty and start answering; returns the device path clients open."""
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self._master, False)
        self.port = os.ttyname(self._slave)
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="rtx-emulator", daemon=True)
        self._thread.start()
        logger.info("RTX emulator on %s (%s clock, tick %.3f s)", self.port, self.clock, self.tick_s)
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
    def attach(self, backend: ArmBackend) -> None:
        """Swap the mechanism between trials; the controller state carries over."""
        with self._lock:
            self.controller.attach(backend)

    def set_faults(self, plan: FaultPlan | None) -> FaultInjector:
        """Install a fault plan (frame indices count from now); returns its injector."""
        with self._lock:
            self._faults = FaultInjector(plan)
            return self._faults

    @property
    def stats(self) -> EmulatorStats:
        with self._lock:
            return EmulatorStats(self._n_frames, self._bytes_in, self._bytes_out,
                                 self.controller.time_s)

    # -- the loop -------------------------------------------------------------------------
    def _run(self) -> None:
        next_tick = time.monotonic() + self.tick_s
        while not self._stop.is_set():
            now = time.monotonic()
            wait = IDLE_WAIT_S
            deadline = self._assembler.deadline()
            if deadline is not None:
                wait = min(wait, deadline - now)
            if self.clock == "realtime":
                wait = min(wait, next_tick - now)
            try:
                ready, _, _ = select.select([self._master], [], [], max(0.0, wait))
            except (OSError, ValueError):
                break
            now = time.monotonic()
            events: list[FrameEvent] = []
            if ready:
                try:
                    chunk = os.read(self._master, 4096)
                except BlockingIOError:
                    chunk = b""
                except OSError:
                    time.sleep(IDLE_WAIT_S)  # no client has the slave open
                    chunk = b""
                with self._lock:
                    self._bytes_in += len(chunk)
                events = self._assembler.feed(chunk, now)
            events += self._assembler.poll(now)
            for ev in events:
                self._serve(ev)
            if self.clock == "realtime":
                next_tick = self._realtime_ticks(next_tick)

    def _realtime_ticks(self, next_tick: float) -> float:
        now, n = time.monotonic(), 0
        with self._lock:
            while now >= next_tick and n < MAX_CATCHUP_TICKS:
                self.controller.advance(self.tick_s)
                next_tick += self.tick_s
                n += 1
        return max(next_tick, now - self.tick_s) if n == MAX_CATCHUP_TICKS else next_tick

    def _serve(self, ev: FrameEvent) -> None:
        with self._lock:
            c = self.controller
            if self.clock == "deterministic":
                c.advance(self.tick_s)
            ip = c.selected
            try:
                reply = c.frame_error(ev.error) if ev.error is not None else c.handle(ev.frame)
            except Exception:  # a bug must not kill the port; answer "illegal command"
                logger.exception("emulator failed on frame %s", ev.frame.hex())
                reply = b"\x09"
            self._n_frames += 1
            fault = self._faults.apply(reply)
            self.frames.append((ip, ev.frame, fault.reply or b""))
        logger.debug("IP%d <- %s -> %s%s", ip, ev.frame.hex() or f"[{ev.error}]",
                     (fault.reply or b"").hex(), "" if fault.kind == "none" else f" ({fault.kind})")
        if fault.delay_s:
            time.sleep(fault.delay_s)
        if fault.reply:
            try:
                os.write(self._master, fault.reply)
                with self._lock:
                    self._bytes_out += len(fault.reply)
            except OSError as err:
                logger.warning("reply lost: %s", err)
