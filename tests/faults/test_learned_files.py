"""Requirements 1 and 5: a learned KB file is data; bad ones are clear errors, set aside.

Every case starts from the learned.pl a real run wrote (two tunings), changes it the
way a hand edit, a bad merge, a torn copy or an attacker would, and opens the KB.
Each asserts the clear error (the file and the line, and why) and that nothing was lost
(the bad file's bytes are kept, moved aside), and, for code hidden in the file, that it
never ran: the KB is then planned with, and the sentinel file the code would have
created does not exist.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from grasper.errors import TheoryError
from grasper.kb import KnowledgeBase
from tests.faults.conftest import (
    REPO,
    SQUEEZED,
    STUB,
    assert_nothing_lost,
    ellipse,
    learn,
    learned_bytes,
    wedge,
)

BODY = "[gripper_perp_width(A, K), "  # the start of the regenerated opening-width rule's body
CONDS = "[gripper(A), target(B), "  # the start of the generalized plan's conditions


@pytest.fixture(scope="module")
def learned_text(tmp_path_factory: pytest.TempPathFactory) -> str:
    folder = tmp_path_factory.mktemp("kb")
    kb = KnowledgeBase(folder, fresh=True)
    learn(kb, 2, STUB, "t1")
    learn(kb, 3, SQUEEZED, "t2", wedge())
    return (folder / "learned.pl").read_text()


def _line(text: str, prefix: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if line.startswith(prefix))


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


# (case id, how to change the file, the start of the line the error names, why)
INJECTIONS = [
    ("system-shell-in-rule-body", lambda t, s: _edit(t, BODY, f"[system:shell('touch {s}'), gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "module-qualified"),
    ("user-shell-in-rule-body", lambda t, s: _edit(t, BODY, f"[user:shell('touch {s}'), gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "module-qualified"),
    ("janus-py-call-in-rule-body",
     lambda t, s: _edit(t, BODY, f"[janus:py_call(os:system('touch {s}')), gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "module-qualified"),
    ("system-shell-as-plan-condition", lambda t, s: _edit(t, CONDS, f"[gripper(A), system:shell('touch {s}'), target(B), "),
     "learned_plan(", "module-qualified"),
    ("shell-as-generator-of-all", lambda t, s: _edit(t, BODY, f"[all(system:shell('touch {s}'), object(_)), gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "generator of all/2"),
    ("call-of-shell", lambda t, s: _edit(t, BODY, f"[call(shell('touch {s}')), gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "not a predicate of the theory"),
    ("negated-shell", lambda t, s: _edit(t, BODY, f"[\\+ shell('touch {s}'), gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "not a predicate of the theory"),
    ("catch-of-shell", lambda t, s: _edit(t, BODY, f"[catch(shell('touch {s}'), _, true), gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "not a predicate of the theory"),
    ("assert-in-plan", lambda t, s: _edit(t, CONDS, "[gripper(A), assertz(grasper_domain:target(x)), target(B), "),
     "learned_plan(", "not a predicate of the theory"),
    ("variable-goal", lambda t, s: _edit(t, BODY, "[Goal, gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "variable goal"),
    ("best-of-another-theory", lambda t, s: _edit(t, "best_of(grasper_domain,", "best_of(user,"),
     "learned_rule(grasp_faces", "module-qualified"),
    ("initialization-directive", lambda t, s: t + f":- initialization(shell('touch {s}')).\n",
     ":- initialization", "directive"),
    ("query", lambda t, s: t + f"?- shell('touch {s}').\n", "?- shell", "query"),
    ("clause-with-a-body", lambda t, s: t + f"learned_order(opening_width, []) :- shell('touch {s}').\n",
     "learned_order(opening_width, []) :-", "not a clause of a learned file"),
    ("arithmetic-bomb-argument", lambda t, s: _edit(t, BODY, "[le(A, 2**(2**(2**100))), gripper_perp_width(A, K), "),
     "learned_rule(opening_width", "arguments of learned goals"),
]

# (case id, how to change the file, the start of the line the error names, why)
INCONSISTENT = [
    ("duplicate-preference-id", lambda t: t + _pref_line(t).replace("opening_width, opening_width_pref_1, increasing,",
                                                                   "opening_width, opening_width_pref_1, decreasing,"),
     "LAST", "used twice"),
    ("order-names-unknown-id", lambda t: _edit(t, "learned_order(opening_width, [opening_width_pref_1])",
                                               "learned_order(opening_width, [opening_width_pref_1, ghost])"),
     "learned_order(opening_width", "which is no preference"),
    ("order-names-an-id-twice", lambda t: _edit(t, "learned_order(opening_width, [opening_width_pref_1])",
                                                "learned_order(opening_width, [opening_width_pref_1, opening_width_pref_1])"),
     "learned_order(opening_width", "twice"),
    ("preference-in-no-order", lambda t: _edit(t, "learned_order(opening_width, [opening_width_pref_1])",
                                               "learned_order(opening_width, [])"),
     "learned_preference(opening_width", "in no learned_order"),
    ("two-orders-for-a-parameter", lambda t: t + "learned_order(opening_width, [opening_width_pref_1]).\n",
     "LAST", "used twice"),
    ("tuning-record-missing", lambda t: "\n".join(x for x in t.splitlines() if not x.startswith("learned_tuning(tuning_1"))
     + "\n", "learned_preference(opening_width", "does not hold"),
    ("rule-without-preferences", lambda t: "\n".join(
        x for x in t.splitlines() if not x.startswith(("learned_preference(opening_width", "learned_context(opening_width",
                                                  "learned_order(opening_width")))
     + "\n", "learned_rule(opening_width", "without any preference"),
    ("increasing-at-l-high", lambda t: _edit(t, "opening_width_pref_1, increasing, l_low,",
                                             "opening_width_pref_1, increasing, l_high,"),
     "learned_preference(opening_width", "empty"),
    ("face-angle-out-of-bounds", lambda t: _edit(t, "grasp_faces_pref_1, decreasing, 34.", "grasp_faces_pref_1, decreasing, 134."),
     "learned_order(grasp_faces", "outside the bounds"),
    ("unknown-parameter", lambda t: _edit(t, "learned_generation(opening_width, 1)", "learned_generation(torque, 1)"),
     "learned_generation(torque", "not a parameter the theory declares"),
    ("bad-relation", lambda t: _edit(t, "opening_width_pref_1, increasing,", "opening_width_pref_1, sideways,"),
     "learned_preference(opening_width", "increasing or decreasing"),
    ("negative-generation", lambda t: _edit(t, "learned_generation(opening_width, 1)", "learned_generation(opening_width, -1)"),
     "learned_generation(opening_width", "rule generation"),
    ("huge-integer", lambda t: _edit(t, "learned_generation(opening_width, 1)",
                                     "learned_generation(opening_width, 1" + "0" * 5000 + ")"),
     "learned_generation(opening_width", "rule generation"),
    ("not-a-number-failure-point", lambda t: _edit(t, "grasp_faces_pref_1, decreasing, 34.", "grasp_faces_pref_1, decreasing, 1.5NaN+34."),
     "learned_preference(grasp_faces", "expressions are"),
    ("infinite-failure-point", lambda t: _edit(t, "opening_width_pref_1, increasing, l_low,",
                                               "opening_width_pref_1, increasing, 1.0Inf,"),
     "learned_preference(opening_width", "expressions are"),
    ("plan-proof-does-not-match", lambda t: _edit(t, "node(grasp_object, grasp_object(A, B), [leaf(gripper(A)), ",
                                                  "node(grasp_object, grasp_object(A, B), ["),
     "learned_plan(", "general proof"),
    ("operator-not-the-theorys", lambda t: _edit(t, "operator(open_to, [width_mm=", "operator(spin, [width_mm="),
     "learned_plan(", "operator step"),
    ("unknown-clause", lambda t: t + "learned_secret(42).\n", "learned_secret", "not a clause of a learned file"),
]

# (case id, file content, the line the error names, why)
MALFORMED = [
    ("syntax-error", "learned_order(opening_width, [).\n", 1, "Syntax error"),
    ("torn-last-clause", "learned_order(opening_width, []).\nlearned_generation(opening_w", 2, "end of file"),
    ("deep-brackets", "learned_order(opening_width, " + "f(" * 100_000 + "a" + ")" * 100_000 + ").\n", 1, "nested"),
    ("deep-brackets-unusual-syntax",
     "c(0'a).\nlearned_order(opening_width, " + "[" * 5000 + "]" * 5000 + ").\n", 2, "too deeply"),
    ("deep-operator-chain", "learned_order(opening_width, " + "+".join(["a"] * 50_000) + ").\n", 1, "levels deep"),
    ("invalid-utf8", b"learned_order(opening_width, ['\xff\xfe'])." , 1, ""),
    ("binary-garbage", bytes(range(256)) * 4, 5, "Syntax error"),  # four newlines in the bytes
]


def _pref_line(text: str) -> str:
    return next(x for x in text.splitlines(keepends=True) if x.startswith("learned_preference(opening_width"))


def _plan_works_and_ran_nothing(folder: Path, sentinel: Path) -> None:
    kb = KnowledgeBase(folder)  # from the initial theory now: the bad file was set aside
    assert kb.set_aside, "the next run says that a file was set aside"
    kb.assert_scene([ellipse()], "o1", 10.0)
    kb.plan("o1")
    assert not sentinel.exists(), "code from the learned file ran"


@pytest.mark.parametrize(("case", "change", "line_of", "why"), INJECTIONS, ids=[c[0] for c in INJECTIONS])
def test_code_in_a_learned_file_never_runs(tmp_path: Path, learned_text: str, case: str, change: object,
                                           line_of: str, why: str) -> None:
    folder, sentinel = tmp_path / "kb", tmp_path / "owned"
    folder.mkdir()
    text = change(learned_text, sentinel)  # type: ignore[operator]
    (folder / "learned.pl").write_text(text)
    before = learned_bytes(folder)
    with pytest.raises(TheoryError) as info:
        KnowledgeBase(folder)
    message = str(info.value)
    assert f"learned.pl:{_line(text, line_of)}:" in message and why in message, message
    assert "was kept as" in message
    assert_nothing_lost(before, folder)
    _plan_works_and_ran_nothing(folder, sentinel)


@pytest.mark.parametrize(("case", "change", "line_of", "why"), INCONSISTENT, ids=[c[0] for c in INCONSISTENT])
def test_knowledge_that_does_not_fit_together_is_refused(tmp_path: Path, learned_text: str, case: str,
                                                         change: object, line_of: str, why: str) -> None:
    folder = tmp_path / "kb"
    folder.mkdir()
    text = change(learned_text)  # type: ignore[operator]
    (folder / "learned.pl").write_text(text)
    before = learned_bytes(folder)
    with pytest.raises(TheoryError) as info:
        KnowledgeBase(folder)
    line = len(text.splitlines()) if line_of == "LAST" else _line(text, line_of)
    message = str(info.value)
    assert f"learned.pl:{line}:" in message and why in message, message
    assert_nothing_lost(before, folder)
    _plan_works_and_ran_nothing(folder, tmp_path / "owned")


@pytest.mark.parametrize(("case", "content", "line", "why"), MALFORMED, ids=[c[0] for c in MALFORMED])
def test_malformed_files_are_clear_errors_not_crashes(tmp_path: Path, case: str, content: str | bytes,
                                                      line: int, why: str) -> None:
    folder = tmp_path / "kb"
    folder.mkdir()
    data = content.encode() if isinstance(content, str) else content
    (folder / "learned.pl").write_bytes(data)
    with pytest.raises(TheoryError) as info:
        KnowledgeBase(folder)
    message = str(info.value)
    assert f"learned.pl:{line}:" in message and why in message, message[:500]
    assert_nothing_lost({"learned.pl": data}, folder)
    _plan_works_and_ran_nothing(folder, tmp_path / "owned")


def test_a_deeply_nested_file_does_not_kill_the_process(tmp_path: Path) -> None:
    """The SIGSEGV of the issue, in a process of its own: now an error message, status 0."""
    (tmp_path / "learned.pl").write_text("learned_order(opening_width, " + "f(" * 1_000_000 + "a"
                                         + ")" * 1_000_000 + ").\n")
    code = ("import sys\nfrom pathlib import Path\nfrom grasper.errors import TheoryError\n"
            "from grasper.kb import KnowledgeBase\n"
            "try:\n    KnowledgeBase(Path(sys.argv[1]))\nexcept TheoryError as err:\n    print(err)\n")
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ, PYTHONPATH=str(REPO)))
    assert done.returncode == 0, (done.returncode, done.stderr[-1000:])
    assert "learned.pl:1: brackets are nested more than 200 deep" in done.stdout


@pytest.mark.parametrize("kind", ["fifo", "folder"])
def test_a_learned_file_that_is_no_regular_file_is_refused_and_left_alone(tmp_path: Path, kind: str) -> None:
    target = tmp_path / "learned.pl"
    if kind == "fifo":
        os.mkfifo(target)  # reading it would block for ever
    else:
        target.mkdir()
        (target / "inside").write_text("kept")
    with pytest.raises(TheoryError, match=r"learned\.pl:0: is a (FIFO|folder), not a regular file"):
        KnowledgeBase(tmp_path)
    assert target.exists() and (kind == "fifo" or (target / "inside").read_text() == "kept")


def test_a_symlinked_learned_file_is_read_and_written_through_the_link(tmp_path: Path) -> None:
    shared = tmp_path / "shared"
    shared.mkdir()
    folder = tmp_path / "kb"
    folder.mkdir()
    (folder / "learned.pl").symlink_to(shared / "learned.pl")  # dangling until the first save
    kb = KnowledgeBase(folder)
    learn(kb, trial="t1")
    assert (folder / "learned.pl").is_symlink()  # the link is kept, not replaced by a file
    assert "learned_preference(opening_width" in (shared / "learned.pl").read_text()
    again = KnowledgeBase(folder)
    assert [p.trial for p in again.preferences()] == ["t1"]


def test_an_empty_learned_file_is_the_initial_knowledge(tmp_path: Path) -> None:
    (tmp_path / "learned.pl").write_text("")
    assert KnowledgeBase(tmp_path).preferences() == []
    assert (tmp_path / "learned.pl").read_text() == ""
