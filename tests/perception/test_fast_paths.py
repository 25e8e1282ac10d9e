"""The per-image fast paths of issue 11 compute what the per-object numpy code did, bit for bit.

The numpy forms below are the pipeline's steps as they were before (verbatim from
``grasper/perception/{contours,segment,pipeline,polygon}.py`` at 20c44ec): each contour
refined on its own (now all of a picture's contours in one ``cv2.remap`` and compiled
loops), the mask from fresh arrays (now reused buffers), ``np.roll`` shoelace sums, the
extent by numpy broadcasting, the complex ring and the border test in numpy, and
``ngon_problem`` through shapely alone (now a compiled
check first, which may only ever answer "valid" where shapely would).  The whole
pipeline is held to its recorded output by ``test_perceive_reference.py``.
"""

from __future__ import annotations

import threading

import cv2
import numpy as np
import numpy.typing as npt
import pytest

from grasper.calibration import CameraCalibration
from grasper.perception import chords, contours, pipeline, segment
from grasper.perception.bench import bench_image, bench_outlines
from grasper.perception.geometry import ccw, pairwise_sum, signed_area
from grasper.perception.polygon import (
    COLLINEAR_MM,
    MIN_CLEARANCE_MM,
    _exact_problem,
    ngon_problem,
    plainly_simple,
)

from .ngon_reference import load

# -- the numpy forms (reference) ------------------------------------------------------------

_STEP_PX, _PLATEAU_PX, _MAX_SHIFT_PX, _TANGENT_SPAN = 0.5, 1.0, 1.5, 3


