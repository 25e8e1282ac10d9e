"""Checks on a learned KB file before SWI-Prolog reads it, and the files set aside.

``prolog/kb_io.pl`` calls :func:`learned_file_problem` through ``py_call`` before it
reads a learned file, so a file that would hang or crash the reader is refused with a
message instead:

* not a regular file (a folder, a FIFO that would block the reader, a device);
* larger than the limit kb_io gives (a learned file is kilobytes);
* brackets nested deeper than the limit.  SWI-Prolog's reader recurses on the C stack
  once per bracket level, and embedded in Python (janus) it cannot turn a C-stack
  overflow into an exception: 20,000 nested ``f(`` killed the process with SIGSEGV
  (10,000 read fine).  The nesting is counted here by a scanner that follows the
  syntax portray_clause/2 writes (quoted atoms and strings with their escapes,
  ``%`` comments); a file using syntax the scanner does not follow (``0'c``, radix
  numbers, back quotes, block comments, numeric escapes) is read once by a standalone
  ``swipl`` under a 1 MB C-stack limit, where the same overflow is a clean
  resource error (it reads about 1,000 levels, a tenth of what the embedded reader
  survives).

:func:`set_aside_files` lists the learned files that did not load and were set aside
(``learned.pl.corrupt-<time>``) since the learned file was last written, so the next
run can say so.
"""

from __future__ import annotations

import logging
import os
import re
import stat
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["learned_file_problem", "bracket_nesting", "set_aside_files", "MAX_NESTING"]

logger = logging.getLogger(__name__)

MAX_NESTING = 200  # deepest bracket nesting accepted in a learned file (written files: < 20)
_SWIPL_STACK_KB = 1024  # C-stack limit of the standalone reader (it then reads ~1,000 levels)
_SWIPL_TIMEOUT_S = 60.0  # the standalone read of a file within the size limit takes < 1 s
_INTERESTING = re.compile(r"[()\[\]{}'\"%`]|/\*")
# The body of a quoted atom or string: plain characters, the doubled quote, and the
# escapes the scanner follows (a backslash and one character other than an octal digit
# or x, which start the multi-character escapes \NNN\ and \xHH\).
_BODY = {q: re.compile(rf"(?:[^{q}\\]|{q}{q}|\\[^0-7xX])*") for q in ("'", '"')}
_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))
_CORRUPT_RE = re.compile(r"\.corrupt-(\d{8}T\d{6})(?:-\d+)?")
# The standalone reader: every term with kb_io's read options; `deep(Line)` at a
# C-stack overflow, `ok` at the end of the file or at a syntax error (the embedded
# reader stops there too, after reading the same prefix).
_SWIPL_SKIP = ("assertz((skip_layout(I) :- peek_char(I, C),"
               " ( C \\== end_of_file, char_type(C, space) -> get_char(I, _), skip_layout(I) ; true )))")
_SWIPL_GOAL = (
    "current_prolog_flag(argv, [F|_]), open(F, read, In, [encoding(utf8)]),"
    " repeat, skip_layout(In), line_count(In, L),"
    " catch(read_term(In, T, [syntax_errors(error), double_quotes(string), back_quotes(codes)]),"
    " E, true),"
    " ( nonvar(E), E = error(resource_error(_), _) -> format('deep(~d)~n', [L])"
    " ; nonvar(E) -> format('ok~n')"
    " ; T == end_of_file -> format('ok~n') ; fail ), !, halt(0)"
)


def bracket_nesting(text: str, limit: int | None = None) -> tuple[int, int] | None:
    """The deepest bracket nesting of Prolog source text and its line, if the scanner follows it.

    Brackets inside quoted atoms, strings and ``%`` comments do not count.

    Args:
        text: Prolog source.
        limit: stop at the first bracket nested deeper than this (None: scan it all).

    Returns:
        ``(depth, line)`` (1-based line of the first bracket at that depth; ``(0, 1)``
        without brackets), or None if the text uses syntax the scanner does not follow:
        back quotes, ``/*`` comments, a quote right after a digit (``0'c``, radix
        numbers) or a numeric escape (``\\x41\\``, ``\\101\\``) in quoted text.

    >>> bracket_nesting("p(f(x), [a, 'b(((']).  % ((((")
    (2, 1)
    >>> bracket_nesting("p('it''s', \\"a\\\\\\"(\\").\\nq([[[]]]).")
    (4, 2)
    >>> bracket_nesting("p(0'a).") is None
    True
    """
    depth = best = best_pos = pos = 0
    n = len(text)
    while (m := _INTERESTING.search(text, pos)) is not None:
        ch, i = m.group(), m.start()
        pos = i + 1
        if ch in "([{":
            depth += 1
            if depth > best:
                best, best_pos = depth, i
                if limit is not None and best > limit:
                    break
        elif ch in ")]}":
            depth = max(depth - 1, 0)  # a stray close ends the reader's term: over-counting is safe
        elif ch == "%":
            j = text.find("\n", i)
            pos = n if j < 0 else j
        elif ch in ("`", "/*"):
            return None
        else:  # a quoted atom or string
            if i > 0 and "0" <= text[i - 1] <= "9":
                return None
            j = _BODY[ch].match(text, i + 1).end()
            if j >= n:
                break  # unterminated: the reader stops with a syntax error
            if text[j] == "\\":
                return None
            pos = j + 1
    return best, text.count("\n", 0, best_pos) + 1


