"""Requirement 3 (a save that fails) and 1 (the next run says a file was set aside).

Each fault is injected into the process that learns: the disk fills up or fails while
the learned file is written, the file or its folder is replaced behind the learner's
back.  Each asserts the clear error (a LearnedSaveError saying what was not saved, which
ends a run) and that the learned file still holds what was saved before.
"""

from __future__ import annotations

import errno
import logging
import os
from collections.abc import Callable
from pathlib import Path

import pytest

import grasper.atomic as atomic
from grasper.errors import LearnedSaveError, TheoryError
from grasper.kb import KnowledgeBase
from tests.faults.conftest import STUB, assert_nothing_lost, ellipse, learn, learned_bytes


def _kb_and_plan(folder: Path) -> tuple[KnowledgeBase, object]:
    """The KB reopened, and a plan of the canonical scene whose descent will be violated."""
    kb = KnowledgeBase(folder)
    kb.assert_scene([ellipse()], "o1", 10.0)
    return kb, kb.plan("o1")


def _fail(err: int) -> Callable[..., None]:
    def failing(*_args: object, **_kwargs: object) -> None:
        raise OSError(err, os.strerror(err))
    return failing


@pytest.mark.parametrize(("where", "err", "says"), [
    ("replace", errno.ENOSPC, "No space left on device"),
    ("fsync", errno.EIO, "Input/output error"),
    ("replace", errno.EROFS, "Read-only file system"),
    ("replace", errno.EACCES, "Permission denied"),
])
def test_a_save_that_fails_says_what_was_not_saved_and_keeps_the_file(
        learned_kb: Path, monkeypatch: pytest.MonkeyPatch, where: str, err: int, says: str) -> None:
    kb, plan = _kb_and_plan(learned_kb)
    before = learned_bytes(learned_kb)
    monkeypatch.setattr(atomic.os, where, _fail(err))
    with pytest.raises(LearnedSaveError) as info:
        kb.refine(plan, 2, STUB, trial_id="t9")
    message = str(info.value)
    assert "of trial t9 could not be saved to" in message and says in message
    assert "keeps what was saved before" in message
    assert info.value.ends_run is True
    monkeypatch.undo()
    assert learned_bytes(learned_kb) == before  # untouched, and no temp file left
    assert [p.name for p in learned_kb.iterdir() if p.name.endswith(".tmp")] == []


def test_the_message_lists_the_preferences_that_were_not_saved(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    kb = KnowledgeBase(tmp_path, fresh=True)
    kb.assert_scene([ellipse()], "o1", 10.0)
    plan = kb.plan("o1")
    monkeypatch.setattr(atomic.os, "replace", _fail(errno.ENOSPC))
    with pytest.raises(LearnedSaveError, match=r"the preferences opening_width increasing from l_low to "
                                               r"l_high \(opening_width_pref_1\) and the tuning of trial t0"):
        kb.refine(plan, 2, STUB, trial_id="t0")
    assert not (tmp_path / "learned.pl").exists()


def test_a_learned_file_replaced_by_a_folder_mid_run_ends_with_a_clear_error(learned_kb: Path) -> None:
    kb, plan = _kb_and_plan(learned_kb)
    before = learned_bytes(learned_kb)
    (learned_kb / "learned.pl").rename(learned_kb / "learned.pl.mine")
    (learned_kb / "learned.pl").mkdir()
    with pytest.raises(LearnedSaveError, match=r"nothing of trial t9 was saved: .* changed after this "
                                               r"process read it \(it is no regular file now\)"):
        kb.refine(plan, 2, STUB, trial_id="t9")
    assert (learned_kb / "learned.pl").is_dir()  # left in place, nothing written into it
    assert list((learned_kb / "learned.pl").iterdir()) == []
    assert (learned_kb / "learned.pl.mine").read_bytes() == before["learned.pl"]


def test_a_kb_folder_that_vanished_mid_run_ends_with_a_clear_error(learned_kb: Path) -> None:
    kb, plan = _kb_and_plan(learned_kb)
    before = learned_bytes(learned_kb)
    moved = learned_kb.with_name("moved")
    learned_kb.rename(moved)
    with pytest.raises(LearnedSaveError, match="nothing of trial t9"):
        kb.refine(plan, 2, STUB, trial_id="t9")
    assert not learned_kb.exists()  # nothing recreated at the old path
    assert_nothing_lost(before, moved)


def test_a_corrupt_file_is_set_aside_and_the_next_run_says_so(
        learned_kb: Path, caplog: pytest.LogCaptureFixture) -> None:
    good = (learned_kb / "learned.pl").read_text()
    bad = good.replace("learned_order(opening_width, [", "learned_order(opening_width, [ghost, ", 1)
    (learned_kb / "learned.pl").write_text(bad)
    before = learned_bytes(learned_kb)
    with pytest.raises(TheoryError, match=r"learned\.pl:\d+: .*names ghost, which is no preference"):
        KnowledgeBase(learned_kb)
    assert_nothing_lost(before, learned_kb)
    with caplog.at_level(logging.WARNING, logger="grasper.kb"):
        nxt = KnowledgeBase(learned_kb)
    assert len(nxt.set_aside) == 1 and nxt.set_aside[0].name.startswith("learned.pl.corrupt-")
    assert any("did not load was set aside" in r.getMessage() for r in caplog.records)
    assert nxt.preferences() == []  # it went on from the initial theory
    learn(nxt, trial="t5")          # once it learned (and saved) again, the notice stops
    assert KnowledgeBase(learned_kb).set_aside == ()
    assert_nothing_lost(before, learned_kb)
