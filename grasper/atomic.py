"""Atomic, durable replacement of text files (the learned KB under ``kb/``).

SWI-Prolog has no ``fsync``, so ``prolog/kb_io.pl`` produces the text and calls
:func:`atomic_write_text` through ``py_call`` (see ``docs/apis.md`` §2.2).

The write goes to a temporary file in the target's own folder, is flushed and
``os.fsync``-ed, renamed over the target with ``os.replace`` (atomic on POSIX)
and then the folder is ``fsync``-ed so the rename itself survives a power loss.
A crash at any point leaves either the old file or the new one, never a torn
one.  A temporary file left behind by a crashed writer is removed by the next
write to the same target.

Temporary files are named ``.<target name>.<pid>-<8 hex>.tmp``; ``.gitignore``
matches them with ``kb/.*.tmp``.

Example:
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> atomic_write_text(d / "learned.pl", "p(1).\\n")
    >>> (d / "learned.pl").read_text()
    'p(1).\\n'
"""

from __future__ import annotations

import logging
import os
import re
import secrets
import time
from pathlib import Path

__all__ = ["atomic_write_text", "AtomicOutput", "move_aside", "stale_temp_files"]

logger = logging.getLogger(__name__)

_TEMP_SUFFIX = ".tmp"
# A temp file at least this old (s) is stale even if a process with its pid is alive
# (pids are reused); a live writer finishes in well under a second.
_STALE_TEMP_AGE_S = 3600.0
# Mode (before umask) of a newly created target; an existing target keeps its mode.
_NEW_FILE_MODE = 0o666
# ``<pid>-<8 hex>.tmp`` after the ``.<target name>.`` prefix (``.tmp.<ext>`` for an
# :class:`AtomicOutput` that keeps the target's suffix for its writer).
_TEMP_TAIL_RE = re.compile(r"(\d+)-[0-9a-f]{8}\.tmp(?:\.[A-Za-z0-9]{1,8})?")
_TAG_RE = re.compile(r"[a-z][a-z0-9_]*")


def _checked_path(path: str | os.PathLike[str], name: str = "path") -> Path:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"`{name}` must be str or os.PathLike, got {type(path).__name__}")
    fspath = os.fspath(path)
    if not isinstance(fspath, str):
        raise TypeError(f"`{name}` must be a text path, got {type(fspath).__name__}")
    if fspath == "":
        raise ValueError(f"`{name}` must not be empty, got {fspath!r}")
    return Path(os.path.abspath(fspath))


def _fsync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def stale_temp_files(path: str | os.PathLike[str]) -> list[Path]:
    """List temp files of earlier writes to ``path`` whose writer is gone.

    A temp file is stale when no process with the pid in its name is alive, or when it
    is older than an hour. Temp files of live writers are not listed.

    Args:
        path: the target file (need not exist).

    Returns:
        The stale temp files in the target's folder, sorted by name.
    """
    target = _checked_path(path)
    prefix = f".{target.name}."
    stale: list[Path] = []
    now = time.time()
    try:
        entries = list(os.scandir(target.parent))
    except FileNotFoundError:
        return []
    for entry in entries:
        if not entry.name.startswith(prefix):
            continue
        match = _TEMP_TAIL_RE.fullmatch(entry.name[len(prefix):])
        if match is None:
            continue
        try:
            age_s = now - entry.stat(follow_symlinks=False).st_mtime
        except FileNotFoundError:
            continue
        if age_s >= _STALE_TEMP_AGE_S or not _pid_alive(int(match.group(1))):
            stale.append(Path(entry.path))
    return sorted(stale)


def _remove_stale_temps(target: Path) -> None:
    for temp in stale_temp_files(target):
        try:
            temp.unlink()
            logger.info("removed stale temp file %s of an interrupted write", temp)
        except FileNotFoundError:
            pass


def _open_temp(target: Path, suffix: str = "") -> tuple[Path, int]:
    try:
        mode = os.stat(target).st_mode & 0o7777
    except FileNotFoundError:
        mode = None
    while True:
        temp = target.with_name(
            f".{target.name}.{os.getpid()}-{secrets.token_hex(4)}{_TEMP_SUFFIX}{suffix}")
        try:
            fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, _NEW_FILE_MODE)
        except FileExistsError:
            continue
        if mode is not None:
            os.fchmod(fd, mode)
        return temp, fd


def _resolved(target: Path) -> Path:
    """The file a symbolic link names (so the link is kept), else ``target`` itself."""
    return Path(os.path.realpath(target)) if os.path.islink(target) else target


