"""GRASPER: a grasp planner that learns uncertainty tolerance from its own failures."""

from __future__ import annotations

__all__ = ["__version__"]
__version__ = "0.1.0"
