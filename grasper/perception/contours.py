"""Piece mask -> outer contours with sub-pixel edge positions (pixel coordinates).

``cv2.findContours`` gives the centres of the mask's boundary pixels.  Each point is
then moved along the contour's outward normal to the grey-level edge: over a profile of
``+-PROFILE_HALF_PX`` the step from the piece level ``a`` (inside) to the table level
``b`` (outside) is located by its area, ``t_edge = t_max - sum((p - a) / (b - a)) dt``,
which for a blurred step is its 50 % point whatever the piece's grey and the lighting
(unbiased for a symmetric blur; noise averages out).
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

__all__ = ["PROFILE_HALF_PX", "outer_contours", "refine_edges"]

PROFILE_HALF_PX = 3.0  # px: half-length of the grey-level profile across the edge
_STEP_PX = 0.5  # px: profile sample spacing
_PLATEAU_PX = 1.0  # px: profile ends averaged for the inside/outside levels
_MAX_SHIFT_PX = 1.5  # px: largest correction applied to a boundary-pixel centre
_TANGENT_SPAN = 3  # contour points either side used for the tangent


def outer_contours(mask: npt.NDArray[np.uint8]) -> list[npt.NDArray[np.float64]]:
    """Outer boundaries of the mask's blobs, (M,2) float64 pixel-centre coordinates."""
    found, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    return [c.reshape(-1, 2).astype(np.float64) for c in found if len(c) >= 3]


def _outward_normals(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    tangent = np.roll(points, -_TANGENT_SPAN, axis=0) - np.roll(points, _TANGENT_SPAN, axis=0)
    length = np.linalg.norm(tangent, axis=1, keepdims=True)
    tangent = tangent / np.maximum(length, 1e-9)
    x, y = points[:, 0], points[:, 1]
    signed_area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    sign = 1.0 if signed_area > 0.0 else -1.0
    return sign * np.stack([tangent[:, 1], -tangent[:, 0]], axis=1)


def refine_edges(
    points_px: npt.NDArray[np.float64], image: npt.NDArray[np.float32]
) -> npt.NDArray[np.float64]:
    """Move boundary-pixel centres onto the grey-level edge.

    Args:
        points_px: (M,2) closed contour, pixel coordinates (u, v), M >= 3.
        image: (H,W) float32 grey levels, pieces darker than the table.

    Returns:
        (M,2) float64 refined contour, pixel coordinates.
    """
    if len(points_px) < 2 * _TANGENT_SPAN + 1:
        return points_px.copy()
    normals = _outward_normals(points_px)
    t = np.arange(-PROFILE_HALF_PX, PROFILE_HALF_PX + 1e-9, _STEP_PX)
    sample = points_px[:, None, :] + t[None, :, None] * normals[:, None, :]
    maps = sample.astype(np.float32)
    profile = cv2.remap(
        image, maps[..., 0], maps[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
    ).astype(np.float64)
    ends = max(1, int(round(_PLATEAU_PX / _STEP_PX)))
    inside = profile[:, :ends].mean(axis=1)
    outside = profile[:, -ends:].mean(axis=1)
    contrast = outside - inside
    good = contrast > 5.0  # grey levels: a real edge, not noise or a neighbour
    frac = (profile - inside[:, None]) / np.where(good, contrast, 1.0)[:, None]
    frac = np.clip(frac, 0.0, 1.0)
    t_edge = t[-1] + 0.5 * _STEP_PX - frac.sum(axis=1) * _STEP_PX
    shift = np.where(good, np.clip(t_edge, -_MAX_SHIFT_PX, _MAX_SHIFT_PX), 0.5)
    return points_px + shift[:, None] * normals
