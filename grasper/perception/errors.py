"""The error perception raises for an image it cannot read.

``grasper/errors.py`` (owned by another module) roots every GRASPER error at
``GrasperError`` with ``PerceptionError`` below it.  If that module is not there yet, a
local stand-in subclassing ``Exception`` keeps ``grasper.perception`` importable on its
own; both spellings are the same class once ``grasper/errors.py`` exists.
"""

from __future__ import annotations

__all__ = ["PerceptionError"]

try:  # the project-wide hierarchy, when present
    from grasper.errors import PerceptionError
except ImportError:  # pragma: no cover - only before grasper/errors.py exists

    class PerceptionError(Exception):  # type: ignore[no-redef]
        """Stand-in for ``grasper.errors.PerceptionError``: the image cannot be read."""
