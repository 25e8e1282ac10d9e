"""Checks on the image handed to perception: shape, dtype, content."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from grasper.calibration import CameraCalibration
from grasper.perception.errors import PerceptionError

__all__ = ["checked_image"]


def checked_image(image: object, calibration: CameraCalibration) -> npt.NDArray[np.uint8]:
    """Return ``image`` as a (H,W) uint8 array or raise PerceptionError saying why.

    Args:
        image: The camera picture: a (H,W) uint8 grayscale array whose size matches the
            calibration's ``(height_px, width_px)``.
        calibration: The calibration the picture is to be read with.

    Returns:
        The same array (not copied).

    Raises:
        PerceptionError: Not an array, NaN values, wrong dtype, wrong shape, empty, or
            every pixel the same value (lens cap on, grabber not connected).
        TypeError: ``calibration`` is not a CameraCalibration.

    >>> cal = CameraCalibration.nominal()
    >>> try:
    ...     checked_image(np.zeros((2, 2), np.uint8), cal)
    ... except PerceptionError as err:
    ...     print(err)
    image shape (2, 2) does not match the calibration's (400, 400)
    """
    if not isinstance(calibration, CameraCalibration):
        raise TypeError(f"calibration must be a CameraCalibration, got {type(calibration).__name__}")
    if not isinstance(image, np.ndarray):
        raise PerceptionError(f"image must be a numpy array, got {type(image).__name__}")
    if image.size == 0:
        raise PerceptionError(f"image is empty (shape {image.shape})")
    if np.issubdtype(image.dtype, np.floating) and np.isnan(image).any():
        raise PerceptionError("image contains NaN values")
    if image.dtype != np.uint8:
        raise PerceptionError(f"image dtype must be uint8 (8-bit grayscale), got {image.dtype}")
    if image.ndim != 2:
        raise PerceptionError(f"image must be 2-D grayscale (H, W), got shape {image.shape}")
    expected = (calibration.height_px, calibration.width_px)
    if image.shape != expected:
        raise PerceptionError(
            f"image shape {image.shape} does not match the calibration's {expected}"
        )
    if int(image.min()) == int(image.max()):
        raise PerceptionError(
            f"image is uniform (every pixel {int(image.min())}): no picture was taken"
        )
    return image
