"""A user's own pieces: PNG silhouettes and JSON polygon files, scaled to a size.

* **PNG**: one piece per image, either polarity (dark piece on light ground or the
  reverse: the ground is whichever level covers most of the image border).  Otsu
  threshold, largest outer contour, polygon approximation to 0.3 % of the perimeter,
  image y flipped so the outline is counter-clockwise in the table frame.
* **JSON**: ``{"name": "...", "outline": [[x, y], ...]}`` (``"vertices"`` or
  ``"polygon"`` also accepted, or a bare list of points), any units.

Both are scaled so the longest side (of the minimum rotated rectangle) is `size_mm`
(default 60 mm, design.md section 4) and validated: a piece that cannot fit the 90 mm
gripper along any direction raises :class:`PieceRejectedError` naming it.
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from grasper.sim.errors import PieceRejectedError
from grasper.sim.pieces import PieceShape, scale_to_size
from grasper.sim.shapes import piece_set

__all__ = ["DEFAULT_SIZE_MM", "piece_from_png", "piece_from_json", "load_piece_dir", "load_pieces"]

DEFAULT_SIZE_MM = 60.0  # longest side of an imported piece
_APPROX_FRACTION = 0.003  # polygon approximation tolerance, fraction of the contour perimeter
_MIN_CONTOUR_PX = 50.0  # smallest silhouette area accepted, px^2


def silhouette_outline(image: npt.NDArray[np.uint8], name: str) -> npt.NDArray[np.float64]:
    """Outline (N, 2) in pixels, y up, of the largest blob of a grey image, either polarity."""
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    _, mask = cv2.threshold(image, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    border = np.concatenate([mask[0], mask[-1], mask[:, 0], mask[:, -1]])
    if np.mean(border > 0) > 0.5:  # ground is white: the piece is dark
        mask = cv2.bitwise_not(mask)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        raise PieceRejectedError(f"piece {name!r}: no silhouette found in the image")
    c = max(contours, key=cv2.contourArea)
    if cv2.contourArea(c) < _MIN_CONTOUR_PX:
        raise PieceRejectedError(f"piece {name!r}: silhouette is too small")
    approx = cv2.approxPolyDP(c, _APPROX_FRACTION * cv2.arcLength(c, True), True)
    xy = approx.reshape(-1, 2).astype(np.float64)
    xy[:, 1] = -xy[:, 1]  # image rows grow downwards
    return xy


def piece_from_png(path: str | Path, size_mm: float = DEFAULT_SIZE_MM) -> PieceShape:
    """A piece from a silhouette image; its name is the file stem."""
    p = Path(path)
    image = cv2.imread(str(p), cv2.IMREAD_GRAYSCALE)
    if image is None:
        raise PieceRejectedError(f"piece {p.stem!r}: cannot read image {str(p)!r}")
    return scale_to_size(p.stem, silhouette_outline(image, p.stem), size_mm)


def piece_from_json(path: str | Path, size_mm: float = DEFAULT_SIZE_MM) -> PieceShape:
    """A piece from a JSON polygon file; named by its ``"name"`` field or the file stem."""
    p = Path(path)
    try:
        doc = json.loads(p.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise PieceRejectedError(f"piece {p.stem!r}: cannot read {str(p)!r}: {err}") from err
    name = p.stem
    if isinstance(doc, dict):
        name = str(doc.get("name", name))
        pts = next((doc[k] for k in ("outline", "vertices", "polygon") if k in doc), None)
    else:
        pts = doc
    if pts is None:
        raise PieceRejectedError(f"piece {name!r}: no 'outline' list in {str(p)!r}")
    try:
        xy = np.asarray(pts, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise PieceRejectedError(f"piece {name!r}: outline is not a list of [x, y]") from err
    return scale_to_size(name, xy, size_mm)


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
    """``"train"``, ``"heldout"`` or a folder of PNG/JSON pieces (the CLI's ``--pieces``)."""
    if str(spec) in ("train", "heldout"):
        return piece_set(str(spec))
    return load_piece_dir(spec, size_mm)
