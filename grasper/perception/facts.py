"""What perception hands the planner: per-object facts and the scene's outcome."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from grasper.perception.geometry import signed_area

__all__ = ["ObjectFacts", "RefusedObject", "PerceptionResult"]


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
        return abs(signed_area(self.contour_mm))


def _rank(name: str) -> float:
    """The number K of a name ``oK`` (the pipeline's order), else infinity."""
    return float(name[1:]) if name[:1] == "o" and name[1:].isdigit() else math.inf


@dataclass(frozen=True, slots=True)
class RefusedObject:
    """A blob perception saw but could not approximate by a valid simple n-gon.

    Attributes:
        name: ``oK``, numbered with the objects (by distance from the workspace centre).
        reason: Why no valid n-gon within the limit could be made (for people).
        contour_mm: (M,2) float64 the sensed contour, table frame, mm.
    """

    name: str
    reason: str
    contour_mm: npt.NDArray[np.float64]

    def __post_init__(self) -> None:
        if not self.name or not self.reason:
            raise ValueError("a refused object needs a name and a reason")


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
        refused: Blobs big enough to be pieces that no valid simple n-gon could
            approximate (:mod:`grasper.perception.polygon`), with the reason.  They are
            not among ``objects``, but named in the same sequence: a refused ``o1`` is
            the target, refused, and a refused neighbour is an obstacle the planner
            cannot see, so either way the scene is refused (``outcome``).
    """

    objects: tuple[ObjectFacts, ...]
    merged: tuple[str, ...] = ()
    at_edge: tuple[str, ...] = ()
    specks: int = 0
    refused: tuple[RefusedObject, ...] = ()

    def __post_init__(self) -> None:
        names = {o.name for o in self.objects} | {r.name for r in self.refused}
        if len(names) != len(self.objects) + len(self.refused):
            raise ValueError("object names must be unique")
        for field in ("merged", "at_edge"):
            unknown = set(getattr(self, field)) - names
            if unknown:
                raise ValueError(f"{field} names unknown objects: {sorted(unknown)}")

    @property
    def empty(self) -> bool:
        """True when no piece is in view."""
        return not self.objects and not self.refused

    @property
    def target(self) -> str | None:
        """The target's name (``o1``: nearest the workspace centre), or None when the
        workspace is empty."""
        if not self.refused:
            return self.objects[0].name if self.objects else None
        return min([o.name for o in self.objects] + [r.name for r in self.refused], key=_rank)

    @property
    def outcome(self) -> str:
        """``"empty"``, ``"target_refused"``, ``"target_merged"``, ``"target_at_edge"``,
        ``"neighbour_refused"`` or ``"ok"``."""
        if self.empty:
            return "empty"
        target = self.target
        if any(r.name == target for r in self.refused):
            return "target_refused"
        if target in self.merged:
            return "target_merged"
        if target in self.at_edge:
            return "target_at_edge"
        if self.refused:
            return "neighbour_refused"
        return "ok"

    @property
    def why(self) -> str:
        """The outcome for people: the outcome, and for a refused object its name and why.

        >>> import numpy as np
        >>> r = RefusedObject("o2", "the contour crosses itself into 2 parts", np.zeros((3, 2)))
        >>> PerceptionResult(objects=(), refused=(r,)).why
        'target_refused: o2: the contour crosses itself into 2 parts'
        """
        text = self.outcome
        if self.refused and text in ("target_refused", "neighbour_refused"):
            text += ": " + "; ".join(f"{r.name}: {r.reason}" for r in self.refused)
        return text
