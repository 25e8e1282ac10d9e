"""The simulated overhead camera: determinism, documented calibration errors, honest edges."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from grasper.calibration import CameraCalibration
from grasper.sim.camera import CameraNoise, OverheadCamera
from grasper.workcell import WORKSPACE_CENTER_MM

CX, CY = WORKSPACE_CENTER_MM
SQUARE = np.array([[CX - 20, CY - 15], [CX + 25, CY - 15], [CX + 25, CY + 20], [CX - 20, CY + 20]])
TRIANGLE = np.array([[CX - 80, CY + 40], [CX - 40, CY + 45], [CX - 60, CY + 85]])


def test_same_seed_same_pictures() -> None:
    a, b = OverheadCamera(11), OverheadCamera(11)
    for _ in range(2):  # the n-th captures agree
        img_a, cal_a = a.capture([SQUARE, TRIANGLE])
        img_b, cal_b = b.capture([SQUARE, TRIANGLE])
        assert np.array_equal(img_a, img_b) and cal_a == cal_b


def test_different_seed_different_noise_and_errors() -> None:
    a, b = OverheadCamera(11), OverheadCamera(12)
    assert a.errors != b.errors
    assert not np.array_equal(a.capture([SQUARE])[0], b.capture([SQUARE])[0])


def test_each_capture_has_fresh_pixel_noise_but_the_same_workcell() -> None:
    cam = OverheadCamera(3)
    workcell = cam.true_calibration
    first, _ = cam.capture([SQUARE])
    second, _ = cam.capture([SQUARE])
    diff = first.astype(int) - second.astype(int)
    assert np.count_nonzero(diff) > 0.5 * diff.size  # noise of sigma 3 grey levels
    assert abs(diff.mean()) < 1.0 and 3.0 < diff[:50, :50].std() < 6.0  # sqrt(2) * 3
    assert cam.true_calibration == workcell == OverheadCamera(3).true_calibration  # fixed per workcell
    assert workcell != OverheadCamera(4).true_calibration


def test_returns_the_nominal_calibration_and_a_uint8_image() -> None:
    cam = OverheadCamera(5)
    image, cal = cam.capture([SQUARE])
    assert cal == CameraCalibration.nominal() == cam.nominal_calibration
    assert image.dtype == np.uint8 and image.shape == (cal.height_px, cal.width_px)
    assert cam.true_calibration != cal


def test_true_calibration_differs_by_the_documented_magnitudes() -> None:
    noise = CameraNoise()
    errors = [OverheadCamera(seed).errors for seed in range(400)]
    dx = np.array([e.dx_mm for e in errors] + [e.dy_mm for e in errors])
    rot = np.array([e.dyaw_deg for e in errors])
    scale = np.array([e.scale - 1.0 for e in errors])
    for values, sigma, bound in (
        (dx, noise.offset_sigma_mm, noise.offset_bound_mm),
        (rot, noise.rotation_sigma_deg, noise.rotation_bound_deg),
        (scale, noise.scale_sigma, noise.scale_bound),
    ):
        assert np.abs(values).max() <= bound + 1e-12
        assert values.std() == pytest.approx(sigma, rel=0.15)  # truncated at 2.5 sigma: ~0.97
        assert abs(values.mean()) < 0.15 * sigma
    # a plan relying on the exact sensed position is off by ~1 mm: most workcells are
    offsets = []
    for seed in range(100):
        cam = OverheadCamera(seed)
        seen = cam.nominal_calibration.pixel_to_table(cam.true_calibration.table_to_pixel(SQUARE))
        offsets.append(np.linalg.norm(seen - SQUARE, axis=1).max())
    assert 0.8 < float(np.median(offsets)) < 3.0


def test_true_calibration_is_the_nominal_with_the_drawn_errors() -> None:
    cam = OverheadCamera(8)
    e = cam.errors
    expected = CameraCalibration.nominal().with_errors(
        dx_mm=e.dx_mm, dy_mm=e.dy_mm, dyaw_deg=e.dyaw_deg, scale=e.scale
    )
    assert cam.true_calibration == expected


QUIET = CameraNoise(blur_sigma_px=0.0, noise_sigma_grey=0.0, lighting_gradient=0.0, vignetting=0.0)


@pytest.mark.parametrize("shift_px", [0.0, 0.25, 0.5, 0.8])
def test_anti_aliased_edges_encode_sub_pixel_position(shift_px: float) -> None:
    """Without noise the darkness of the picture is the piece's area in pixels and its
    centroid the piece's, to a small fraction of a pixel, wherever the edges fall."""
    cam = OverheadCamera(2, QUIET)
    true = cam.true_calibration
    piece = SQUARE + [shift_px * 0.6, 0.0]
    image, _ = cam.capture([piece], thickness_mm=0.0)
    grey = dataclasses.replace(QUIET)
    # the piece grey is drawn per capture: read it from the centre of the piece
    u, v = true.table_to_pixel(piece.mean(axis=0, keepdims=True))[0]
    piece_grey = float(image[int(round(v)), int(round(u))])
    cover = (grey.table_grey - image.astype(np.float64)) / (grey.table_grey - piece_grey)
    px = true.table_to_pixel(piece)
    x, y = px[:, 0], px[:, 1]
    area_px = 0.5 * abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    assert cover.sum() == pytest.approx(area_px, rel=0.01)
    vv, uu = np.mgrid[0 : image.shape[0], 0 : image.shape[1]]
    centroid = np.array([(cover * uu).sum(), (cover * vv).sum()]) / cover.sum()
    expected = true.table_to_pixel(piece.mean(axis=0, keepdims=True))[0]
    assert np.abs(centroid - expected).max() < 0.05


