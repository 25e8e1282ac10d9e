"""Exceptions of the RTX arm package.

``grasper/errors.py`` (owned elsewhere) roots the project's errors at ``GrasperError`` with
``ArmError``, ``SerialTimeoutError`` and ``ProtocolError``.  When it is importable those
classes are re-exported here; otherwise local stand-ins with the same names and hierarchy
are defined, so ``except grasper.rtx.errors.ArmError`` works either way.
"""

from __future__ import annotations

__all__ = [
    "GrasperError",
    "ArmError",
    "SerialTimeoutError",
    "LineLostError",
    "ProtocolError",
    "JointLimitError",
    "ReachError",
    "MotionBlockedError",
    "HomingError",
]

try:  # pragma: no cover - depends on what the other helpers have landed
    from grasper.errors import (
        ArmError,
        GrasperError,
        LineLostError,
        ProtocolError,
        SerialTimeoutError,
    )
except ImportError:  # pragma: no cover

    class GrasperError(Exception):  # type: ignore[no-redef]
        """Root of GRASPER's errors (local stand-in for grasper.errors.GrasperError)."""

    class ArmError(GrasperError):  # type: ignore[no-redef]
        """The arm or its controller misbehaved or refused a request."""

    class SerialTimeoutError(ArmError):  # type: ignore[no-redef]
        """The controller did not answer within the timeout, even after resyncing."""

    class LineLostError(ArmError):  # type: ignore[no-redef]
        """The serial port itself failed."""

        ends_run = True

    class ProtocolError(ArmError):  # type: ignore[no-redef]
        """The controller's reply was malformed or unexpected, even after resyncing."""


class JointLimitError(ArmError, ValueError):
    """A joint target lies outside the joint limits; nothing was sent to the arm."""


class ReachError(ArmError, ValueError):
    """A table-frame target is outside the workspace or has no in-limits joint solution."""


class MotionBlockedError(ArmError):
    """A plain move stalled (error limit or axis reset) before reaching its target."""


class HomingError(ArmError):
    """An axis did not reach its end stop during homing."""
