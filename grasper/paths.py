"""Up-front checks of the paths a run writes: output files and the knowledge-base folder.

A run refuses, before its first trial, what it could not write at its end or after a
trial, so nothing is computed or learned only to be lost:

* :func:`check_output_path`: an output (``--json``, ``--rerun``, the learning-curve
  PNG) must be a regular file or not exist yet, not a symbolic link, folder, device,
  FIFO or socket, must not be inside the knowledge-base folder, and its folder must be
  writable (outputs are written atomically: a temp file beside it, then a rename);
* :func:`check_writable_folder`: a folder a run saves into must accept a new file, an
  fsync and a rename, and the file it replaces (``learned.pl``) must be a regular file
  (a symbolic link is followed) if it exists.

Both raise :class:`PathError` (a :class:`~grasper.errors.GrasperError` and a
``ValueError``) whose message names the option, the path and the reason.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterable
from pathlib import Path

from grasper.errors import GrasperError

__all__ = ["PathError", "check_output_path", "check_writable_folder", "file_kind"]

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISLNK, "a symbolic link"), (stat.S_ISFIFO, "a FIFO"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"))
_PROBE_PREFIX = ".grasper-write-probe."  # probe files; removed at once (stale ones match .gitignore's .*)


class PathError(GrasperError, ValueError):
    """A path a run would write is unusable; the message says which and why."""


def file_kind(path: str | os.PathLike[str]) -> str | None:
    """What ``path`` is if it exists and is not a regular file ("a folder", ...), else None.

    The path itself is examined (a symbolic link is "a symbolic link").
    """
    try:
        mode = os.lstat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):  # missing, or under a file: nothing there
        return None
    return next((name for test, name in _KINDS if test(mode)), None if stat.S_ISREG(mode) else "not a file")


def _inside(path: Path, folder: Path) -> bool:
    real_folder = Path(os.path.realpath(folder))
    real = Path(os.path.realpath(path))
    return real == real_folder or real_folder in real.parents


def _nearest_existing(folder: Path) -> Path:
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    return folder


def _probe(folder: Path) -> str | None:
    """Why a new file cannot be created, fsync-ed and renamed in ``folder``, or None."""
    first = folder / f"{_PROBE_PREFIX}{os.getpid()}"
    second = folder / f"{_PROBE_PREFIX}{os.getpid()}.renamed"
    try:
        fd = os.open(first, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        try:
            os.write(fd, b"x")
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(first, second)
        os.unlink(second)
    except OSError as err:
        for leftover in (first, second):
            try:
                leftover.unlink()
            except OSError:
                pass
        return err.strerror or errno.errorcode.get(err.errno or 0, str(err))
    return None


def check_writable_folder(folder: str | os.PathLike[str], *, replaces: str | None = None,
                          what: str = "the knowledge base") -> Path:
    """Check that a run can save into ``folder`` (and replace ``folder/replaces``).

    Args:
        folder: the folder; it must exist.
        replaces: the name of the file saves replace there, e.g. ``"learned.pl"``.
        what: how messages name the folder.

    Returns:
        The folder as an absolute path.

    Raises:
        PathError: the folder is missing or not a folder, a new file cannot be written,
            fsync-ed and renamed there, or ``replaces`` exists and is not a regular file
            (after following a symbolic link), or its folder cannot be written.
    """
    root = Path(os.path.abspath(folder))
    if not root.is_dir():
        kind = file_kind(root) or "missing"
        raise PathError(f"{what} folder {root} is {kind}, not a folder")
    targets = [root]
    if replaces is not None:
        file = root / replaces
        real = Path(os.path.realpath(file))
        kind = file_kind(real)
        if kind is not None:
            raise PathError(f"{what} file {file} is {kind}, not a regular file: learned knowledge "
                            "could not be saved there")
        targets.append(real.parent)
    for target in dict.fromkeys(targets):
        why = _probe(target)
        if why is not None:
            raise PathError(f"{what} folder {target} cannot be written ({why}): what a run learns "
                            "could not be saved; give a writable --kb folder or --no-learn")
    return root


def check_output_path(path: str | os.PathLike[str], *, option: str,
                      not_inside: Iterable[str | os.PathLike[str]] = ()) -> Path:
    """Check an output file before a run: regular or new, outside ``not_inside``, writable.

    Args:
        path: the output file.
        option: the command-line option that named it, for messages (``"--json"``).
        not_inside: folders the output must not be in (the knowledge base).

    Returns:
        The path, absolute.

    Raises:
        PathError: saying what is wrong.
    """
    p = Path(os.path.abspath(path))
    kind = file_kind(p)
    if kind is not None:
        raise PathError(f"{option} {p} is {kind}; an output must be a regular file (or a new one)")
    for folder in not_inside:
        if _inside(p, Path(folder)):
            raise PathError(f"{option} {p} is inside the knowledge base folder {Path(folder)}; "
                            "outputs are written elsewhere")
    parent = _nearest_existing(p.parent)
    if not parent.is_dir():
        raise PathError(f"{option} {p}: {parent} is {file_kind(parent) or 'not a folder'}, not a folder")
    why = _probe(parent)
    if why is not None:
        raise PathError(f"{option} {p}: the folder {parent} cannot be written ({why})")
    return p
