"""Malformed images raise PerceptionError with a clear message; bad arguments ValueError."""

from __future__ import annotations

import numpy as np
import pytest

from grasper.calibration import CameraCalibration
from grasper.perception import PerceptionError, perceive

CAL = CameraCalibration.nominal()
_NAN = np.full((400, 400), 100.0)
_NAN[3, 4] = np.nan


@pytest.mark.parametrize(
    ("image", "message"),
    [
        ([[0, 1], [2, 3]], "image must be a numpy array, got list"),
        (np.zeros((0, 0), np.uint8), "image is empty (shape (0, 0))"),
        (_NAN, "image contains NaN values"),
        (np.full((400, 400), 0.5), "image dtype must be uint8 (8-bit grayscale), got float64"),
        (np.zeros((400, 400), np.uint16) + np.arange(400, dtype=np.uint16),
         "image dtype must be uint8 (8-bit grayscale), got uint16"),
        (np.zeros((400, 400, 3), np.uint8), "image must be 2-D grayscale (H, W), got shape (400, 400, 3)"),
        (np.arange(300 * 400).reshape(300, 400).astype(np.uint8),
         "image shape (300, 400) does not match the calibration's (400, 400)"),
        (np.full((400, 400), 128, np.uint8), "image is uniform (every pixel 128): no picture was taken"),
    ],
)
def test_malformed_images(image: object, message: str) -> None:
    with pytest.raises(PerceptionError) as err:
        perceive(image, CAL)  # type: ignore[arg-type]
    assert str(err.value) == message


def test_perception_error_is_a_grasper_error_when_available() -> None:
    from grasper.errors import GrasperError  # no skip: grasper/errors.py exists

    assert issubclass(PerceptionError, GrasperError)


@pytest.mark.parametrize("limit", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_limit(limit: float) -> None:
    image = np.full((400, 400), 180, np.uint8)
    image[0, 0] = 0
    with pytest.raises(ValueError, match="hausdorff_limit_mm must be finite and positive"):
        perceive(image, CAL, hausdorff_limit_mm=limit)


def test_wrong_calibration_type() -> None:
    with pytest.raises(TypeError, match="calibration must be a CameraCalibration, got dict"):
        perceive(np.zeros((400, 400), np.uint8), {})  # type: ignore[arg-type]
