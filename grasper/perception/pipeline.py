"""``perceive``: camera image -> table-frame n-gons and the scene's outcome.

Steps: validate the image; normalise the lighting and threshold (:mod:`.segment`);
outer contours refined to sub-pixel edges (:mod:`.contours`); pixels -> table-frame mm
through the *given* (nominal) calibration, on the table plane z = 0; drop specks; flag
blobs touching the image border or larger than any single piece; one n-gon per blob
(:mod:`.ngon`), made a valid simple polygon or the blob refused with the reason
(:mod:`.polygon`); name them ``o1..oN`` by distance of their contour's centroid from
``WORKSPACE_CENTER_MM``.

Documented error (what the tests hold it to).  The n-gon is within ``hausdorff_limit_mm``
of the sensed contour by construction.  The sensed contour is within ``SENSING_ERROR_MM``
(1.5 mm, symmetric Hausdorff) of the true outline as the camera shows it, i.e. seen
through the camera's *true* calibration: along straight edges and smooth curves sensed
points lie ~0.2 mm (median) from it; the 6 mm-thick pieces' top edges are seen with
parallax, outward, up to 0.8 mm at the far corners of the view; the optical blur cuts
corners, ~0.5 mm at 90 degrees, up to ~1.4 mm at 40-degree star tips, and fills concave
corners by ~1 mm.  On top comes the calibration error itself, which perception cannot
see: the distance between a table point and its image mapped back through the nominal
calibration (typically 1-2 mm; the camera model's hard bounds, all three errors at 2.5
sigma and aligned, allow 3.5 mm offset + 1.6 mm rotation + 0.9 mm scale = 6 mm at the
middle of the view's edges, 7 mm at its corners; ``CameraNoise`` in
``grasper/sim/camera.py``).  So the n-gon lies within
calibration error + ``SENSING_ERROR_MM`` + ``hausdorff_limit_mm`` of the true outline.
"""

from __future__ import annotations

import logging
import math

import cv2
import numpy as np
import numpy.typing as npt

from grasper.calibration import CameraCalibration
from grasper.perception.contours import outer_contours, refine_edges
from grasper.perception.facts import ObjectFacts, PerceptionResult, RefusedObject
from grasper.perception.polygon import NgonRefusal, simple_ngon
from grasper.perception.segment import piece_mask
from grasper.perception.validate import checked_image
from grasper.workcell import WORKSPACE_CENTER_MM

__all__ = [
    "HAUSDORFF_LIMIT_MM",
    "SENSING_ERROR_MM",
    "MIN_PIECE_AREA_MM2",
    "MAX_PIECE_EXTENT_MM",
    "MAX_PIECE_AREA_MM2",
    "perceive",
]

logger = logging.getLogger(__name__)

HAUSDORFF_LIMIT_MM = 1.5  # mm: n-gon <-> contour approximation threshold (paper §5)
SENSING_ERROR_MM = 1.5  # mm: contour <-> true outline seen through the true calibration
MIN_PIECE_AREA_MM2 = 60.0  # mm^2: smaller blobs are specks (smallest piece: ~25 mm across)
MAX_PIECE_EXTENT_MM = 90.0  # mm: largest piece 85 mm across, plus sensing margin
MAX_PIECE_AREA_MM2 = math.pi / 4.0 * MAX_PIECE_EXTENT_MM**2  # mm^2: disc of that extent


