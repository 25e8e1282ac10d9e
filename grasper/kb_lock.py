"""The learner's lock on a knowledge-base folder: one process learns into a KB at a time.

A process that writes a KB's learned file (a learning run, ``--fresh``, a refinement)
first takes this lock, an exclusive ``flock`` on the folder itself (so no lock file is
left in ``kb/``), and keeps it while it may write.  A second learner on the same KB is
refused at once, before its first trial, with a message naming the holder's pid (from
``/proc/locks`` where there is one).  Reading a KB needs no lock: the learned file is
replaced atomically, so a reader sees the old file or the new one.

The kernel drops the lock when its holder dies, ``kill -9`` included, so a crashed run
never blocks the next one.  Within a process the lock is re-entrant: each
:func:`hold_kb` is released by its own :meth:`KbLease.release`.
"""

from __future__ import annotations

import fcntl
import logging
import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from grasper.errors import GrasperError

__all__ = ["KbBusyError", "KbLease", "hold_kb", "kb_lock", "held"]

logger = logging.getLogger(__name__)

_held: dict[str, tuple[int, int]] = {}  # real folder path -> (fd, holds): re-entrant per process
_guard = threading.Lock()


class KbBusyError(GrasperError):
    """Another process is learning into the knowledge base (ends a run)."""

    ends_run = True


def _holder(fd: int) -> str:
    """Who holds the flock on the folder of ``fd``, as far as /proc/locks tells."""
    tail = f":{os.fstat(fd).st_ino}"
    try:
        lines = Path("/proc/locks").read_text().splitlines()
    except OSError:
        return "another process"
    for line in lines:
        parts = line.split()
        if len(parts) >= 6 and parts[1] == "FLOCK" and parts[5].endswith(tail) and parts[4] != str(os.getpid()):
            return f"process {parts[4]}"
    return "another process"


class KbLease:
    """One hold of a KB folder's lock; :meth:`release` gives it back (idempotent)."""

    def __init__(self, key: str) -> None:
        self.key = key
        self.released = False

    def release(self) -> None:
        with _guard:
            if self.released:
                return
            self.released = True
            fd, holds = _held[self.key]
            if holds > 1:
                _held[self.key] = (fd, holds - 1)
                return
            del _held[self.key]
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)
        logger.debug("released the learner's lock of %s", self.key)


def held(folder: str | os.PathLike[str]) -> bool:
    """Whether this process holds the lock of ``folder``."""
    with _guard:
        return os.path.realpath(folder) in _held


def hold_kb(folder: str | os.PathLike[str]) -> KbLease:
    """Take the learner's lock of a KB folder, or refuse at once if another process has it.

    Args:
        folder: an existing folder.

    Returns:
        The lease; release it when this process will not write the KB any more (the
        lock also goes when the process ends).

    Raises:
        KbBusyError: another process holds it; the message names its pid.
        OSError: the folder cannot be opened.
    """
    key = os.path.realpath(folder)
    with _guard:
        if key in _held:
            fd, holds = _held[key]
            _held[key] = (fd, holds + 1)
            return KbLease(key)
        fd = os.open(key, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            who = _holder(fd)
            os.close(fd)
            raise KbBusyError(
                f"the knowledge base {key} is being learned into by {who}: two learners on one KB "
                "would overwrite each other's tunings; wait for it to finish, or give this run "
                "another --kb (or --no-learn)") from None
        except BaseException:
            os.close(fd)
            raise
        _held[key] = (fd, 1)
    logger.debug("took the learner's lock of %s", key)
    return KbLease(key)


@contextmanager
def kb_lock(folder: str | os.PathLike[str]) -> Iterator[KbLease]:
    """:func:`hold_kb` for the ``with`` body."""
    lease = hold_kb(folder)
    try:
        yield lease
    finally:
        lease.release()
