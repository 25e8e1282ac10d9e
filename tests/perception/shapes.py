"""Test outlines (table frame, mm): convex and non-convex, placed inside the workspace."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import shapely

from grasper.workcell import WORKSPACE_CENTER_MM

CX, CY = WORKSPACE_CENTER_MM


def square(cx: float, cy: float, side: float = 40.0, angle_deg: float = 0.0) -> npt.NDArray[np.float64]:
    """Square of ``side`` mm centred at (cx, cy), turned by ``angle_deg``; 4 vertices."""
    h = side / 2.0
    return _place(np.array([[-h, -h], [h, -h], [h, h], [-h, h]]), cx, cy, angle_deg)


def ell(cx: float, cy: float, angle_deg: float = 0.0) -> npt.NDArray[np.float64]:
    """L shape 50 x 45 mm with 18 mm arms; 6 vertices."""
    pts = np.array([[0, 0], [50, 0], [50, 18], [18, 18], [18, 45], [0, 45]], dtype=np.float64)
    return _place(pts - pts.mean(axis=0), cx, cy, angle_deg)


def star(cx: float, cy: float, outer: float = 32.0, inner: float = 14.0, points: int = 5,
         angle_deg: float = 0.0) -> npt.NDArray[np.float64]:
    """Star with ``points`` tips; 2 * points vertices."""
    t = np.linspace(0.0, 2.0 * np.pi, 2 * points, endpoint=False) + np.pi / 2.0
    r = np.where(np.arange(2 * points) % 2 == 0, outer, inner)
    return _place(np.c_[r * np.cos(t), r * np.sin(t)], cx, cy, angle_deg)


def heart(cx: float, cy: float, size: float = 55.0, angle_deg: float = 0.0) -> npt.NDArray[np.float64]:
    """Heart about ``size`` mm across: two lobes and a point, the notch rounded (r 3 mm)
    as a jigsaw would cut it."""
    r = size / 3.6
    lobes = shapely.Point(-0.8 * r, 0.0).buffer(r, 64).union(shapely.Point(0.8 * r, 0.0).buffer(r, 64))
    point = shapely.Polygon([(-1.75 * r, -0.5 * r), (1.75 * r, -0.5 * r), (0.0, -2.5 * r)])
    shape = lobes.union(point).buffer(3.0, 32).buffer(-3.0, 32)
    pts = np.asarray(shape.exterior.coords)[:-1]
    return _place(pts - pts.mean(axis=0), cx, cy, angle_deg)


def disc(cx: float, cy: float, radius: float = 25.0) -> npt.NDArray[np.float64]:
    """Circle of ``radius`` mm, finely sampled."""
    t = np.linspace(0.0, 2.0 * np.pi, 400, endpoint=False)
    return np.c_[cx + radius * np.cos(t), cy + radius * np.sin(t)]


def _place(pts: npt.NDArray[np.float64], cx: float, cy: float, angle_deg: float) -> npt.NDArray[np.float64]:
    a = np.radians(angle_deg)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return pts @ rot.T + [cx, cy]


def scene(variant: int) -> list[tuple[str, npt.NDArray[np.float64], int | None]]:
    """Named outlines with their true vertex count (None for curves), well apart."""
    turn = 17.0 * variant
    return [
        ("star", star(CX - 55, CY + 55, angle_deg=turn), 10),
        ("ell", ell(CX + 55, CY + 50, angle_deg=-turn), 6),
        ("square", square(CX + 60, CY - 55, angle_deg=turn + 10), 4),
        ("heart", heart(CX - 55, CY - 55, angle_deg=turn), None),
        ("disc", disc(CX + 5, CY + 0, radius=22.0), None),
    ]
