"""The controller box at the far end of a line: bytes in, the IPs' replies out, and a clock.

:class:`ControllerBox` is what both lines carry bytes to and from (the pseudo-terminal of
:mod:`grasper.rtx.emulator.pty_port` and the in-process line of
:mod:`grasper.rtx.emulator.in_process`), so both give the same replies to the same bytes.
It chains the IP's command decoder (:class:`~grasper.rtx.emulator.framing.FrameStream`),
the two IPs (:class:`~grasper.rtx.emulator.controller.Controller`) and fault injection
(:class:`~grasper.rtx.emulator.faults.FaultInjector`), and keeps the controller's clock:

* ``clock="deterministic"``: each complete frame advances controller time by ``tick_s``
  (one 8 ms frame) before it is answered, so the same bytes give the same trial however
  fast they come (the host counts time in commands, ``LinkConfig(clock="commands")``);
* ``clock="realtime"``: the line calls :meth:`ControllerBox.tick` every ``tick_s`` of wall
  time and frames are answered at once, from the state of the last tick.

The box does no I/O and no per-frame logging: a line sends the replies first and then
calls :meth:`ControllerBox.log` (so a log never delays a reply).
"""

from __future__ import annotations

import logging
from collections import deque
from dataclasses import dataclass
from typing import Literal

from grasper.rtx.emulator.arm_backend import ArmBackend
from grasper.rtx.emulator.controller import Controller
from grasper.rtx.emulator.faults import FaultInjector, FaultPlan
from grasper.rtx.emulator.framing import STRICT_TOLERANCE_S, FrameEvent, FrameStream
from grasper.rtx.protocol import FRAME_S, Code

__all__ = ["ControllerBox", "EmulatorStats", "Served", "Clock", "LOG_FRAMES", "TRANSCRIPT_BYTES"]

logger = logging.getLogger("grasper.rtx.emulator.frames")

Clock = Literal["deterministic", "realtime"]
LOG_FRAMES = 20000  # frames kept in ControllerBox.frames for inspection
TRANSCRIPT_BYTES = 1 << 22  # bytes kept of each direction (the oldest half goes when full)


@dataclass(frozen=True, slots=True)
class EmulatorStats:
    """Counters of a box: frames answered, bytes, controller time, the physics' wall time."""

    frames: int
    bytes_in: int
    bytes_out: int
    sim_time_s: float
    physics_s: float = 0.0
    overruns: int = 0


@dataclass(frozen=True, slots=True)
class Served:
    """One frame (or frame error) answered: what to send, after how long, and why."""

    ip: int
    frame: bytes
    error: Code | None
    reply: bytes | None  # None: nothing is sent (a dropped reply, a silent controller)
    delay_s: float = 0.0
    fault: str = "none"


