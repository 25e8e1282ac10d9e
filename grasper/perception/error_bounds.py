"""Error bounds of the external data approximations, from perception's own documentation.

The domain theory (``kb/domain.pl``, ``data_approximation_bound/3``) reads these when it
explains a failure (``prolog/tune.pl``): a test is a plausible suspect only if its margin
in the specific proof is within the error bound of the data-approximate quantities it
depends on (paper section 2.1: the probability of measuring m when the world is r falls
monotonically with |m - r|, so a test far outside that bound is not what the world broke).

Every number here comes from the planner side's documentation, never from the simulator:
this module does not import ``grasper.sim`` (design.md, "the wall").

Position bound (mm), for every sensed coordinate, span and distance.  The module
documentation of :mod:`grasper.perception.pipeline` states the chain of errors between a
sensed n-gon and the true outline in the table frame:

* the n-gon is within ``HAUSDORFF_LIMIT_MM`` (1.5 mm) of the sensed contour, by
  construction;
* the sensed contour is within ``SENSING_ERROR_MM`` (1.5 mm) of the true outline as the
  camera shows it;
* the calibration error on top, which perception cannot see: typically 1-2 mm, with the
  camera model's hard bound of 7 mm at the corners of the view (6 mm at the middle of its
  edges): ``CALIBRATION_ERROR_BOUND_MM``.

The arm acts in the table frame, so a pad's clearance from the true object carries all
three: ``POSITION_BOUND_MM`` = 7 + 1.5 + 1.5 = 10 mm.  The *hard* calibration bound is
used, not the typical 1-2 mm, because the bound decides what the world *cannot* have
falsified: beyond it a documented error source cannot reach.  Not included: the arm's
positioning error (no planner-side document states one: neither ``grasper/workcell.py``
nor ``../shared/docs/rtx-protocol.md`` gives a repeatability figure), nor the gripper's.

Angle bound (deg), for the angle between two sensed faces and the closing-axis direction.
The camera's offset, rotation and scale move every point of the view alike, so the angle
*between* two faces of one n-gon sees only the outline errors: each face end lies within
``SENSING_ERROR_MM + HAUSDORFF_LIMIT_MM`` = 3 mm of the true outline, so over the length a
pad holds (``PAD_WIDTH_MM``, 20 mm) a face's direction is within atan(2 x 3 / 20) = 16.7
deg, and the angle between two faces within twice that, 33.4 deg: ``ANGLE_BOUND_DEG``.  It
also covers the closing axis's absolute direction (one face direction plus the
calibration's rotation, 1.6 mm at 120 mm from the camera axis, 0.8 deg: 17.5 deg).  A face
longer than a pad is known better and a shorter one worse; the pad width is the reference
because that is the length of face a grasp depends on.

>>> round(POSITION_BOUND_MM, 3), round(ANGLE_BOUND_DEG, 1)
(10.0, 33.4)
>>> FACE_DIRECTION_BOUND_DEG + CALIBRATION_ROTATION_DEG <= ANGLE_BOUND_DEG  # closing axis covered
True
>>> bound("mm") == POSITION_BOUND_MM, bound("deg") == ANGLE_BOUND_DEG
(True, True)
"""

from __future__ import annotations

import math

from grasper.perception.pipeline import HAUSDORFF_LIMIT_MM, SENSING_ERROR_MM
from grasper.workcell import PAD_WIDTH_MM, WORKSPACE_HALF_SIZE_MM

__all__ = [
    "CALIBRATION_ERROR_BOUND_MM",
    "CALIBRATION_ROTATION_MM",
    "CALIBRATION_ROTATION_DEG",
    "OUTLINE_ERROR_MM",
    "POSITION_BOUND_MM",
    "FACE_DIRECTION_BOUND_DEG",
    "ANGLE_BOUND_DEG",
    "bound",
]

CALIBRATION_ERROR_BOUND_MM = 7.0  # mm: hard bound of the nominal calibration's error, view corners (pipeline doc)
CALIBRATION_ROTATION_MM = 1.6  # mm: its rotation part at the middle of the view's edges (pipeline doc)
OUTLINE_ERROR_MM = SENSING_ERROR_MM + HAUSDORFF_LIMIT_MM  # mm: n-gon vs true outline as the camera shows it
POSITION_BOUND_MM = CALIBRATION_ERROR_BOUND_MM + OUTLINE_ERROR_MM  # mm: n-gon vs true outline, table frame
FACE_DIRECTION_BOUND_DEG = math.degrees(math.atan(2.0 * OUTLINE_ERROR_MM / PAD_WIDTH_MM))  # deg: one face
ANGLE_BOUND_DEG = 2.0 * FACE_DIRECTION_BOUND_DEG  # deg: angle between two faces (bounds one face + rotation too)
CALIBRATION_ROTATION_DEG = math.degrees(math.atan(CALIBRATION_ROTATION_MM / WORKSPACE_HALF_SIZE_MM))  # deg

_BOUNDS = {"mm": POSITION_BOUND_MM, "deg": ANGLE_BOUND_DEG}


def bound(unit: str) -> float:
    """The error bound of a data-approximate quantity measured in ``unit``.

    Args:
        unit: ``"mm"`` (positions, spans, distances) or ``"deg"`` (angles).

    Returns:
        The bound, in that unit.

    Raises:
        ValueError: ``unit`` is neither.
    """
    try:
        return _BOUNDS[unit]
    except KeyError:
        raise ValueError(f"`unit` must be one of {sorted(_BOUNDS)}, got {unit!r}") from None
