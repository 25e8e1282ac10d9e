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
    "LineLostError",
    "ProtocolError",
    "SimError",
    "TheoryError",
    "PlanningError",
    "GeometryError",
    "LearnedSaveError",
    "RunAbortedError",
]


class GrasperError(Exception):
    """Root of every GRASPER-specific error.

    ``ends_run`` says whether the error makes further trials meaningless (the serial line
    is gone, the knowledge base cannot be written): the trial loop records any other error
    as the trial's own and goes on, but stops the run on one of these.
    """

    ends_run: bool = False


class PerceptionError(GrasperError):
    """A malformed image or calibration reached perception."""


class ArmError(GrasperError):
    """The arm (real or emulated) could not do what was asked."""


class SerialTimeoutError(ArmError):
    """No (complete) reply arrived on the serial line in time."""

    ends_run = True


class LineLostError(ArmError):
    """The serial port itself failed (unplugged, closed, an I/O error): no more trials."""

    ends_run = True


class ProtocolError(ArmError):
    """A reply broke the RTX protocol (bad frame, unexpected byte, error code)."""

    ends_run = True


class SimError(GrasperError):
    """The simulator was misconfigured or became unstable."""


class TheoryError(GrasperError):
    """The knowledge base raised an error (bad facts, bad learned file, bad request)."""


class LearnedSaveError(TheoryError):
    """What a refinement learned could not be written to the learned file (ends the run)."""

    ends_run = True


class PlanningError(GrasperError):
    """No plan exists for the request; the message gives the reason."""


class GeometryError(PlanningError):
    """The planner's geometry (``grasper/geometry.py``) was given input it cannot compute on
    (an invalid polygon, a non-finite number): no plan can be made, and the message says why.
    Prolog's planning turns it into a refusal with that reason (``prolog/bridge.pl``)."""


class RunAbortedError(GrasperError):
    """A run stopped early on an error that ends runs; ``result`` holds what it did."""

    def __init__(self, message: str, result: object = None) -> None:
        super().__init__(message)
        self.result = result