def _outward_normals_numpy(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    tangent = np.roll(points, -_TANGENT_SPAN, axis=0) - np.roll(points, _TANGENT_SPAN, axis=0)
    length = np.linalg.norm(tangent, axis=1, keepdims=True)
    tangent = tangent / np.maximum(length, 1e-9)
    x, y = points[:, 0], points[:, 1]
    signed_area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    sign = 1.0 if signed_area > 0.0 else -1.0
    return sign * np.stack([tangent[:, 1], -tangent[:, 0]], axis=1)


def _refine_edges_numpy(points_px: npt.NDArray[np.float64], image: npt.NDArray[np.float32]) -> npt.NDArray[np.float64]:
    if len(points_px) < 2 * _TANGENT_SPAN + 1:
        return points_px.copy()
    normals = _outward_normals_numpy(points_px)
    t = np.arange(-contours.PROFILE_HALF_PX, contours.PROFILE_HALF_PX + 1e-9, _STEP_PX)
    sample = points_px[:, None, :] + t[None, :, None] * normals[:, None, :]
    maps = sample.astype(np.float32)
    profile = cv2.remap(
        image, maps[..., 0], maps[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
    ).astype(np.float64)
    ends = max(1, int(round(_PLATEAU_PX / _STEP_PX)))
    inside = profile[:, :ends].mean(axis=1)
    outside = profile[:, -ends:].mean(axis=1)
    contrast = outside - inside
    good = contrast > 5.0
    frac = (profile - inside[:, None]) / np.where(good, contrast, 1.0)[:, None]
    frac = np.clip(frac, 0.0, 1.0)
    t_edge = t[-1] + 0.5 * _STEP_PX - frac.sum(axis=1) * _STEP_PX
    shift = np.where(good, np.clip(t_edge, -_MAX_SHIFT_PX, _MAX_SHIFT_PX), 0.5)
    return points_px + shift[:, None] * normals


def _table_brightness_numpy(image: npt.NDArray[np.uint8]) -> npt.NDArray[np.float32]:
    h, w = image.shape
    small = cv2.resize(image.astype(np.float32), (max(1, w // 4), max(1, h // 4)), interpolation=cv2.INTER_AREA)
    k = max(3, (segment.BACKGROUND_WINDOW_PX // 4) | 1)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (k, k))
    closed = cv2.morphologyEx(small, cv2.MORPH_CLOSE, kernel, borderType=cv2.BORDER_REFLECT)
    closed = cv2.GaussianBlur(closed, (0, 0), k / 4.0, borderType=cv2.BORDER_REFLECT)
    return cv2.resize(closed, (w, h), interpolation=cv2.INTER_LINEAR)


def _piece_mask_numpy(image: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8] | None:
    ratio = image.astype(np.float32) / np.maximum(_table_brightness_numpy(image), 1.0)
    smooth = cv2.GaussianBlur(ratio, (0, 0), 1.0)
    if float(smooth.min()) > 1.0 - segment.MIN_CONTRAST:
        return None
    mask = (smooth < segment.FOREGROUND_RATIO).astype(np.uint8) * 255
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
    return cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel)


def _signed_area_numpy(points: npt.NDArray[np.float64]) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _centroid_numpy(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    x, y = points[:, 0], points[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = 0.5 * float(cross.sum())
    if abs(area) < 1e-12:
        return points.mean(axis=0)
    cx = float(np.sum((x + np.roll(x, -1)) * cross)) / (6.0 * area)
    cy = float(np.sum((y + np.roll(y, -1)) * cross)) / (6.0 * area)
    return np.array([cx, cy])


def _extent_numpy(points: npt.NDArray[np.float64]) -> float:
    hull = cv2.convexHull(points.astype(np.float32)).reshape(-1, 2).astype(np.float64)
    return float(np.linalg.norm(hull[:, None, :] - hull[None, :, :], axis=2).max())


# -- pictures and contours ------------------------------------------------------------------

PICTURES = [bench_image(bench_outlines(n, k), 7 * n + k) for n in (1, 3, 6) for k in range(4)]
REF = load()


def _pixel_contours(image: npt.NDArray[np.uint8]) -> list[npt.NDArray[np.float64]]:
    mask = _piece_mask_numpy(image)
    assert mask is not None
    return contours.outer_contours(mask)


def _synthetic_contours(seed: int) -> list[npt.NDArray[np.float64]]:
    """Closed contours of 3..60 points, either orientation, off the pixel grid, some
    partly out of the picture."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(12):
        m = int(rng.integers(3, 60))
        t = np.sort(rng.uniform(0.0, 2.0 * np.pi, m)) * (1 if rng.random() < 0.5 else -1)
        r = rng.uniform(5.0, 60.0) * (1.0 + 0.2 * rng.standard_normal(m))
        centre = rng.uniform(-20.0, 420.0, 2)
        out.append(np.c_[centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)])
    return out


# -- the checks -----------------------------------------------------------------------------

@pytest.mark.parametrize("k", range(len(PICTURES)))
def test_refine_all_equals_each_contour_refined_alone(k: int) -> None:
    image = PICTURES[k]
    grey = image.astype(np.float32)
    found = _pixel_contours(image) + _synthetic_contours(k)
    refined = contours.refine_all(found, grey)
    assert len(refined) == len(found)
    for c, r in zip(found, refined, strict=True):
        np.testing.assert_array_equal(r, _refine_edges_numpy(c, grey))
        np.testing.assert_array_equal(contours.refine_edges(c, grey), r)


def test_refine_all_of_nothing_and_of_short_contours() -> None:
    grey = PICTURES[0].astype(np.float32)
    assert contours.refine_all([], grey) == []
    short = np.array([[10.0, 10.0], [12.0, 10.0], [11.0, 12.0]])
    (out,) = contours.refine_all([short], grey)
    assert out is not short and np.array_equal(out, short)


def test_refine_all_splits_the_remap_into_row_chunks(monkeypatch: pytest.MonkeyPatch) -> None:
    image = PICTURES[-1]
    grey = image.astype(np.float32)
    found = _pixel_contours(image)
    whole = contours.refine_all(found, grey)
    monkeypatch.setattr(contours, "_REMAP_ROWS", 37)
    for a, b in zip(whole, contours.refine_all(found, grey), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("k", range(len(PICTURES)))
def test_mask_from_reused_buffers_equals_fresh_arrays(k: int) -> None:
    image = PICTURES[k]
    want = _piece_mask_numpy(image)
    np.testing.assert_array_equal(segment.piece_mask(image), want)
    mask, grey = segment.mask_and_grey(image)
    np.testing.assert_array_equal(mask, want)
    np.testing.assert_array_equal(grey, image.astype(np.float32))
    np.testing.assert_array_equal(segment.table_brightness(image), _table_brightness_numpy(image))


def test_piece_mask_is_the_callers_own_and_each_thread_has_its_buffers() -> None:
    first = segment.piece_mask(PICTURES[0])
    kept = first.copy()
    segment.piece_mask(PICTURES[-1])  # the next picture does not overwrite the first's mask
    np.testing.assert_array_equal(first, kept)
    empty = np.full(PICTURES[0].shape, 180, dtype=np.uint8)
    empty[0, 0] = 179
    assert segment.piece_mask(empty) is None
    results: dict[str, npt.NDArray[np.uint8]] = {}
    worker = threading.Thread(target=lambda: results.update(m=segment.mask_and_grey(PICTURES[5])[0].copy()))
    mine, _ = segment.mask_and_grey(PICTURES[3])
    worker.start()
    worker.join()
    np.testing.assert_array_equal(mine, _piece_mask_numpy(PICTURES[3]))
    np.testing.assert_array_equal(results["m"], _piece_mask_numpy(PICTURES[5]))


def test_shoelace_centroid_and_extent_equal_the_numpy_forms() -> None:
    cal = CameraCalibration.nominal()
    shapes = [cal.pixel_to_table(c) for image in PICTURES[:6] for c in _pixel_contours(image)]
    shapes += _synthetic_contours(99) + REF["contours"][::7]
    for c in shapes:
        assert signed_area(c) == _signed_area_numpy(c)
        np.testing.assert_array_equal(pipeline._centroid(c), _centroid_numpy(c))
        assert pipeline._extent_mm(c) == _extent_numpy(c)
        np.testing.assert_array_equal(ccw(c), c if _signed_area_numpy(c) > 0.0 else c[::-1])


def _random_polygons(seed: int, count: int) -> list[npt.NDArray[np.float64]]:
    """Point clouds in any order, star-shaped rings, rings with a near-collinear vertex,
    rings of a few hundredths of a mm far from the origin, and rings with a near-touch."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        n = int(rng.integers(3, 14))
        t = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
        kind = k % 5
        if kind == 0:
            v = rng.uniform(-10.0, 10.0, (n, 2))
        elif kind == 1:
            r = rng.uniform(0.5, 10.0, n)
            v = np.c_[r * np.cos(t), r * np.sin(t)]
        elif kind == 2:
            v = np.c_[8.0 * np.cos(t), 8.0 * np.sin(t)]
            j = int(rng.integers(n))
            v[j] = (v[j - 1] + v[(j + 1) % n]) / 2.0 + rng.normal(0.0, 0.015, 2)
        elif kind == 3:
            r = rng.uniform(0.01, 0.05, n)
            v = np.c_[r * np.cos(t), r * np.sin(t)] + 300.0
        else:
            v = np.c_[8.0 * np.cos(t), 8.0 * np.sin(t)]
            j = int(rng.integers(n))
            v[j] = v[(j + n // 2) % n] * rng.uniform(0.95, 1.05) + rng.normal(0.0, 0.01, 2)
        out.append(v)
    return out


def test_the_compiled_check_only_passes_ngons_shapely_passes() -> None:
    passed = valid = 0
    for v in _random_polygons(5, 5000):
        fast = plainly_simple(v, 2.0 * MIN_CLEARANCE_MM, 2.0 * COLLINEAR_MM)
        exact = _exact_problem(v)
        assert not (fast and exact is not None), (v.tolist(), exact)
        assert ngon_problem(v) == exact
        passed += fast
        valid += exact is None
    assert passed > 0.6 * valid > 500  # and it does pass most valid ones


def test_the_compiled_check_passes_the_fitted_ngons() -> None:
    vertices = REF["vertices"]
    assert sum(plainly_simple(v, 2.0 * MIN_CLEARANCE_MM, 2.0 * COLLINEAR_MM) for v in vertices) >= 0.99 * len(vertices)
    nan = np.array([[0.0, 0.0], [1.0, np.nan], [0.0, 1.0]])
    assert not plainly_simple(nan, 0.02, 0.02) and ngon_problem(nan) == "non-finite coordinate"


def test_pairwise_sum_and_the_ring_are_numpys_bits() -> None:
    rng = np.random.default_rng(3)
    for n in [*range(300), 1000, 1031, 4096, 10007]:
        a = rng.standard_normal(n) * 10.0 ** rng.integers(-6, 6, n)
        assert pairwise_sum(a) == np.sum(a), n
    special = np.array([0.0, -0.0, 1.5, -2.25, 1e-310, -1e-310, 3e300])
    pts = np.concatenate([np.array([[a, b] for a in special for b in special]), rng.standard_normal((500, 2)) * 100.0])
    z = pts[:, 0] + 1j * pts[:, 1]
    np.testing.assert_array_equal(chords.ring(pts).view(np.int64), np.concatenate([z, z]).view(np.int64))


def test_the_border_test_equals_the_numpy_form() -> None:
    cal = CameraCalibration.nominal()
    for image in PICTURES:
        for c in _pixel_contours(image) + _synthetic_contours(int(image[0, 0])):
            u, v = c[:, 0], c[:, 1]
            want = bool(u.min() <= 0 or v.min() <= 0 or u.max() >= cal.width_px - 1 or v.max() >= cal.height_px - 1)
            assert pipeline._touches_border(c, cal) == want


def test_the_extent_test_is_the_hull_s_answer() -> None:
    cal = CameraCalibration.nominal()
    shapes = [cal.pixel_to_table(c) for image in PICTURES for c in _pixel_contours(image)]
    shapes += _synthetic_contours(7) + REF["contours"][::5]
    for c in shapes:
        extent = _extent_numpy(c)
        box = float(np.hypot(*np.ptp(c, axis=0)))
        for limit in (extent, np.nextafter(extent, 0.0), extent + 1e-4, box - 1e-3, box + 1e-3, 50.0, 90.0):
            assert pipeline._wider_than(c, float(limit)) == (extent > limit)
