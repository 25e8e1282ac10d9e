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
from numba import njit

from grasper.perception.geometry import signed_area

__all__ = ["PROFILE_HALF_PX", "outer_contours", "refine_edges", "refine_all"]

PROFILE_HALF_PX = 3.0  # px: half-length of the grey-level profile across the edge
_STEP_PX = 0.5  # px: profile sample spacing
_PLATEAU_PX = 1.0  # px: profile ends averaged for the inside/outside levels
_MAX_SHIFT_PX = 1.5  # px: largest correction applied to a boundary-pixel centre
_TANGENT_SPAN = 3  # contour points either side used for the tangent
_REMAP_ROWS = 16384  # contour points sampled by one cv2.remap call (its maps: < SHRT_MAX rows)


def outer_contours(mask: npt.NDArray[np.uint8]) -> list[npt.NDArray[np.float64]]:
    """Outer boundaries of the mask's blobs, (M,2) float64 pixel-centre coordinates."""
    found, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    return [c.reshape(-1, 2).astype(np.float64) for c in found if len(c) >= 3]


@njit(cache=True)
def _profile_maps(
    points: npt.NDArray[np.float64], lengths: npt.NDArray[np.intp], signs: npt.NDArray[np.float64],
    t: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Unit outward normals of closed contours laid end to end in `points` (contour k:
    ``lengths[k]`` points, orientation ``signs[k]``, +1 CCW in pixel coordinates), and the
    sample positions ``point + t * normal`` of each point's profile, (N, len(t)) float32
    u and v maps.  The numbers are numpy's: the tangent ``np.roll(c, -span) - np.roll(c,
    span)``, its ``np.linalg.norm`` (sqrt of the two squares' sum), no fused multiply-adds."""
    n, k = len(points), len(t)
    normals = np.empty((n, 2))
    map_u, map_v = np.empty((n, k), dtype=np.float32), np.empty((n, k), dtype=np.float32)
    start = 0
    for c in range(len(lengths)):
        m = lengths[c]
        for i in range(m):
            a, b = start + (i + _TANGENT_SPAN) % m, start + (i - _TANGENT_SPAN) % m
            tx, ty = points[a, 0] - points[b, 0], points[a, 1] - points[b, 1]
            length = max(np.sqrt(tx * tx + ty * ty), 1e-9)
            nx, ny = signs[c] * (ty / length), signs[c] * -(tx / length)
            p = start + i
            normals[p, 0], normals[p, 1] = nx, ny
            for j in range(k):
                map_u[p, j] = np.float32(points[p, 0] + t[j] * nx)
                map_v[p, j] = np.float32(points[p, 1] + t[j] * ny)
        start += m
    return normals, map_u, map_v


@njit(cache=True)
def _row_sum(row: npt.NDArray[np.float64]) -> float:
    """``row.sum()`` as numpy adds a short row: eight partial sums paired up, then the rest."""
    n = len(row)
    if n < 8:
        total = 0.0
        for i in range(n):
            total += row[i]
        return total
    acc = row[:8].copy()
    i = 8
    while i < n - n % 8:
        for j in range(8):
            acc[j] += row[i + j]
        i += 8
    total = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]))
    while i < n:
        total += row[i]
        i += 1
    return total


@njit(cache=True)
def _edge_points(
    profile: npt.NDArray[np.float32], points: npt.NDArray[np.float64], normals: npt.NDArray[np.float64],
    ends: int, t_last: float,
) -> npt.NDArray[np.float64]:
    """Each point moved along its normal to the 50 % point of its grey-level profile
    (:func:`refine_all`), numpy's numbers for the rows' means and sums."""
    n, k = profile.shape
    out = np.empty((n, 2))
    frac = np.empty(k)
    for p in range(n):
        inside, outside = 0.0, 0.0
        for j in range(ends):
            inside += np.float64(profile[p, j])
            outside += np.float64(profile[p, k - ends + j])
        inside, outside = inside / ends, outside / ends
        contrast = outside - inside
        good = contrast > 5.0  # grey levels: a real edge, not noise or a neighbour
        scale = contrast if good else 1.0
        for j in range(k):
            frac[j] = min(max((np.float64(profile[p, j]) - inside) / scale, 0.0), 1.0)
        t_edge = (t_last + 0.5 * _STEP_PX) - _row_sum(frac) * _STEP_PX
        shift = min(max(t_edge, -_MAX_SHIFT_PX), _MAX_SHIFT_PX) if good else 0.5
        out[p, 0] = points[p, 0] + shift * normals[p, 0]
        out[p, 1] = points[p, 1] + shift * normals[p, 1]
    return out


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
    return refine_all([points_px], image)[0]


def refine_all(
    contours_px: list[npt.NDArray[np.float64]], image: npt.NDArray[np.float32]
) -> list[npt.NDArray[np.float64]]:
    """:func:`refine_edges` of every contour, in one pass: the profiles of all of them are
    sampled by one ``cv2.remap`` and reduced together (each point's numbers are computed
    as they are for its contour alone, so the result is the same, bit for bit).

    Args:
        contours_px: (M,2) closed contours, pixel coordinates (u, v), M >= 3 each.
        image: (H,W) float32 grey levels, pieces darker than the table.

    Returns:
        The refined contours, (M,2) float64 each, in the same order.
    """
    out = [c.copy() for c in contours_px]  # too short for a tangent: left as they are
    todo = [k for k, c in enumerate(contours_px) if len(c) >= 2 * _TANGENT_SPAN + 1]
    if not todo:
        return out
    points = np.concatenate([contours_px[k] for k in todo]).astype(np.float64, copy=False)
    lengths = np.array([len(contours_px[k]) for k in todo], dtype=np.intp)
    signs = np.array([1.0 if signed_area(contours_px[k]) > 0.0 else -1.0 for k in todo])
    t = np.arange(-PROFILE_HALF_PX, PROFILE_HALF_PX + 1e-9, _STEP_PX)
    normals, map_u, map_v = _profile_maps(points, lengths, signs, t)
    profile = np.empty(map_u.shape, dtype=np.float32)
    for row in range(0, len(points), _REMAP_ROWS):  # cv2 maps are limited to SHRT_MAX rows
        rows = slice(row, row + _REMAP_ROWS)
        profile[rows] = cv2.remap(image, map_u[rows], map_v[rows], cv2.INTER_LINEAR,
                                  borderMode=cv2.BORDER_REPLICATE)
    ends = max(1, int(round(_PLATEAU_PX / _STEP_PX)))
    refined = _edge_points(profile, points, normals, ends, float(t[-1]))
    for k, piece in zip(todo, np.split(refined, np.cumsum(lengths)[:-1]), strict=True):
        out[k] = piece
    return out
