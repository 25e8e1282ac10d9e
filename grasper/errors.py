"""GRASPER's exception hierarchy: everything is rooted at :class:`GrasperError`.

Expected outcomes (no grasp, a slipped piece) are result objects, not exceptions;
these classes are for failures a caller must handle or report.
"""

from __future__ import annotations

__all__ = [
    "GrasperError",
    "PerceptionError",
    "ArmError",
    "SerialTimeoutError",
    "ProtocolError",
    "SimError",
    "TheoryError",
    "PlanningError",
]


class GrasperError(Exception):
    """Root of every GRASPER-specific error."""


class PerceptionError(GrasperError):
    """A malformed image or calibration reached perception."""


class ArmError(GrasperError):
    """The arm (real or emulated) could not do what was asked."""


class SerialTimeoutError(ArmError):
    """No (complete) reply arrived on the serial line in time."""


class ProtocolError(ArmError):
    """A reply broke the RTX protocol (bad frame, unexpected byte, error code)."""


class SimError(GrasperError):
    """The simulator was misconfigured or became unstable."""


class TheoryError(GrasperError):
    """The knowledge base raised an error (bad facts, bad learned file, bad request)."""


class PlanningError(GrasperError):
    """No plan exists for the request; the message gives the reason."""
