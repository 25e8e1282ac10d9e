"""Perception timing benchmark (not a test): median and p95 of ``perceive`` per call.

Pictures are drawn here, through the nominal calibration, with cv2's anti-aliased
polygon fill, a 0.9 px blur and 3 grey levels of noise (like the simulated camera's
defaults): this module is planner side and must not import ``grasper.sim`` (design.md,
"the wall").  ``perceive`` is then timed on each.  Run: ``python -m grasper.perception.bench``.
"""

from __future__ import annotations

import json
import logging
import time

import cv2
import numpy as np
import numpy.typing as npt

from grasper.calibration import CameraCalibration
from grasper.perception.pipeline import perceive
from grasper.workcell import WORKSPACE_CENTER_MM

__all__ = ["run_perception_bench", "bench_outlines", "bench_image"]

logger = logging.getLogger(__name__)

_SLOTS = [(-60, 60), (60, 60), (-60, -60), (60, -60), (0, 0), (0, 75)]  # mm from the centre


def _star(cx: float, cy: float, turn: float) -> npt.NDArray[np.float64]:
    t = np.linspace(0.0, 2.0 * np.pi, 10, endpoint=False) + turn
    r = np.where(np.arange(10) % 2 == 0, 28.0, 13.0)
    return np.c_[cx + r * np.cos(t), cy + r * np.sin(t)]


def _blob(cx: float, cy: float, turn: float) -> npt.NDArray[np.float64]:
    t = np.linspace(0.0, 2.0 * np.pi, 240, endpoint=False)
    r = 22.0 + 4.0 * np.sin(3 * t + turn)
    return np.c_[cx + r * np.cos(t), cy + r * np.sin(t)]


def _ell(cx: float, cy: float, turn: float) -> npt.NDArray[np.float64]:
    pts = np.array([[0, 0], [45, 0], [45, 16], [16, 16], [16, 40], [0, 40]], dtype=np.float64)
    c, s = np.cos(turn), np.sin(turn)
    return (pts - pts.mean(axis=0)) @ np.array([[c, s], [-s, c]]) + [cx, cy]


def bench_outlines(n_pieces: int, variant: int) -> list[npt.NDArray[np.float64]]:
    """``n_pieces`` (1..6) well-separated test outlines (star, blob, L), table frame, mm."""
    if not 1 <= n_pieces <= len(_SLOTS):
        raise ValueError(f"n_pieces must be in 1..{len(_SLOTS)}, got {n_pieces}")
    makers = (_star, _blob, _ell)
    cx, cy = WORKSPACE_CENTER_MM
    return [
        makers[(k + variant) % 3](cx + dx, cy + dy, 0.7 * variant + k)
        for k, (dx, dy) in enumerate(_SLOTS[:n_pieces])
    ]


def bench_image(outlines: list[npt.NDArray[np.float64]], seed: int) -> npt.NDArray[np.uint8]:
    """A (400,400) uint8 picture of dark pieces on a light table, seen nominally."""
    cal = CameraCalibration.nominal()
    rng = np.random.default_rng(seed)
    img = np.full((cal.height_px, cal.width_px), 185.0, dtype=np.float32)
    for outline in outlines:
        pts = np.rint(cal.table_to_pixel(outline) * 16.0).astype(np.int32)  # 4 fractional bits
        cv2.fillPoly(img, [pts], float(rng.uniform(45.0, 105.0)), cv2.LINE_AA, 4)
    img = cv2.GaussianBlur(img, (0, 0), 0.9)
    img += rng.normal(0.0, 3.0, img.shape).astype(np.float32)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def run_perception_bench(
    pieces: tuple[int, ...] = (1, 3, 6), scenes: int = 5, repeats: int = 10, seed: int = 0
) -> dict[str, dict[str, float]]:
    """Time ``perceive`` on rendered 400 x 400 pictures.

    Args:
        pieces: Piece counts to measure.
        scenes: Scenes (camera seeds and layouts) per piece count.
        repeats: Timed calls per picture.
        seed: First noise seed.

    Returns:
        Per piece count (``"6_pieces"``): ``median_ms``, ``p95_ms``, ``calls``.
    """
    cal = CameraCalibration.nominal()
    out: dict[str, dict[str, float]] = {}
    for n in pieces:
        times: list[float] = []
        for k in range(scenes):
            image = bench_image(bench_outlines(n, k), seed + k)
            perceive(image, cal)  # warm-up
            for _ in range(repeats):
                t0 = time.perf_counter()
                perceive(image, cal)
                times.append((time.perf_counter() - t0) * 1e3)
        out[f"{n}_pieces"] = {
            "median_ms": float(np.median(times)),
            "p95_ms": float(np.percentile(times, 95)),
            "calls": float(len(times)),
        }
        logger.info("perception bench, %d pieces: %s", n, out[f"{n}_pieces"])
    return out


if __name__ == "__main__":  # pragma: no cover - entry script
    logging.basicConfig(level=logging.INFO)
    print(json.dumps(run_perception_bench(), indent=2))  # noqa: T201 - entry script output