class ControllerBox:
    """The emulated controller behind a line; see the module doc."""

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
    ) -> None:
        if clock not in ("deterministic", "realtime"):
            raise ValueError(f"`clock` must be 'deterministic' or 'realtime', got {clock!r}")
        if tick_s <= 0:
            raise ValueError(f"`tick_s` must be > 0, got {tick_s}")
        if strict_timing and clock == "deterministic":
            raise ValueError("`strict_timing` needs the realtime clock: the deterministic clock "
                             "gives every frame its own 8 ms")
        self.controller = Controller(backend, initial_ip)
        self.clock, self.tick_s = clock, tick_s
        self.stream = FrameStream(frame_timeout_s, strict=strict_timing, spacing_s=FRAME_S,
                                  tolerance_s=strict_tolerance_s)
        self.faults = FaultInjector(faults)
        self.frames: deque[tuple[int, bytes, bytes]] = deque(maxlen=LOG_FRAMES)  # (ip, in, out)
        self.rx = bytearray()  # the bytes received, in order (the last TRANSCRIPT_BYTES)
        self.tx = bytearray()  # the bytes sent, in order (the last TRANSCRIPT_BYTES)
        self.n_frames = self.bytes_in = self.bytes_out = 0

    # -- bytes in, replies out --------------------------------------------------------------
    def receive(self, chunk: bytes, now: float) -> list[Served]:
        """Bytes that arrived at `now` (the line's clock): the frames they complete, answered."""
        self.bytes_in += len(chunk)
        self.rx += chunk
        if len(self.rx) > TRANSCRIPT_BYTES:
            del self.rx[: TRANSCRIPT_BYTES // 2]
        return [self._serve(ev) for ev in self.stream.feed(chunk, now)]

    def expire(self, now: float) -> list[Served]:
        """A partial frame whose time is up at `now`: its FRAME_TIMEOUT."""
        return [self._serve(ev) for ev in self.stream.poll(now)]

    def deadline(self) -> float | None:
        """When the pending partial frame times out (the line's clock), if there is one."""
        return self.stream.deadline()

    def tick(self) -> None:
        """Realtime clock: one servo tick of ``tick_s``."""
        self.controller.advance(self.tick_s)

    def reading_fd(self) -> int | None:
        """A mechanism in another process: the fd its readings come on (the line waits on it
        and then calls :meth:`sense`); None for a local mechanism."""
        return self.controller.mech.reading_fd()

    def sense(self) -> None:
        """The servos take the mechanism's new readings (see :meth:`Controller.sense`)."""
        self.controller.sense()

    def sent(self, data: bytes) -> None:
        """The line has put `data` on the wire (counted, and kept in the transcript)."""
        self.bytes_out += len(data)
        self.tx += data
        if len(self.tx) > TRANSCRIPT_BYTES:
            del self.tx[: TRANSCRIPT_BYTES // 2]

    def unsent(self, n: int) -> None:
        """The last `n` bytes passed to :meth:`sent` did not reach the wire after all."""
        n = min(n, self.bytes_out)
        self.bytes_out -= n
        del self.tx[len(self.tx) - min(n, len(self.tx)):]

    def _serve(self, ev: FrameEvent) -> Served:
        c = self.controller
        if self.clock == "deterministic":
            c.advance(self.tick_s)
        ip = c.selected
        try:
            reply = c.frame_error(ev.error) if ev.error is not None else c.handle(ev.frame)
        except Exception:  # a bug must not kill the port; answer "illegal command"
            logger.exception("emulator failed on frame %s", ev.frame.hex())
            reply = bytes([Code.CMD_OOR])
        self.n_frames += 1
        if self.faults.active:
            f = self.faults.apply(reply)
            served = Served(ip, ev.frame, ev.error, f.reply, f.delay_s, f.kind)
        else:
            self.faults.index += 1
            served = Served(ip, ev.frame, ev.error, reply)
        self.frames.append((ip, ev.frame, served.reply or b""))
        return served

    # -- runtime API ------------------------------------------------------------------------
    def attach(self, backend: ArmBackend) -> None:
        """Swap the mechanism between trials; the controller state carries over."""
        self.controller.attach(backend)

    def set_faults(self, plan: FaultPlan | None) -> FaultInjector:
        """Install a fault plan (frame indices count from now); returns its injector."""
        self.faults = FaultInjector(plan)
        return self.faults

    @property
    def stats(self) -> EmulatorStats:
        c = self.controller
        return EmulatorStats(self.n_frames, self.bytes_in, self.bytes_out, c.time_s,
                             c.mech.physics_s, self.stream.overruns)

    @staticmethod
    def log(served: list[Served]) -> None:
        """Debug lines for answered frames (call after the replies went out)."""
        if not logger.isEnabledFor(logging.DEBUG):
            return
        for s in served:
            logger.debug("IP%d <- %s -> %s%s", s.ip, s.frame.hex() or f"[{s.error!r}]",
                         (s.reply or b"").hex(), "" if s.fault == "none" else f" ({s.fault})")