def _ccw(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    x, y = points[:, 0], points[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return points if area > 0.0 else points[::-1].copy()


def _centroid(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    x, y = points[:, 0], points[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = 0.5 * float(cross.sum())
    if abs(area) < 1e-12:
        return points.mean(axis=0)
    cx = float(np.sum((x + np.roll(x, -1)) * cross)) / (6.0 * area)
    cy = float(np.sum((y + np.roll(y, -1)) * cross)) / (6.0 * area)
    return np.array([cx, cy])


def _extent_mm(points: npt.NDArray[np.float64]) -> float:
    hull = cv2.convexHull(points.astype(np.float32)).reshape(-1, 2).astype(np.float64)
    return float(np.linalg.norm(hull[:, None, :] - hull[None, :, :], axis=2).max())


def _touches_border(contour_px: npt.NDArray[np.float64], cal: CameraCalibration) -> bool:
    u, v = contour_px[:, 0], contour_px[:, 1]
    return bool(u.min() <= 0 or v.min() <= 0 or u.max() >= cal.width_px - 1 or v.max() >= cal.height_px - 1)


def perceive(
    image: npt.NDArray[np.uint8],
    calibration: CameraCalibration,
    *,
    hausdorff_limit_mm: float = HAUSDORFF_LIMIT_MM,
    max_piece_extent_mm: float = MAX_PIECE_EXTENT_MM,
    max_piece_area_mm2: float = MAX_PIECE_AREA_MM2,
    min_piece_area_mm2: float = MIN_PIECE_AREA_MM2,
) -> PerceptionResult:
    """Find the pieces in an overhead picture.

    Args:
        image: (H,W) uint8 grayscale picture, pieces darker than the table; its size
            must match ``calibration``.
        calibration: The camera calibration to read it with (the nominal one).
        hausdorff_limit_mm: n-gon approximation threshold, mm.
        max_piece_extent_mm: A blob wider than this (largest distance between two of
            its points) is pieces touching each other, mm.
        max_piece_area_mm2: A blob with more area than this is pieces touching, mm^2.
        min_piece_area_mm2: Blobs with less area are dropped as specks, mm^2.

    Returns:
        The objects and outcome flags (empty workspace, merged pieces, pieces at the
        image edge, blobs no valid simple n-gon approximates are data, not errors).
        Every object's n-gon is a valid simple CCW polygon (``polygon.ngon_problem``).

    Raises:
        PerceptionError: The image is malformed (see ``checked_image``).
        ValueError: A threshold is not positive.
    """
    for name, value in (
        ("hausdorff_limit_mm", hausdorff_limit_mm),
        ("max_piece_extent_mm", max_piece_extent_mm),
        ("max_piece_area_mm2", max_piece_area_mm2),
        ("min_piece_area_mm2", min_piece_area_mm2),
    ):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be finite and positive, got {value!r}")
    img = checked_image(image, calibration)
    mask = piece_mask(img)
    if mask is None:
        logger.debug("perceive: empty workspace")
        return PerceptionResult(objects=())
    grey = img.astype(np.float32)
    mm2_per_px2 = calibration.mm_per_px() ** 2
    found: list[tuple[float, ObjectFacts | RefusedObject, bool, bool]] = []
    specks = 0
    for c_px in outer_contours(mask):
        if cv2.contourArea(c_px.astype(np.float32)) * mm2_per_px2 < min_piece_area_mm2:
            specks += 1
            continue
        at_edge = _touches_border(c_px, calibration)
        contour = _ccw(calibration.pixel_to_table(refine_edges(c_px, grey)))
        dist = float(np.hypot(*(_centroid(contour) - np.asarray(WORKSPACE_CENTER_MM))))
        fit = simple_ngon(contour, hausdorff_limit_mm)
        if isinstance(fit, NgonRefusal):
            found.append((dist, RefusedObject("?", fit.reason, contour), False, at_edge))
            continue
        if fit.repair:
            logger.debug("perceive: n-gon at %.1f mm from the centre: %s", dist, fit.repair)
        facts = ObjectFacts(
            name="?",
            vertices_mm=tuple((float(x), float(y)) for x, y in fit.vertices_mm),
            contour_mm=fit.contour_mm,
            hausdorff_mm=fit.hausdorff_mm,
            n=fit.n,
        )
        merged = facts.area_mm2 > max_piece_area_mm2 or _extent_mm(contour) > max_piece_extent_mm
        found.append((dist, facts, merged, at_edge))
    found.sort(key=lambda item: item[0])
    return _named(found, specks)


def _named(found: list[tuple[float, ObjectFacts | RefusedObject, bool, bool]], specks: int) -> PerceptionResult:
    """The result with the blobs named ``o1..oN`` in the order of `found`."""
    objects, refused, merged_names, edge_names = [], [], [], []
    for k, (_, facts, merged, at_edge) in enumerate(found, start=1):
        name = f"o{k}"
        if isinstance(facts, RefusedObject):
            refused.append(RefusedObject(name, facts.reason, facts.contour_mm))
            logger.info("perceive: %s refused: %s", name, facts.reason)
            continue
        objects.append(
            ObjectFacts(name, facts.vertices_mm, facts.contour_mm, facts.hausdorff_mm, facts.n)
        )
        if merged:
            merged_names.append(name)
        if at_edge:
            edge_names.append(name)
    result = PerceptionResult(tuple(objects), tuple(merged_names), tuple(edge_names), specks, tuple(refused))
    logger.debug("perceive: %d objects, merged %s, at edge %s, %d specks, refused %s",
                 len(objects), merged_names, edge_names, specks, [r.name for r in refused])
    return result
