"""What perception hands the planner: per-object facts and the scene's outcome."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["ObjectFacts", "PerceptionResult"]


@dataclass(frozen=True, slots=True)
class ObjectFacts:
    """One sensed object, approximated by an n-gon (table frame, mm).

    Attributes:
        name: ``o1`` .. ``oN``, in order of distance from the workspace centre.
        vertices_mm: The n-gon, CCW seen from above, as ``((x, y), ...)``, mm.
        contour_mm: (M,2) float64 sensed contour, CCW, mm (the polygon's source).
        hausdorff_mm: Symmetric Hausdorff distance between n-gon and contour, mm.
        n: Number of vertices, ``len(vertices_mm)``.
    """

    name: str
    vertices_mm: tuple[tuple[float, float], ...]
    contour_mm: npt.NDArray[np.float64]
    hausdorff_mm: float
    n: int

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("name must be non-empty")
        if self.n < 3 or len(self.vertices_mm) != self.n:
            raise ValueError(f"need n >= 3 vertices, got n={self.n}, {len(self.vertices_mm)} vertices")
        if self.contour_mm.ndim != 2 or self.contour_mm.shape[1] != 2:
            raise ValueError(f"contour_mm must be (M, 2), got {self.contour_mm.shape}")
        if not (math.isfinite(self.hausdorff_mm) and self.hausdorff_mm >= 0.0):
            raise ValueError(f"hausdorff_mm must be finite and >= 0, got {self.hausdorff_mm!r}")

    @property
    def area_mm2(self) -> float:
        """Area enclosed by the sensed contour, mm^2."""
        x, y = self.contour_mm[:, 0], self.contour_mm[:, 1]
        return abs(0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))


@dataclass(frozen=True, slots=True)
class PerceptionResult:
    """Everything seen in one picture.

    Every blob big enough to be a piece is an object (the planner needs neighbours as
    obstacles even when they cannot be grasped); the outcome fields say which of them
    are not single, wholly visible pieces.

    Attributes:
        objects: Sensed objects, ``o1`` (nearest the workspace centre: the target) first.
        merged: Names of objects that are pieces touching each other (one blob whose
            area or extent is larger than any single piece's).
        at_edge: Names of objects touching the image border (partly out of view).
        specks: Number of blobs dropped as smaller than any piece.
    """

    objects: tuple[ObjectFacts, ...]
    merged: tuple[str, ...] = ()
    at_edge: tuple[str, ...] = ()
    specks: int = 0

    def __post_init__(self) -> None:
        names = {o.name for o in self.objects}
        if len(names) != len(self.objects):
            raise ValueError("object names must be unique")
        for field in ("merged", "at_edge"):
            unknown = set(getattr(self, field)) - names
            if unknown:
                raise ValueError(f"{field} names unknown objects: {sorted(unknown)}")

    @property
    def empty(self) -> bool:
        """True when no piece is in view."""
        return not self.objects

    @property
    def target(self) -> str | None:
        """The target's name (``o1``), or None when the workspace is empty."""
        return self.objects[0].name if self.objects else None

    @property
    def outcome(self) -> str:
        """``"empty"``, ``"target_merged"``, ``"target_at_edge"`` or ``"ok"``."""
        if self.empty:
            return "empty"
        if self.objects[0].name in self.merged:
            return "target_merged"
        if self.objects[0].name in self.at_edge:
            return "target_at_edge"
        return "ok"