def test_piece_tops_are_seen_with_parallax() -> None:
    """A 6 mm thick piece far from the optical axis looks larger than a flat one."""
    cam = OverheadCamera(2, QUIET)
    corner = SQUARE + [70.0, 70.0]
    flat, _ = cam.capture([corner], thickness_mm=0.0)
    thick, _ = cam.capture([corner], thickness_mm=6.0)
    assert int((thick < 120).sum()) > int((flat < 120).sum()) + 20


def test_pieces_are_darker_than_the_lit_table() -> None:
    cam = OverheadCamera(9)
    image, cal = cam.capture([SQUARE])
    u, v = cal.table_to_pixel(SQUARE.mean(axis=0, keepdims=True))[0].round().astype(int)
    assert image[v, u] < 120 and np.median(image) > 140


@pytest.mark.parametrize(
    ("outline", "message"),
    [
        (np.zeros((2, 2)), r"outlines_mm\[0\] must be a finite \(N>=3, 2\) array, got shape \(2, 2\)"),
        (np.zeros((4, 3)), r"outlines_mm\[0\] must be a finite \(N>=3, 2\) array, got shape \(4, 3\)"),
        (np.full((4, 2), np.nan), r"outlines_mm\[0\] must be a finite"),
    ],
)
def test_bad_outlines(outline: np.ndarray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        OverheadCamera(1).capture([outline])


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("offset_sigma_mm", -1.0, "offset_sigma_mm must be finite and >= 0, got -1.0"),
        ("blur_sigma_px", float("nan"), "blur_sigma_px must be finite and >= 0, got nan"),
        ("piece_grey_min", 200.0, "need 0 <= piece_grey_min <= piece_grey_max <= 255"),
        ("supersampling", 0, "supersampling must be an int in 1..8, got 0"),
    ],
)
def test_camera_noise_validates(field: str, value: float, message: str) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        CameraNoise(**{field: value})


def test_seed_must_be_an_int() -> None:
    with pytest.raises(TypeError, match="seed must be an int, got 1.5"):
        OverheadCamera(1.5)  # type: ignore[arg-type]