def _nesting_by_swipl(path: str, swipl: str) -> int | None:
    """Read ``path`` with a standalone swipl under a small C stack: the line of an overflow, or None."""
    cmd = ["sh", "-c", f'ulimit -s {_SWIPL_STACK_KB} && exec "$0" "$@"', swipl,
           "--no-packs", "-q", "-g", _SWIPL_SKIP, "-g", _SWIPL_GOAL, "-t", "halt(1)", "--", path]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=_SWIPL_TIMEOUT_S, check=False)
    except (OSError, subprocess.TimeoutExpired) as err:
        raise RuntimeError(f"the standalone check of its nesting failed: {err}") from err
    out = done.stdout.strip().splitlines()
    if done.returncode != 0 or not out:
        raise RuntimeError(f"the standalone check of its nesting failed (exit {done.returncode}): "
                           f"{done.stderr.strip()[-200:]}")
    if (m := re.fullmatch(r"deep\((\d+)\)", out[-1])) is not None:
        return int(m.group(1))
    return None


def _kind(mode: int) -> str | None:
    return next((name for test, name in _KINDS if test(mode)), None if stat.S_ISREG(mode) else "not a regular file")


def learned_file_problem(path: str, max_bytes: int, swipl: str) -> dict[str, Any] | None:
    """What makes ``path`` unsafe to read as a learned file, or None.

    Args:
        path: the learned file (symbolic links are followed).
        max_bytes: the largest size accepted.
        swipl: the ``swipl`` executable for files the scanner does not follow.

    Returns:
        None if the file may be read, else ``{"line": L, "message": M, "keep": K}``:
        L the 1-based line (0 for the whole file), M what is wrong, K whether the file
        should be moved aside (False for something that is not a regular file).
    """
    try:
        st = os.stat(path)
    except OSError as err:
        return {"line": 0, "message": f"cannot be read: {err.strerror}", "keep": False}
    kind = _kind(st.st_mode)
    if kind is not None:
        return {"line": 0, "message": f"is {kind}, not a regular file", "keep": False}
    if st.st_size > max_bytes:
        return {"line": 0, "message": f"is {st.st_size} bytes, more than the {max_bytes} bytes a learned "
                                      "file may have", "keep": True}
    try:
        with open(path, "rb") as stream:
            text = stream.read(max_bytes + 1).decode("utf-8", errors="replace")
    except OSError as err:
        return {"line": 0, "message": f"cannot be read: {err.strerror}", "keep": False}
    found = bracket_nesting(text, MAX_NESTING)
    if found is None:
        try:
            line = _nesting_by_swipl(path, swipl)
        except RuntimeError as err:
            return {"line": 0, "message": str(err), "keep": False}
        if line is not None:
            return {"line": line, "message": "brackets are nested too deeply to be read", "keep": True}
        return None
    depth, line = found
    if depth > MAX_NESTING:
        return {"line": line, "message": f"brackets are nested more than {MAX_NESTING} deep (the limit of "
                                         "a learned file)", "keep": True}
    return None


def set_aside_files(path: str | os.PathLike[str]) -> list[Path]:
    """Learned files that did not load and were set aside since ``path`` was last written.

    A file moved aside by kb_load is named ``<path>.corrupt-<YYYYmmddTHHMMSS>`` (maybe
    with ``-N``); moving it changed its status time.  It is listed while ``path`` is
    missing or was last written before that, so runs say so until a run learns again
    (or the file is repaired and renamed back).

    Args:
        path: the learned file (need not exist).

    Returns:
        The set-aside files, oldest first.
    """
    target = Path(path)
    try:
        written = target.stat().st_mtime_ns
    except OSError:
        written = -1
    try:
        names = os.listdir(target.parent)
    except OSError:
        return []
    found: list[tuple[int, Path]] = []
    for name in names:
        if not name.startswith(target.name) or _CORRUPT_RE.fullmatch(name[len(target.name):]) is None:
            continue
        try:
            moved = os.lstat(target.parent / name).st_ctime_ns
        except OSError:
            continue
        if moved > written:
            found.append((moved, target.parent / name))
    return [p for _, p in sorted(found)]
