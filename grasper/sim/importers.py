"""A user's own pieces: PNG silhouettes and JSON polygon files, scaled to a size.

* **PNG**: one piece per image, either polarity (dark piece on light ground or the
  reverse: the ground is the level of the image border).  Otsu threshold, the piece's
  outer contour, polygon approximation to 0.3 % of the perimeter, image y flipped so
  the outline is counter-clockwise in the table frame.  What a piece outline cannot
  represent is refused with the piece's name (:func:`silhouette_problems`): a border
  that is not all ground (a piece cut off by the edge, or the polarity ambiguous),
  noise (many blobs, none of them most of the foreground), several pieces, holes.
  Specks and pinholes under 0.5 % of the piece's area are dropped with a warning.
* **JSON**: ``{"name": "...", "outline": [[x, y], ...]}`` (``"vertices"`` or
  ``"polygon"`` also accepted, or a bare list of points), any units: 3 to 10,000
  finite points of magnitude at most 1e9.

Both are scaled so the longest side (of the minimum rotated rectangle) is `size_mm`
(default 60 mm, design.md section 4) and validated: a piece that cannot fit the 90 mm
gripper along any direction raises :class:`PieceRejectedError` naming it.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from grasper.sim.errors import PieceRejectedError
from grasper.sim.pieces import PieceShape, scale_to_size
from grasper.sim.shapes import PIECE_SETS, piece_set

__all__ = ["DEFAULT_SIZE_MM", "piece_from_png", "piece_from_json", "load_piece_dir", "load_pieces",
           "silhouette_outline", "silhouette_problems"]

DEFAULT_SIZE_MM = 60.0  # longest side of an imported piece
_APPROX_FRACTION = 0.003  # polygon approximation tolerance, fraction of the contour perimeter
_MIN_CONTOUR_PX = 50.0  # smallest silhouette area accepted, px^2
_SPECK_FRACTION = 0.005  # blobs and holes smaller than this fraction of the piece are dropped (warned)
_NOISE_BLOBS = 20  # this many blobs besides the piece ...
_NOISE_SHARE = 0.5  # ... or a largest blob under this share of the foreground: noise
_MAX_PIXELS = 4096 * 4096  # largest silhouette image read
_MAX_JSON_BYTES = 10_000_000  # largest polygon file read
_MAX_POINTS = 10_000  # most outline points
_MAX_COORD = 1e9  # largest coordinate magnitude, any unit

logger = logging.getLogger(__name__)


def _reject(name: str, why: str) -> PieceRejectedError:
    return PieceRejectedError(f"piece {name!r}: {why}")


def _ground_mask(image: npt.NDArray[np.uint8], name: str) -> npt.NDArray[np.uint8]:
    """The foreground (255) of a grey image whose border must be all ground, either polarity."""
    if int(image.min()) == int(image.max()):
        raise _reject(name, f"the image is uniform (every pixel {int(image.min())}): no silhouette")
    _, mask = cv2.threshold(image, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    border = np.concatenate([mask[0], mask[-1], mask[:, 0], mask[:, -1]]) > 0
    light = float(np.mean(border))
    if 0.0 < light < 1.0:
        share = 100.0 * min(light, 1.0 - light)
        raise _reject(name, f"{share:.1f}% of the image border is not the ground's level: the piece "
                            "touches the edge or the polarity is ambiguous; leave ground all around it")
    return cv2.bitwise_not(mask) if light == 1.0 else mask


def silhouette_problems(mask: npt.NDArray[np.uint8], name: str) -> npt.NDArray[np.uint8]:
    """The piece's own blob of a foreground mask, or PieceRejectedError saying what it cannot be.

    Refused: noise (many blobs, or none with most of the foreground), several blobs
    (a second one of at least 0.5 % of the largest), holes (of at least 0.5 % of its
    area).  Smaller specks and pinholes are dropped with a warning naming the piece.
    """
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    areas = stats[1:, cv2.CC_STAT_AREA].astype(np.int64)
    if len(areas) == 0:
        raise _reject(name, "no silhouette found in the image")
    order = np.argsort(areas)[::-1]
    big = int(areas[order[0]])
    share = big / int(areas.sum())
    if len(areas) - 1 >= _NOISE_BLOBS or share < _NOISE_SHARE:
        raise _reject(name, f"the image looks like noise: {len(areas)} blobs, the largest {100 * share:.0f}% "
                            "of the foreground; a silhouette is one solid blob on plain ground")
    if big < _MIN_CONTOUR_PX:
        raise _reject(name, "silhouette is too small")
    others = areas[order[1:]]
    if len(others) and others[0] >= _SPECK_FRACTION * big:
        raise _reject(name, f"{1 + int(np.sum(others >= _SPECK_FRACTION * big))} separate blobs (the second "
                            f"{int(others[0])} px^2, the piece {big} px^2): one piece per image")
    if len(others):
        logger.warning("piece %r: dropped %d speck(s) of at most %d px^2 beside the silhouette",
                       name, len(others), int(others[0]))
    piece = np.where(labels == 1 + order[0], 255, 0).astype(np.uint8)
    return _without_pinholes(piece, big, name)


def _without_pinholes(piece: npt.NDArray[np.uint8], area: int, name: str) -> npt.NDArray[np.uint8]:
    contours, hierarchy = cv2.findContours(piece, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_NONE)
    holes = [c for c, h in zip(contours, hierarchy[0], strict=True) if h[3] >= 0]
    sizes = sorted((float(cv2.contourArea(c)) for c in holes), reverse=True)
    if sizes and sizes[0] >= _SPECK_FRACTION * area:
        raise _reject(name, f"the silhouette has {sum(a >= _SPECK_FRACTION * area for a in sizes)} hole(s), "
                            f"the largest {sizes[0]:.0f} px^2 ({100 * sizes[0] / area:.1f}% of its area): "
                            "a piece is a simple outline without holes")
    if sizes:
        logger.warning("piece %r: filled %d pinhole(s) of at most %.0f px^2", name, len(sizes), sizes[0])
    return piece


def silhouette_outline(image: npt.NDArray[np.uint8], name: str) -> npt.NDArray[np.float64]:
    """Outline (N, 2) in pixels, y up, of the one piece of a grey image, either polarity.

    Raises:
        PieceRejectedError: naming the piece, for what an outline cannot represent.
    """
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    piece = silhouette_problems(_ground_mask(image, name), name)
    contours, _ = cv2.findContours(piece, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    c = max(contours, key=cv2.contourArea)
    approx = cv2.approxPolyDP(c, _APPROX_FRACTION * cv2.arcLength(c, True), True)
    xy = approx.reshape(-1, 2).astype(np.float64)
    xy[:, 1] = -xy[:, 1]  # image rows grow downwards
    return xy


def _png_pixels(path: Path) -> int | None:
    """Width x height from a PNG header (None if it is not one): big images are refused unread."""
    try:
        with open(path, "rb") as f:
            head = f.read(24)
    except OSError:
        return None
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return int.from_bytes(head[16:20], "big") * int.from_bytes(head[20:24], "big")


def piece_from_png(path: str | Path, size_mm: float = DEFAULT_SIZE_MM) -> PieceShape:
    """A piece from a silhouette image; its name is the file stem."""
    p = Path(path)
    pixels = _png_pixels(p)
    if pixels is not None and pixels > _MAX_PIXELS:
        raise _reject(p.stem, f"the image has {pixels} pixels, more than the {_MAX_PIXELS} read")
    level = cv2.utils.logging.getLogLevel()
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)  # a broken file: our message only
    try:
        image = cv2.imread(str(p), cv2.IMREAD_GRAYSCALE)
    finally:
        cv2.utils.logging.setLogLevel(level)
    if image is None:
        raise _reject(p.stem, f"cannot read image {str(p)!r}")
    return scale_to_size(p.stem, silhouette_outline(image, p.stem), size_mm)


def _points(pts: Any, name: str) -> npt.NDArray[np.float64]:
    if not isinstance(pts, list) or not 3 <= len(pts) <= _MAX_POINTS:
        raise _reject(name, f"the outline must be a list of 3 to {_MAX_POINTS} [x, y] points")
    if not all(isinstance(q, list) and len(q) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                            for v in q) for q in pts):
        raise _reject(name, "the outline is not a list of [x, y] number pairs")
    try:
        xy = np.asarray(pts, dtype=np.float64)
    except OverflowError:  # an integer beyond any float
        raise _reject(name, f"outline coordinates must be finite and at most {_MAX_COORD:g}") from None
    if not np.isfinite(xy).all() or float(np.abs(xy).max()) > _MAX_COORD:
        raise _reject(name, f"outline coordinates must be finite and at most {_MAX_COORD:g}")
    return xy


def piece_from_json(path: str | Path, size_mm: float = DEFAULT_SIZE_MM) -> PieceShape:
    """A piece from a JSON polygon file; named by its ``"name"`` field or the file stem."""
    p = Path(path)
    try:
        if p.stat().st_size > _MAX_JSON_BYTES:
            raise _reject(p.stem, f"{str(p)!r} is larger than {_MAX_JSON_BYTES} bytes")
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as err:
        raise _reject(p.stem, f"cannot read {str(p)!r}: {err}") from err
    name = p.stem
    if isinstance(doc, dict):
        if "name" in doc:
            if not isinstance(doc["name"], str) or not 0 < len(doc["name"]) <= 100:
                raise _reject(name, "the \"name\" field must be a text of 1 to 100 characters")
            name = doc["name"]
        pts = next((doc[k] for k in ("outline", "vertices", "polygon") if k in doc), None)
    else:
        pts = doc
    if pts is None:
        raise _reject(name, f"no 'outline' list in {str(p)!r}")
    return scale_to_size(name, _points(pts, name), size_mm)


def load_piece_dir(folder: str | Path, size_mm: float = DEFAULT_SIZE_MM) -> tuple[PieceShape, ...]:
    """Every ``*.png`` and ``*.json`` in `folder`, sorted by file name."""
    root = Path(folder)
    if not root.is_dir():
        raise ValueError(f"`folder` must be a directory, got {str(root)!r}")
    files = sorted(f for f in root.iterdir() if f.suffix.lower() in (".png", ".json"))
    if not files:
        raise PieceRejectedError(f"no .png or .json pieces in {str(root)!r}")
    return tuple(
        piece_from_png(f, size_mm) if f.suffix.lower() == ".png" else piece_from_json(f, size_mm)
        for f in files
    )


def load_pieces(spec: str | Path, size_mm: float = DEFAULT_SIZE_MM) -> tuple[PieceShape, ...]:
    """``"train"``, ``"heldout"``, ``"complex"`` or a folder of PNG/JSON pieces (the CLI's ``--pieces``)."""
    if str(spec) in PIECE_SETS:
        return piece_set(str(spec))
    return load_piece_dir(spec, size_mm)