def atomic_write_text(path: str | os.PathLike[str], text: str, *,
                      encoding: str = "utf-8") -> None:
    """Replace the file ``path`` by ``text``, atomically and durably.

    The text is encoded and written byte for byte (no newline translation) to a temp
    file in the same folder, flushed and fsync-ed, renamed over ``path`` with
    ``os.replace``, and the folder is fsync-ed. Readers and crashes see the old file or
    the new one, never a mixture. Stale temp files of crashed writers to the same
    target are removed first. An existing target keeps its permission bits. If
    ``path`` is a symbolic link, the file it names is replaced (in that file's folder)
    and the link is kept.

    Args:
        path: the file to create or replace; its folder must exist.
        text: the complete new content.
        encoding: the text encoding of the file.

    Raises:
        TypeError: ``path`` is not a text path or ``text`` is not ``str``.
        ValueError: ``path`` is empty.
        FileNotFoundError: the folder of ``path`` does not exist.
        OSError: writing, syncing or renaming failed; the old file is then unchanged
            and the temp file is removed.
    """
    target = _resolved(_checked_path(path))
    if not isinstance(text, str):
        raise TypeError(f"`text` must be str, got {type(text).__name__}")
    data = text.encode(encoding)
    _remove_stale_temps(target)
    temp, fd = _open_temp(target)
    try:
        with os.fdopen(fd, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temp, target)
    except BaseException:
        try:
            temp.unlink()
        except FileNotFoundError:
            pass
        raise
    _fsync_dir(target.parent)
    logger.debug("wrote %s (%d bytes) atomically", target, len(data))


class AtomicOutput:
    """A file written by a library that wants a path (rerun, matplotlib), committed atomically.

    The writer writes :attr:`temp`, a temp file beside the target (named like those of
    :func:`atomic_write_text`, so a crashed writer's temp is cleaned up the same way);
    :meth:`commit` fsyncs it, renames it over the target and fsyncs the folder;
    :meth:`discard` removes it.  As a context manager it commits on success and
    discards on an exception.  A symbolic link as target is kept (its file is replaced).

    Args:
        path: the file to create or replace; its folder must exist.
        keep_suffix: end the temp file's name with the target's suffix too
            (``.x.png.<pid>-<hex>.tmp.png``), for writers that pick a format by it.
    """

    def __init__(self, path: str | os.PathLike[str], *, keep_suffix: bool = False) -> None:
        self.target = _resolved(_checked_path(path))
        _remove_stale_temps(self.target)
        suffix = self.target.suffix if keep_suffix and re.fullmatch(r"\.[A-Za-z0-9]{1,8}", self.target.suffix) else ""
        self.temp, fd = _open_temp(self.target, suffix)
        os.close(fd)
        self.done = False

    def commit(self) -> Path:
        """Make the written temp file the target, durably; returns the target."""
        if self.done:
            raise ValueError(f"output {self.target} was already committed or discarded")
        try:
            fd = os.open(self.temp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
            os.replace(self.temp, self.target)
        except BaseException:
            self.discard()
            raise
        self.done = True
        _fsync_dir(self.target.parent)
        return self.target

    def discard(self) -> None:
        """Remove the temp file; the target is left as it was."""
        self.done = True
        try:
            self.temp.unlink()
        except FileNotFoundError:
            pass

    def __enter__(self) -> AtomicOutput:
        return self

    def __exit__(self, kind: object, error: object, trace: object) -> None:
        if self.done:
            return
        if kind is None:
            self.commit()
        else:
            self.discard()


def move_aside(path: str | os.PathLike[str], tag: str) -> str:
    """Rename ``path`` to ``<path>.<tag>-<YYYYmmddTHHMMSS>``, never overwriting.

    The time stamp is local time. If that name exists, ``-1``, ``-2``, ... is appended
    until the name is free; the new name is claimed with a hard link, so a file that
    appears concurrently is not overwritten either. The folder is fsync-ed afterwards.

    Args:
        path: an existing file.
        tag: a lower-case word such as ``"corrupt"`` or ``"bak"``.

    Returns:
        The absolute path the file now has.

    Raises:
        ValueError: ``tag`` is not a lower-case word.
        FileNotFoundError: ``path`` does not exist.
    """
    source = _checked_path(path)
    if not isinstance(tag, str) or _TAG_RE.fullmatch(tag) is None:
        raise ValueError(f"`tag` must be a lower-case word, got {tag!r}")
    if not source.is_file():
        raise FileNotFoundError(2, "No such file", str(source))
    base = f"{source}.{tag}-{time.strftime('%Y%m%dT%H%M%S')}"
    counter = 0
    while True:
        kept = base if counter == 0 else f"{base}-{counter}"
        if _claim(source, kept):
            break
        counter += 1
    _fsync_dir(source.parent)
    logger.info("moved %s aside to %s", source, kept)
    return kept


def _claim(source: Path, kept: str) -> bool:
    """Move ``source`` to ``kept`` unless ``kept`` exists; True when moved."""
    try:
        os.link(source, kept)
    except FileExistsError:
        return False
    except OSError:  # no hard links on this file system: check, then rename
        if os.path.lexists(kept):
            return False
        os.rename(source, kept)
        return True
    os.unlink(source)
    return True
