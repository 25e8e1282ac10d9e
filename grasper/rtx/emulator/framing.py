"""The IP's command decoder: a byte stream in, complete frames or frame errors out.

Bytes are a stream: a frame starts with the first byte after the previous frame and its
length comes from its opcode (:func:`grasper.rtx.protocol.command_length`), however the
bytes were split into reads, so two frames that arrive in one read are two commands.

* **Frame timeout** (0x0B): a 3-byte frame still incomplete ``timeout_s`` after its first
  byte arrived is discarded and answered FRAME_TIMEOUT.
* **Frame overrun** (0x0C), strict timing only: the RTX wants a new command to start no
  sooner than 8 ms after the previous one started (rtx-protocol.md section 1, "8 ms
  rule").  We take that window to be the IP's frame: a byte that arrives while the frame
  of an already complete command is still open (``spacing_s - tolerance_s`` after that
  command's first byte) is "too many bytes in command".  The IP answers FRAME_OVERRUN
  once and discards every byte that arrives until the window closes.  [Our assumption:
  the sources give the rule and the error code, not what the IP does on breaking it.]

Arrival times are the caller's clock (the pty reader's wall clock, or the in-process
line's deterministic one).
"""

from __future__ import annotations

from dataclasses import dataclass

from grasper.rtx.protocol import FRAME_S, Code, command_length

__all__ = ["FrameStream", "FrameEvent", "STRICT_TOLERANCE_S"]

STRICT_TOLERANCE_S = 0.001  # s: a command may start this much early (arrival-time jitter)


@dataclass(frozen=True, slots=True)
class FrameEvent:
    """A complete frame (`frame`) or a frame error (`error`); `t` is its first byte's arrival."""

    frame: bytes = b""
    error: Code | None = None
    t: float = 0.0


class FrameStream:
    """Frames out of a byte stream, with the frame timeout and (optionally) strict spacing."""

    def __init__(self, timeout_s: float = FRAME_S, *, strict: bool = False,
                 spacing_s: float = FRAME_S, tolerance_s: float = STRICT_TOLERANCE_S) -> None:
        if timeout_s <= 0 or spacing_s < 0 or tolerance_s < 0:
            raise ValueError(f"invalid frame timing: timeout {timeout_s}, spacing {spacing_s}, "
                             f"tolerance {tolerance_s}")
        self.timeout_s = timeout_s
        self.strict = strict
        self.min_gap_s = max(0.0, spacing_s - tolerance_s)
        self._buf = bytearray()
        self._need = 0
        self._started = 0.0
        self._window_end = -1.0  # strict: the frame of the last command is open until then
        self._discarding = False
        self.overruns = 0
        self.discarded = 0

    def deadline(self) -> float | None:
        """Arrival-clock time at which the pending partial frame times out, if any."""
        return self._started + self.timeout_s if self._buf else None

    def feed(self, chunk: bytes, now: float) -> list[FrameEvent]:
        """All bytes of `chunk` arrived at `now`: the frames (and errors) they complete."""
        events: list[FrameEvent] = []
        buf = self._buf
        for byte in chunk:
            if not buf:
                if self.strict and now < self._window_end:
                    if not self._discarding:
                        self._discarding = True
                        self.overruns += 1
                        events.append(FrameEvent(error=Code.FRAME_OVERRUN, t=now))
                    self.discarded += 1
                    continue
                self._discarding = False
                self._started = now
                self._need = command_length(byte)
            buf.append(byte)
            if len(buf) == self._need:
                events.append(FrameEvent(frame=bytes(buf), t=self._started))
                buf.clear()
                self._window_end = self._started + self.min_gap_s
        return events

    def poll(self, now: float) -> list[FrameEvent]:
        """The frame timeout, if the partial frame's time is up at `now`."""
        if self._buf and now >= self._started + self.timeout_s:
            self._buf.clear()
            return [FrameEvent(error=Code.FRAME_TIMEOUT, t=self._started)]
        return []
