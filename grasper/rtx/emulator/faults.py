"""Fault injection for the emulator's replies: drop, delay, corrupt, go silent.

Frame indices count the frames the emulator has received since the plan was installed
(0-based); rates draw from a seeded generator so runs are reproducible.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

__all__ = ["FaultPlan", "FaultInjector", "Fault"]


@dataclass(frozen=True, slots=True)
class FaultPlan:
    """What to do to the replies.  Rates are per reply, 0..1; `delay_s` for delayed ones."""

    drop_rate: float = 0.0
    delay_rate: float = 0.0
    corrupt_rate: float = 0.0
    delay_s: float = 0.2
    silent_after: int | None = None
    drop_at: frozenset[int] = field(default_factory=frozenset)
    delay_at: frozenset[int] = field(default_factory=frozenset)
    corrupt_at: frozenset[int] = field(default_factory=frozenset)
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("drop_rate", "delay_rate", "corrupt_rate"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {v}")
        if self.delay_s < 0:
            raise ValueError(f"delay_s must be >= 0, got {self.delay_s}")


@dataclass(frozen=True, slots=True)
class Fault:
    """The fate of one reply: the bytes to send (None: nothing) and a delay before."""

    reply: bytes | None
    delay_s: float = 0.0
    kind: str = "none"


class FaultInjector:
    """Applies a :class:`FaultPlan` to successive replies."""

    def __init__(self, plan: FaultPlan | None = None) -> None:
        self.plan = plan or FaultPlan()
        self._rng = random.Random(self.plan.seed)
        self.index = 0
        self.injected: list[tuple[int, str]] = []

    @property
    def active(self) -> bool:
        """Whether the plan can do anything to a reply at all."""
        p = self.plan
        return bool(p.drop_rate or p.delay_rate or p.corrupt_rate or p.silent_after is not None
                    or p.drop_at or p.delay_at or p.corrupt_at)

    def apply(self, reply: bytes) -> Fault:
        p, i = self.plan, self.index
        self.index += 1
        if p.silent_after is not None and i >= p.silent_after:
            return self._note(i, Fault(None, 0.0, "silent"))
        if i in p.drop_at or self._rng.random() < p.drop_rate:
            return self._note(i, Fault(None, 0.0, "drop"))
        if (i in p.corrupt_at or self._rng.random() < p.corrupt_rate) and reply:
            data = bytearray(reply)
            k = self._rng.randrange(len(data))
            data[k] ^= 1 << self._rng.randrange(8)
            return self._note(i, Fault(bytes(data), 0.0, "corrupt"))
        if i in p.delay_at or self._rng.random() < p.delay_rate:
            return self._note(i, Fault(reply, p.delay_s, "delay"))
        return Fault(reply)

    def _note(self, i: int, f: Fault) -> Fault:
        self.injected.append((i, f.kind))
        return f
