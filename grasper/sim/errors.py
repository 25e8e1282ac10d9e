"""Errors raised by the simulated workcell.

``grasper/errors.py`` (owned by another module) roots every GRASPER error at
``GrasperError`` with ``SimError`` below it.  If that module is not there yet, a local
``SimError`` stands in so that ``grasper.sim`` imports on its own.
"""

from __future__ import annotations

__all__ = ["SimError", "PieceRejectedError"]

try:  # the project-wide hierarchy, when present
    from grasper.errors import SimError
except ImportError:  # pragma: no cover - only before grasper/errors.py exists

    class SimError(Exception):  # type: ignore[no-redef]
        """Stand-in for ``grasper.errors.SimError``."""


class PieceRejectedError(SimError, ValueError):
    """A piece cannot be used: it does not fit the gripper, or its outline is unusable.

    The message always names the piece.
    """
