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
from numba import njit

from grasper.calibration import CameraCalibration
from grasper.perception.contours import outer_contours, refine_all
from grasper.perception.facts import ObjectFacts, PerceptionResult, RefusedObject
from grasper.perception.geometry import ccw, shoelace_sums
from grasper.perception.polygon import NgonRefusal, simple_ngon
from grasper.perception.segment import mask_and_grey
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


def _centroid(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    cross, wx, wy = shoelace_sums(points)  # numpy's sums, np.roll(x, -1) etc. as the next points
    area = 0.5 * cross
    if abs(area) < 1e-12:
        return points.mean(axis=0)
    return np.array([wx / (6.0 * area), wy / (6.0 * area)])


def _extent_mm(points: npt.NDArray[np.float64]) -> float:
    return _diameter(cv2.convexHull(points.astype(np.float32)).reshape(-1, 2))


def _wider_than(points: npt.NDArray[np.float64], limit_mm: float) -> bool:
    """``_extent_mm(points) > limit_mm``, the hull measured only if the bounding box does
    not settle it: the extent (of the float32-rounded points, a few 1e-5 mm off at most)
    is below the box's diagonal plus 1e-4 mm."""
    if _box_diagonal(points) < limit_mm - 1e-3:
        return False
    return _extent_mm(points) > limit_mm


@njit(cache=True)
def _box_diagonal(points: npt.NDArray[np.float64]) -> float:
    lo_x, lo_y, hi_x, hi_y = np.inf, np.inf, -np.inf, -np.inf
    for k in range(len(points)):
        lo_x, hi_x = min(lo_x, points[k, 0]), max(hi_x, points[k, 0])
        lo_y, hi_y = min(lo_y, points[k, 1]), max(hi_y, points[k, 1])
    return np.sqrt((hi_x - lo_x) ** 2 + (hi_y - lo_y) ** 2)


@njit(cache=True)
def _diameter(points: npt.NDArray[np.float32]) -> float:
    """Largest distance between two of the points, in float64 (``np.linalg.norm`` of
    every difference)."""
    worst = 0.0
    for i in range(len(points)):
        for j in range(i + 1, len(points)):
            dx = np.float64(points[i, 0]) - np.float64(points[j, 0])
            dy = np.float64(points[i, 1]) - np.float64(points[j, 1])
            worst = max(worst, np.sqrt(dx * dx + dy * dy))
    return worst


def _touches_border(contour_px: npt.NDArray[np.float64], cal: CameraCalibration) -> bool:
    return _outside(contour_px, 0.0, 0.0, float(cal.width_px - 1), float(cal.height_px - 1))


@njit(cache=True)
def _outside(points: npt.NDArray[np.float64], u0: float, v0: float, u1: float, v1: float) -> bool:
    """Whether some point has u <= u0, v <= v0, u >= u1 or v >= v1."""
    for k in range(len(points)):
        u, v = points[k, 0], points[k, 1]
        if u <= u0 or v <= v0 or u >= u1 or v >= v1:
            return True
    return False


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
    mask, grey = mask_and_grey(img)  # this thread's buffers: used before the next picture
    if mask is None:
        logger.debug("perceive: empty workspace")
        return PerceptionResult(objects=())
    mm2_per_px2 = calibration.mm_per_px() ** 2
    blobs: list[npt.NDArray[np.float64]] = []
    specks = 0
    for c_px in outer_contours(mask):
        if cv2.contourArea(c_px.astype(np.float32)) * mm2_per_px2 < min_piece_area_mm2:
            specks += 1
            continue
        blobs.append(c_px)
    found: list[tuple[float, ObjectFacts | RefusedObject, bool, bool]] = []
    for c_px, sensed in zip(blobs, _sensed_mm(blobs, grey, calibration), strict=True):
        at_edge = _touches_border(c_px, calibration)
        contour = ccw(sensed)
        dist = float(np.hypot(*(_centroid(contour) - np.asarray(WORKSPACE_CENTER_MM))))
        fit = simple_ngon(contour, hausdorff_limit_mm)
        if isinstance(fit, NgonRefusal):
            found.append((dist, RefusedObject("?", fit.reason, contour), False, at_edge))
            continue
        if fit.repair:
            logger.debug("perceive: n-gon at %.1f mm from the centre: %s", dist, fit.repair)
        facts = ObjectFacts(
            name="?",
            vertices_mm=tuple(map(tuple, fit.vertices_mm.tolist())),  # python floats, as float(x)
            contour_mm=fit.contour_mm,
            hausdorff_mm=fit.hausdorff_mm,
            n=fit.n,
        )
        merged = facts.area_mm2 > max_piece_area_mm2 or _wider_than(contour, max_piece_extent_mm)
        found.append((dist, facts, merged, at_edge))
    found.sort(key=lambda item: item[0])
    return _named(found, specks)


def _sensed_mm(blobs: list[npt.NDArray[np.float64]], grey: npt.NDArray[np.float32],
               calibration: CameraCalibration) -> list[npt.NDArray[np.float64]]:
    """Each blob's contour refined to the grey-level edge, in table-frame mm (all of them
    in one pass over the image, and one pixel-to-table mapping)."""
    if not blobs:
        return []
    refined = refine_all(blobs, grey)
    table = calibration.pixel_to_table(np.concatenate(refined))
    return np.split(table, np.cumsum([len(c) for c in refined])[:-1])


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
