"""Tests of grasper.atomic: atomic, durable text writes and moving files aside."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import grasper.atomic as atomic
from grasper.atomic import atomic_write_text, move_aside, stale_temp_files

_REPO = Path(__file__).resolve().parent.parent


def _temps(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.name.endswith(".tmp"))


def _run_child(code: str, *args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(_REPO))
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code), *args],
                          env=env, capture_output=True, text=True, timeout=60)


# ---------------------------------------------------------------- plain writes

@pytest.mark.parametrize("text", [
    "",
    "p(1).\n",
    "größe('ü', \"€\").\n",
    "windows\r\nline ends\r\n",
    "no final newline",
    "x" * 1_000_000,
])
def test_written_bytes_are_exactly_the_text(tmp_path: Path, text: str) -> None:
    target = tmp_path / "kb.pl"
    atomic_write_text(target, text)
    assert target.read_bytes() == text.encode("utf-8")
    assert _temps(tmp_path) == []


def test_replaces_old_content_and_keeps_its_mode(tmp_path: Path) -> None:
    target = tmp_path / "kb.pl"
    target.write_text("old.\n")
    target.chmod(0o640)
    atomic_write_text(str(target), "new.\n")
    assert target.read_text() == "new.\n"
    assert target.stat().st_mode & 0o777 == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["kb.pl"]


def test_a_new_file_is_readable_by_others(tmp_path: Path) -> None:
    target = tmp_path / "kb.pl"
    old_umask = os.umask(0o022)
    try:
        atomic_write_text(target, "p.\n")
    finally:
        os.umask(old_umask)
    assert target.stat().st_mode & 0o777 == 0o644


def test_the_temp_file_is_fsynced_before_the_rename_and_the_folder_after(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "kb.pl"
    target.write_text("old.\n")
    events: list[str] = []
    real_fsync, real_replace = os.fsync, os.replace

    def spy_fsync(fd: int) -> None:
        kind = "dir" if os.path.isdir(f"/proc/self/fd/{fd}") else "file"
        events.append(f"fsync-{kind}")
        real_fsync(fd)

    def spy_replace(src: str | os.PathLike[str], dst: str | os.PathLike[str]) -> None:
        assert Path(src).parent == tmp_path          # same folder: rename is atomic
        assert Path(src).read_text() == "new.\n"     # complete before the rename
        events.append("replace")
        real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "fsync", spy_fsync)
    monkeypatch.setattr(atomic.os, "replace", spy_replace)
    atomic_write_text(target, "new.\n")
    assert events == ["fsync-file", "replace", "fsync-dir"]


def test_a_failed_write_keeps_the_old_file_and_removes_the_temp(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "kb.pl"
    target.write_text("old.\n")

    def failing_fsync(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "fsync", failing_fsync)
    with pytest.raises(OSError, match="No space left"):
        atomic_write_text(target, "new.\n")
    assert target.read_text() == "old.\n"
    assert _temps(tmp_path) == []


@pytest.mark.parametrize(("path", "text", "error", "message"), [
    (b"/tmp/kb.pl", "x", TypeError, "`path` must be str or os.PathLike, got bytes"),
    (42, "x", TypeError, "`path` must be str or os.PathLike, got int"),
    ("", "x", ValueError, "`path` must not be empty, got ''"),
    ("kb.pl", b"x", TypeError, "`text` must be str, got bytes"),
])
def test_caller_mistakes_are_reported(path: object, text: object,
                                      error: type[Exception], message: str) -> None:
    with pytest.raises(error) as info:
        atomic_write_text(path, text)  # type: ignore[arg-type]
    assert str(info.value) == message


def test_a_missing_folder_is_file_not_found_and_leaves_nothing(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        atomic_write_text(tmp_path / "no" / "kb.pl", "p.\n")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------- killed writers

_KILL_BEFORE_RENAME = """
    import os, signal, sys
    import grasper.atomic as atomic

    def die(src, dst):
        os.kill(os.getpid(), signal.SIGKILL)

    atomic.os.replace = die
    atomic.atomic_write_text(sys.argv[1], sys.argv[2])
"""

_EXIT_DURING_FSYNC = """
    import os, sys
    import grasper.atomic as atomic

    atomic.os.fsync = lambda fd: os._exit(3)
    atomic.atomic_write_text(sys.argv[1], sys.argv[2])
