"""argparse types of the `grasper` command line: every argument is checked where it is parsed.

Each type returns the parsed value or raises :class:`argparse.ArgumentTypeError`, which
argparse turns into ``grasper <command>: error: argument --x: <message>`` and exit
status 2, never a traceback.  Paths are checked for what they are (a folder where a
folder is wanted, no folder, device or symbolic link where a file is written); whether
an output may be written there at all is checked again, with the KB folder known,
before the first trial (:func:`grasper.experiment.check_outputs`).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from pathlib import Path

from grasper.paths import file_kind

__all__ = ["count", "seed", "index", "workers", "workcells", "piece_size_mm", "folder", "pieces", "kb_folder",
           "output_file", "json_file", "port", "ray_address", "seed_list", "choice_list", "piece_sets",
           "MAX_TRIALS", "MIN_PIECE_MM", "MAX_PIECE_MM", "CLUTTER", "BASELINES", "SWEEP_METHODS"]

MAX_TRIALS = 100_000  # trials of one run (a 60-trial run takes about a minute)
MAX_SEED = 2**31 - 1  # seeds go to numpy and MuJoCo
MAX_WORKERS = 256  # worker processes of compare / bench
MIN_PIECE_MM = 10.0  # smallest longest side of an imported piece (the pads are 20 mm wide)
MAX_PIECE_MM = 150.0  # largest; a piece must still fit the 90 mm gripper across
CLUTTER = ("none", "low", "high")
BASELINES = ("guaranteed", "montecarlo", "tabular")
SWEEP_METHODS = ("grasper", "fixed") + BASELINES  # `grasper sweep --methods`


def _error(message: str) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(message)


def _int_in(text: str, low: int, high: int, what: str) -> int:
    try:
        value = int(text.strip(), 10)
    except ValueError:
        raise _error(f"expected {what}, got {text!r}") from None
    if not low <= value <= high:
        raise _error(f"expected {what}, got {value}")
    return value


def count(text: str) -> int:
    """A number of trials: 1 .. MAX_TRIALS."""
    return _int_in(text, 1, MAX_TRIALS, f"a whole number of trials from 1 to {MAX_TRIALS}")


def seed(text: str) -> int:
    """A seed: 0 .. 2**31 - 1."""
    return _int_in(text, 0, MAX_SEED, f"a seed from 0 to {MAX_SEED}")


def index(text: str) -> int:
    """A scene index: 0 .. MAX_TRIALS."""
    return _int_in(text, 0, MAX_TRIALS, f"a scene index from 0 to {MAX_TRIALS}")


def workers(text: str) -> int:
    """Worker processes: 0 (one per core) .. MAX_WORKERS."""
    return _int_in(text, 0, MAX_WORKERS, f"a number of workers from 0 (one per core) to {MAX_WORKERS}")


def workcells(text: str) -> int:
    """Workcells of a fleet: 1 .. MAX_WORKERS."""
    return _int_in(text, 1, MAX_WORKERS, f"a number of workcells from 1 to {MAX_WORKERS}")


def piece_size_mm(text: str) -> float:
    """The longest side of imported pieces, mm: MIN_PIECE_MM .. MAX_PIECE_MM."""
    try:
        value = float(text)
    except ValueError:
        raise _error(f"expected a size in mm, got {text!r}") from None
    if not (math.isfinite(value) and MIN_PIECE_MM <= value <= MAX_PIECE_MM):
        raise _error(f"expected a size from {MIN_PIECE_MM:g} to {MAX_PIECE_MM:g} mm, got {text}")
    return value


def folder(text: str) -> Path:
    """An existing folder."""
    p = Path(text)
    if not p.is_dir():
        raise _error(f"{text!r} is {file_kind(p) or 'not a folder' if p.exists() else 'missing'}: "
                     "expected an existing folder")
    return p


def pieces(text: str) -> str:
    """``train``, ``heldout``, ``complex`` or an existing folder of pieces."""
    if text in ("train", "heldout", "complex"):
        return text
    folder(text)
    return text


def kb_folder(text: str) -> Path:
    """A KB folder: an existing folder, or a path where one can be made."""
    p = Path(text)
    if p.exists() and not p.is_dir():
        raise _error(f"{text!r} is {file_kind(p) or 'a file'}: a knowledge base is a folder")
    for parent in p.absolute().parents:
        if parent.exists():
            if not parent.is_dir():
                raise _error(f"{text!r}: {parent} is not a folder")
            break
    return p


def output_file(text: str) -> Path:
    """A file to write: a regular file or a new one, never a folder, device or symbolic link."""
    if text.strip() == "":
        raise _error("expected a file name, got an empty one")
    p = Path(text)
    kind = file_kind(p)
    if kind is not None:
        raise _error(f"{text!r} is {kind}: an output must be a regular file (or a new one)")
    return p


def json_file(text: str) -> Path:
    """An existing JSON file that parses."""
    p = Path(text)
    try:
        json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as err:
        raise _error(f"cannot read {text!r}: {getattr(err, 'strerror', None) or err}") from None
    except json.JSONDecodeError as err:
        raise _error(f"{text!r} is not JSON: {err}") from None
    return p


def port(text: str) -> str:
    """A serial device path or a pyserial URL (not empty)."""
    if text.strip() == "":
        raise _error("expected a serial device or a pyserial URL, got an empty one")
    return text


def ray_address(text: str) -> str:
    """A Ray cluster's address (``auto``, ``HOST:PORT`` or a ``ray://`` one), not empty."""
    if text.strip() == "":
        raise _error("expected a Ray address (auto or HOST:6379), got an empty one")
    return text.strip()


def seed_list(text: str) -> tuple[int, ...]:
    """Comma-separated seeds, at least one, none twice."""
    parts = [x for x in text.split(",") if x.strip()]
    if not parts:
        raise _error(f"expected comma-separated seeds, got {text!r}")
    values = tuple(seed(x) for x in parts)
    if len(set(values)) != len(values):
        raise _error(f"a seed is given twice in {text!r}")
    return values


def choice_list(choices: tuple[str, ...], *, allow_all: bool = False) -> Callable[[str], tuple[str, ...]]:
    """A type for comma-separated words out of ``choices`` (or just ``all``)."""
    def parse(text: str) -> tuple[str, ...]:
        words = tuple(x.strip() for x in text.split(",") if x.strip())
        if allow_all and words == ("all",):
            return words
        if not words or any(w not in choices for w in words):
            extra = " or all" if allow_all else ""
            raise _error(f"expected comma-separated names out of {', '.join(choices)}{extra}, got {text!r}")
        return words
    return parse


def piece_sets(text: str) -> tuple[str, ...]:
    """Comma-separated piece sets: train, heldout, complex or folders."""
    words = tuple(x.strip() for x in text.split(",") if x.strip())
    if not words:
        raise _error(f"expected comma-separated piece sets, got {text!r}")
    return tuple(pieces(w) for w in words)
