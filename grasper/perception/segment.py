"""Image -> binary piece mask: lighting normalisation, threshold, morphology.

Pieces are dark on a light table.  The table's brightness under uneven lighting is
estimated by a grey-level closing (max then min filter) at quarter resolution with a
window wider than any piece, so the pieces vanish from it; the image divided by it is
~1 on the table everywhere.  A pixel belongs to a piece where that ratio is below
``FOREGROUND_RATIO``.  The mask is only used to *find* pieces: edge positions are
refined on the grey levels afterwards (:mod:`grasper.perception.contours`), so the
threshold does not bias the outline.
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

__all__ = [
    "FOREGROUND_RATIO",
    "MIN_CONTRAST",
    "BACKGROUND_WINDOW_PX",
    "table_brightness",
    "piece_mask",
]

FOREGROUND_RATIO = 0.8  # dimensionless: piece where image / table brightness < this
MIN_CONTRAST = 0.25  # dimensionless: darkest pixel must be this far below the table
BACKGROUND_WINDOW_PX = 168  # px (~100 mm at 0.6 mm/px): wider than the largest piece
_REDUCE = 4  # background is estimated at 1/_REDUCE resolution


def table_brightness(image: npt.NDArray[np.uint8]) -> npt.NDArray[np.float32]:
    """Estimate the table's brightness under the lighting, (H,W) float32 grey levels.

    Args:
        image: (H,W) uint8 picture, pieces darker than the table.

    Returns:
        (H,W) float32 smooth estimate of what the table alone would look like.
    """
    h, w = image.shape
    small = cv2.resize(
        image.astype(np.float32),
        (max(1, w // _REDUCE), max(1, h // _REDUCE)),
        interpolation=cv2.INTER_AREA,
    )
    k = max(3, (BACKGROUND_WINDOW_PX // _REDUCE) | 1)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (k, k))
    closed = cv2.morphologyEx(small, cv2.MORPH_CLOSE, kernel, borderType=cv2.BORDER_REFLECT)
    closed = cv2.GaussianBlur(closed, (0, 0), k / 4.0, borderType=cv2.BORDER_REFLECT)
    return cv2.resize(closed, (w, h), interpolation=cv2.INTER_LINEAR)


def piece_mask(image: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8] | None:
    """Binary mask of the pieces, or None when nothing in view is dark enough.

    Args:
        image: (H,W) uint8 picture, pieces darker than the table.

    Returns:
        (H,W) uint8 mask (255 = piece), or None when no pixel is at least
        ``MIN_CONTRAST`` darker than the table (an empty workspace).
    """
    ratio = image.astype(np.float32) / np.maximum(table_brightness(image), 1.0)
    smooth = cv2.GaussianBlur(ratio, (0, 0), 1.0)
    if float(smooth.min()) > 1.0 - MIN_CONTRAST:
        return None
    mask = (smooth < FOREGROUND_RATIO).astype(np.uint8) * 255
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
    return cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel)
