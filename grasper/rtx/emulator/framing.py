"""The emulator's frame assembler: bytes in, complete frames or frame errors out.

A frame starts with the first byte after the previous frame; its length comes from the
opcode (:func:`grasper.rtx.protocol.command_length`).  If a 3-byte frame is incomplete
``timeout_s`` after its first byte, the IP answers FRAME_TIMEOUT (0x0B).  If more bytes
arrive in the same burst as a complete frame (i.e. before the IP could answer it), the IP
answers FRAME_OVERRUN (0x0C) once and discards the burst.
"""

from __future__ import annotations

from dataclasses import dataclass

from grasper.rtx.protocol import FRAME_S, Code, command_length

__all__ = ["FrameAssembler", "FrameEvent"]


@dataclass(frozen=True, slots=True)
class FrameEvent:
    """A complete frame (`frame`) or a frame error (`error`)."""

    frame: bytes = b""
    error: Code | None = None


class FrameAssembler:
    def __init__(self, timeout_s: float = FRAME_S) -> None:
        self.timeout_s = timeout_s
        self._buf = bytearray()
        self._started = 0.0

    def deadline(self) -> float | None:
        """Wall time at which the pending partial frame times out, if any."""
        return self._started + self.timeout_s if self._buf else None

    def feed(self, chunk: bytes, now: float) -> list[FrameEvent]:
        events: list[FrameEvent] = []
        for i, byte in enumerate(chunk):
            if not self._buf:
                self._started = now
            self._buf.append(byte)
            if len(self._buf) == command_length(self._buf[0]):
                frame = bytes(self._buf)
                self._buf.clear()
                if i + 1 < len(chunk):
                    events.append(FrameEvent(error=Code.FRAME_OVERRUN))
                    return events
                events.append(FrameEvent(frame=frame))
        return events

    def poll(self, now: float) -> list[FrameEvent]:
        deadline = self.deadline()
        if deadline is not None and now >= deadline:
            self._buf.clear()
            return [FrameEvent(error=Code.FRAME_TIMEOUT)]
        return []
