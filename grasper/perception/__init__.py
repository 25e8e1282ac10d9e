"""Perception: overhead camera image -> table-frame n-gons (planner side).

Never imports ``grasper.sim`` (design.md, "the wall").  See ``pipeline.perceive``.
"""

from __future__ import annotations

from grasper.perception.errors import PerceptionError
from grasper.perception.facts import ObjectFacts, PerceptionResult, RefusedObject
from grasper.perception.pipeline import (
    HAUSDORFF_LIMIT_MM,
    MAX_PIECE_AREA_MM2,
    MAX_PIECE_EXTENT_MM,
    MIN_PIECE_AREA_MM2,
    SENSING_ERROR_MM,
    perceive,
)

__all__ = [
    "HAUSDORFF_LIMIT_MM",
    "MAX_PIECE_AREA_MM2",
    "MAX_PIECE_EXTENT_MM",
    "MIN_PIECE_AREA_MM2",
    "SENSING_ERROR_MM",
    "ObjectFacts",
    "PerceptionError",
    "PerceptionResult",
    "RefusedObject",
    "perceive",
]
