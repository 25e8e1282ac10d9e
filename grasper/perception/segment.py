"""Image -> binary piece mask: lighting normalisation, threshold, morphology.

Pieces are dark on a light table.  The table's brightness under uneven lighting is
estimated by a grey-level closing (max then min filter) at quarter resolution with a
window wider than any piece, so the pieces vanish from it; the image divided by it is
~1 on the table everywhere.  A pixel belongs to a piece where that ratio is below
``FOREGROUND_RATIO``.  The mask is only used to *find* pieces: edge positions are
refined on the grey levels afterwards (:mod:`grasper.perception.contours`), so the
threshold does not bias the outline.  The picture-sized arrays are buffers reused from
one picture to the next (:func:`mask_and_grey`; :func:`piece_mask` hands out a copy).
"""

from __future__ import annotations

import threading

import cv2
import numpy as np
import numpy.typing as npt

__all__ = [
    "FOREGROUND_RATIO",
    "MIN_CONTRAST",
    "BACKGROUND_WINDOW_PX",
    "table_brightness",
    "piece_mask",
    "mask_and_grey",
]

FOREGROUND_RATIO = 0.8  # dimensionless: piece where image / table brightness < this
MIN_CONTRAST = 0.25  # dimensionless: darkest pixel must be this far below the table
BACKGROUND_WINDOW_PX = 168  # px (~100 mm at 0.6 mm/px): wider than the largest piece
_REDUCE = 4  # background is estimated at 1/_REDUCE resolution


class _Workspace(threading.local):
    """Image-sized buffers reused from one picture to the next (one set a thread).

    Fresh arrays of a picture's size cost more than the arithmetic on them: freed, they
    go back to the system, and the next picture's are page-faulted in again (about 600
    faults a picture, ~2 ms on a loaded 2-core machine).  The operations are the same
    ones, writing into these buffers (``out=``, ``dst=``), so the numbers are too."""

    shape: tuple[int, int] | None = None

    def ready(self, shape: tuple[int, int]) -> _Workspace:
        if self.shape != shape:
            self.grey, self.table, self.floor, self.ratio, self.smooth = (
                np.empty(shape, dtype=np.float32) for _ in range(5))
            self.below = np.empty(shape, dtype=np.bool_)
            self.raw, self.opened, self.mask = (np.empty(shape, dtype=np.uint8) for _ in range(3))
            self.shape = shape
        return self


_WORK = _Workspace()


def table_brightness(image: npt.NDArray[np.uint8]) -> npt.NDArray[np.float32]:
    """Estimate the table's brightness under the lighting, (H,W) float32 grey levels.

    Args:
        image: (H,W) uint8 picture, pieces darker than the table.

    Returns:
        (H,W) float32 smooth estimate of what the table alone would look like.
    """
    return _table_brightness(image.astype(np.float32), np.empty(image.shape, dtype=np.float32))


def _table_brightness(grey: npt.NDArray[np.float32], out: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
    """:func:`table_brightness` of the picture as float32 grey levels, into `out`."""
    h, w = grey.shape
    small = cv2.resize(grey, (max(1, w // _REDUCE), max(1, h // _REDUCE)), interpolation=cv2.INTER_AREA)
    k = max(3, (BACKGROUND_WINDOW_PX // _REDUCE) | 1)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (k, k))
    closed = cv2.morphologyEx(small, cv2.MORPH_CLOSE, kernel, borderType=cv2.BORDER_REFLECT)
    closed = cv2.GaussianBlur(closed, (0, 0), k / 4.0, borderType=cv2.BORDER_REFLECT)
    return cv2.resize(closed, (w, h), dst=out, interpolation=cv2.INTER_LINEAR)


def piece_mask(image: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8] | None:
    """Binary mask of the pieces, or None when nothing in view is dark enough.

    Args:
        image: (H,W) uint8 picture, pieces darker than the table.

    Returns:
        (H,W) uint8 mask (255 = piece), or None when no pixel is at least
        ``MIN_CONTRAST`` darker than the table (an empty workspace).
    """
    mask, _ = mask_and_grey(image)
    return None if mask is None else mask.copy()


def mask_and_grey(
    image: npt.NDArray[np.uint8],
) -> tuple[npt.NDArray[np.uint8] | None, npt.NDArray[np.float32]]:
    """:func:`piece_mask` and the picture as float32 grey levels, both in this thread's
    reused buffers: valid until its next call (copy what is to be kept)."""
    ws = _WORK.ready(image.shape)
    np.copyto(ws.grey, image, casting="unsafe")  # image.astype(np.float32)
    cv2.max(_table_brightness(ws.grey, ws.table), 1.0, dst=ws.floor)  # np.maximum(., 1.0): finite values
    np.divide(ws.grey, ws.floor, out=ws.ratio)
    smooth = cv2.GaussianBlur(ws.ratio, (0, 0), 1.0, dst=ws.smooth)
    if float(smooth.min()) > 1.0 - MIN_CONTRAST:
        return None, ws.grey
    np.less(smooth, FOREGROUND_RATIO, out=ws.below)
    np.multiply(ws.below.view(np.uint8), 255, out=ws.raw)  # (smooth < ratio).astype(np.uint8) * 255
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    cv2.morphologyEx(ws.raw, cv2.MORPH_OPEN, kernel, dst=ws.opened)
    return cv2.morphologyEx(ws.opened, cv2.MORPH_CLOSE, kernel, dst=ws.mask), ws.grey