"""


def test_a_writer_killed_before_the_rename_leaves_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "kb.pl"
    target.write_text("old.\n")
    child = _run_child(_KILL_BEFORE_RENAME, str(target), "new.\n")
    assert child.returncode == -signal.SIGKILL, child.stderr
    assert target.read_text() == "old.\n"
    # The kill really came after the temp file was complete:
    [temp] = _temps(tmp_path)
    assert temp.read_text() == "new.\n"
    assert stale_temp_files(target) == [temp]


def test_a_writer_killed_on_a_new_file_leaves_no_file(tmp_path: Path) -> None:
    target = tmp_path / "kb.pl"
    child = _run_child(_KILL_BEFORE_RENAME, str(target), "new.\n")
    assert child.returncode == -signal.SIGKILL, child.stderr
    assert not target.exists()


def test_a_writer_exiting_during_fsync_leaves_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "kb.pl"
    target.write_text("old.\n")
    child = _run_child(_EXIT_DURING_FSYNC, str(target), "new.\n")
    assert child.returncode == 3, child.stderr
    assert target.read_text() == "old.\n"


def test_the_next_write_removes_the_stale_temp_of_a_killed_writer(tmp_path: Path) -> None:
    target = tmp_path / "kb.pl"
    target.write_text("old.\n")
    _run_child(_KILL_BEFORE_RENAME, str(target), "torn?\n")
    assert len(_temps(tmp_path)) == 1
    atomic_write_text(target, "next.\n")
    assert target.read_text() == "next.\n"
    assert _temps(tmp_path) == []


def test_a_live_writers_temp_is_left_alone(tmp_path: Path) -> None:
    target = tmp_path / "kb.pl"
    live = tmp_path / f".kb.pl.{os.getpid()}-0123abcd.tmp"
    live.write_text("in progress")
    other_target = tmp_path / f".kb.pl.x.{12345}-0123abcd.tmp"   # temp of kb.pl.x
    other_target.write_text("not ours")
    atomic_write_text(target, "p.\n")
    assert live.exists()
    assert other_target.exists()


def test_an_hour_old_temp_is_stale_even_if_its_pid_is_alive(tmp_path: Path) -> None:
    target = tmp_path / "kb.pl"
    old = tmp_path / f".kb.pl.{os.getpid()}-0123abcd.tmp"
    old.write_text("left by a pid now reused")
    hour_ago = time.time() - 3601
    os.utime(old, (hour_ago, hour_ago))
    atomic_write_text(target, "p.\n")
    assert not old.exists()


_WRITE_FOREVER = """
    import sys
    from grasper.atomic import atomic_write_text

    texts = ["a(1).\\n" * 50_000, "b(22).\\n" * 40_000]   # as in the test
    print("ready", flush=True)
    i = 0
    while True:
        atomic_write_text(sys.argv[1], texts[i % 2])
        i += 1
"""


@pytest.mark.parametrize("seed", range(8))
def test_a_writer_killed_at_a_random_moment_never_leaves_a_torn_file(
        tmp_path: Path, seed: int) -> None:
    target = tmp_path / "kb.pl"
    text_a = "a(1).\n" * 50_000
    text_b = "b(22).\n" * 40_000
    atomic_write_text(target, text_a)
    env = dict(os.environ, PYTHONPATH=str(_REPO))
    child = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(_WRITE_FOREVER), str(target)],
        env=env, stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None
        assert child.stdout.readline() == "ready\n"
        time.sleep(random.Random(seed).uniform(0.0, 0.3))
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=30)
        if child.stdout is not None:
            child.stdout.close()
    assert child.returncode == -signal.SIGKILL
    assert target.read_text() in (text_a, text_b)
    atomic_write_text(target, "after.\n")
    assert _temps(tmp_path) == []


# ----------------------------------------------------------------- move_aside

def test_move_aside_keeps_the_bytes_under_a_stamped_name(tmp_path: Path) -> None:
    source = tmp_path / "kb.pl"
    source.write_bytes(b"p(1).\n\xff torn")
    kept = Path(move_aside(source, "corrupt"))
    assert not source.exists()
    assert kept.read_bytes() == b"p(1).\n\xff torn"
    prefix = f"{source}.corrupt-"
    assert str(kept).startswith(prefix)
    stamp = str(kept)[len(prefix):]
    assert time.strptime(stamp, "%Y%m%dT%H%M%S")


def test_move_aside_never_overwrites_an_existing_name(tmp_path: Path) -> None:
    source = tmp_path / "kb.pl"
    kept: list[str] = []
    for i in range(3):
        source.write_text(f"v{i}\n")
        kept.append(move_aside(source, "bak"))
    names = {Path(k).name for k in kept}
    assert len(names) == 3
    assert [Path(k).read_text() for k in kept] == ["v0\n", "v1\n", "v2\n"]


def test_move_aside_counts_past_names_that_exist(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(atomic.time, "strftime", lambda fmt: "20250102T030405")
    source = tmp_path / "kb.pl"
    taken = tmp_path / "kb.pl.bak-20250102T030405"
    taken.write_text("older backup\n")
    (tmp_path / "kb.pl.bak-20250102T030405-1").write_text("older backup 1\n")
    source.write_text("new\n")
    kept = move_aside(source, "bak")
    assert kept == f"{taken}-2"
    assert taken.read_text() == "older backup\n"
    assert Path(kept).read_text() == "new\n"


@pytest.mark.parametrize(("tag", "message"), [
    ("", "`tag` must be a lower-case word, got ''"),
    ("../x", "`tag` must be a lower-case word, got '../x'"),
    ("Bak", "`tag` must be a lower-case word, got 'Bak'"),
])
def test_move_aside_rejects_a_bad_tag(tmp_path: Path, tag: str, message: str) -> None:
    source = tmp_path / "kb.pl"
    source.write_text("p.\n")
    with pytest.raises(ValueError) as info:
        move_aside(source, tag)
    assert str(info.value) == message
    assert source.exists()


def test_move_aside_of_a_missing_file_is_file_not_found(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        move_aside(tmp_path / "absent.pl", "bak")
