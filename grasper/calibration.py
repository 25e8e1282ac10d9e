"""The overhead camera's calibration: pixel <-> table-frame mapping (planner side).

The camera is a pinhole looking straight down at the table (its optical axis is the
table's -z).  With the camera rotation ``yaw_deg = 0`` the image is a map view: image
columns (u, rightwards) run along table +x and image rows (v, downwards) along table -y.
``yaw_deg`` turns the camera about the vertical axis, counter-clockwise seen from above.

Pixel convention: integer ``(u, v)`` is the *centre* of pixel column ``u``, row ``v``;
pixel ``(0, 0)`` covers ``[-0.5, 0.5] x [-0.5, 0.5]``.  The centre of a 400 x 400 image
is therefore ``(199.5, 199.5)``.

For a table point ``(x, y, z)`` (mm) the camera sees, with ``h = camera_height_mm - z``,
``(a, b) = R(-yaw) (x - camera_x_mm, y - camera_y_mm)``::

    u = cx_px + fx_px * a / h
    v = cy_px - fy_px * b / h

This module is planner side: it never imports ``grasper.sim`` (design.md, "the wall").
The simulated camera builds its *true* calibration with the same type and hands the
planner only :meth:`CameraCalibration.nominal`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from grasper.workcell import WORKSPACE_CENTER_MM, WORKSPACE_HALF_SIZE_MM

__all__ = [
    "CameraCalibration",
    "NOMINAL_IMAGE_SIZE_PX",
    "NOMINAL_CAMERA_HEIGHT_MM",
    "NOMINAL_MM_PER_PX",
]

NOMINAL_IMAGE_SIZE_PX = 400  # px, square region of interest over the workspace
NOMINAL_CAMERA_HEIGHT_MM = 1250.0  # mm, lens centre above the table (installation sheet)
NOMINAL_MM_PER_PX = 2.0 * WORKSPACE_HALF_SIZE_MM / NOMINAL_IMAGE_SIZE_PX  # mm/px on the table


def _as_points(points: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    """Return ``points`` as a float64 (N,2) array, or raise ValueError naming it."""
    arr = np.asarray(points, dtype=np.float64)
    if arr.ndim == 1 and arr.shape == (2,):
        arr = arr.reshape(1, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{name} must have shape (N, 2), got {arr.shape}")
    return arr


@dataclass(frozen=True, slots=True)
class CameraCalibration:
    """Pinhole camera looking straight down at the table plane.

    Attributes:
        fx_px: Focal length along image columns, px.
        fy_px: Focal length along image rows, px.
        cx_px: Principal point column, px (pixel-centre convention).
        cy_px: Principal point row, px.
        camera_x_mm: Optical centre's x in the table frame, mm.
        camera_y_mm: Optical centre's y in the table frame, mm.
        camera_height_mm: Optical centre's height above the table top, mm.
        yaw_deg: Camera rotation about the vertical axis, degrees CCW from above.
        width_px: Image width (columns), px.
        height_px: Image height (rows), px.
    """

    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float
    camera_x_mm: float
    camera_y_mm: float
    camera_height_mm: float
    yaw_deg: float
    width_px: int
    height_px: int

    def __post_init__(self) -> None:
        for name in ("fx_px", "fy_px", "camera_height_mm"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and positive, got {value!r}")
        for name in ("cx_px", "cy_px", "camera_x_mm", "camera_y_mm", "yaw_deg"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value!r}")
        for name in ("width_px", "height_px"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value <= 0:
                raise ValueError(f"{name} must be a positive int, got {value!r}")

    @classmethod
    def nominal(cls) -> CameraCalibration:
        """The installation-sheet calibration the planner is given.

        A 400 x 400 px view of the workspace square ``WORKSPACE_CENTER_MM +-
        WORKSPACE_HALF_SIZE_MM`` (0.6 mm per pixel on the table), camera 1250 mm above
        the workspace centre, image aligned with the table axes.

        Returns:
            The nominal calibration.

        >>> cal = CameraCalibration.nominal()
        >>> (cal.width_px, cal.height_px), round(cal.mm_per_px(), 3)
        ((400, 400), 0.6)
        >>> cal.pixel_to_table([[199.5, 199.5]]).round(6).tolist()
        [[330.0, 0.0]]
        """
        size = NOMINAL_IMAGE_SIZE_PX
        focal_px = NOMINAL_CAMERA_HEIGHT_MM / NOMINAL_MM_PER_PX
        return cls(
            fx_px=focal_px,
            fy_px=focal_px,
            cx_px=(size - 1) / 2.0,
            cy_px=(size - 1) / 2.0,
            camera_x_mm=float(WORKSPACE_CENTER_MM[0]),
            camera_y_mm=float(WORKSPACE_CENTER_MM[1]),
            camera_height_mm=NOMINAL_CAMERA_HEIGHT_MM,
            yaw_deg=0.0,
            width_px=size,
            height_px=size,
        )

    def with_errors(
        self, *, dx_mm: float = 0.0, dy_mm: float = 0.0, dyaw_deg: float = 0.0, scale: float = 1.0
    ) -> CameraCalibration:
        """A copy with the camera moved, turned and its focal lengths scaled.

        Args:
            dx_mm: Shift of the optical centre along table x, mm.
            dy_mm: Shift along table y, mm.
            dyaw_deg: Extra rotation about the vertical axis, degrees CCW.
            scale: Factor on both focal lengths (image scale), dimensionless.

        Returns:
            A new calibration.

        >>> c = CameraCalibration.nominal().with_errors(dx_mm=1.0)
        >>> c.pixel_to_table([[199.5, 199.5]]).round(6).tolist()
        [[331.0, 0.0]]
        """
        return replace(
            self,
            camera_x_mm=self.camera_x_mm + dx_mm,
            camera_y_mm=self.camera_y_mm + dy_mm,
            yaw_deg=self.yaw_deg + dyaw_deg,
            fx_px=self.fx_px * scale,
            fy_px=self.fy_px * scale,
        )

    def mm_per_px(self, z_mm: float = 0.0) -> float:
        """Mean ground sampling distance on the plane at height ``z_mm``, mm per px."""
        return (self.camera_height_mm - z_mm) * 2.0 / (self.fx_px + self.fy_px)

    def pixel_to_table(
        self, uv: npt.ArrayLike, z_mm: float = 0.0
    ) -> npt.NDArray[np.float64]:
        """Map pixel coordinates to table-frame points on the plane at height ``z_mm``.

        Args:
            uv: (N,2) pixel coordinates ``(u, v)`` (column, row), px; a single (2,)
                point is accepted.
            z_mm: Height of the plane the pixels are assumed to see, mm (0 = table top).

        Returns:
            (N,2) float64 ``(x, y)`` table frame, mm.

        >>> cal = CameraCalibration.nominal()
        >>> cal.pixel_to_table([[0.0, 0.0], [399.0, 399.0]]).round(6).tolist()
        [[210.3, 119.7], [449.7, -119.7]]
        >>> cal.pixel_to_table(np.zeros((0, 2))).shape
        (0, 2)
        """
        pts = _as_points(uv, "uv")
        h = self.camera_height_mm - z_mm
        if not h > 0.0:
            raise ValueError(f"z_mm must be below the camera, got {z_mm!r}")
        a = (pts[:, 0] - self.cx_px) * h / self.fx_px
        b = -(pts[:, 1] - self.cy_px) * h / self.fy_px
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        x = self.camera_x_mm + c * a - s * b
        y = self.camera_y_mm + s * a + c * b
        return np.stack([x, y], axis=1)

    def table_to_pixel(
        self, xy: npt.ArrayLike, z_mm: float | npt.ArrayLike = 0.0
    ) -> npt.NDArray[np.float64]:
        """Map table-frame points at height ``z_mm`` to pixel coordinates.

        Args:
            xy: (N,2) table-frame points ``(x, y)``, mm; a single (2,) point is accepted.
            z_mm: Height of the points above the table, mm: a scalar or (N,).

        Returns:
            (N,2) float64 ``(u, v)`` pixel coordinates, px (not clipped to the image).

        >>> cal = CameraCalibration.nominal()
        >>> cal.table_to_pixel([[330.0, 0.0], [330.6, 0.6]]).round(6).tolist()
        [[199.5, 199.5], [200.5, 198.5]]
        >>> pts = np.array([[250.0, -40.0], [400.0, 100.0]])
        >>> bool(np.allclose(cal.pixel_to_table(cal.table_to_pixel(pts)), pts))
        True
        """
        pts = _as_points(xy, "xy")
        h = self.camera_height_mm - np.asarray(z_mm, dtype=np.float64)
        if np.any(h <= 0.0):
            raise ValueError("z_mm must be below the camera")
        dx = pts[:, 0] - self.camera_x_mm
        dy = pts[:, 1] - self.camera_y_mm
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        a = c * dx + s * dy
        b = -s * dx + c * dy
        u = self.cx_px + self.fx_px * a / h
        v = self.cy_px - self.fy_px * b / h
        return np.stack([u, v], axis=1)
