"""Tests of grasper/kb.py, the bridge to the Prolog reasoning core."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

from grasper.errors import PlanningError, TheoryError
from grasper.kb import KnowledgeBase, Plan

REPO_KB = Path(__file__).resolve().parent.parent / "kb"


@dataclass(frozen=True)
class Obj:
    name: str
    vertices_mm: tuple[tuple[float, float], ...]


def ellipse(name: str, cx: float, cy: float, rx: float = 20.0, ry: float = 14.0, n: int = 12) -> Obj:
    pts = tuple(
        (cx + rx * math.cos(2 * math.pi * k / n + math.pi / n), cy + ry * math.sin(2 * math.pi * k / n + math.pi / n))
        for k in range(n)
    )
    return Obj(name, pts)


STUB = {"force(zed)": 60.0, "position(zed)": 6.0}


@pytest.fixture()
def kb(tmp_path: Path) -> KnowledgeBase:
    k = KnowledgeBase(tmp_path, fresh=True)
    k.assert_scene([ellipse("o1", 330.0, 0.0)], "o1", 10.0)
    return k


def test_plan_is_typed_and_monitored(kb: KnowledgeBase) -> None:
    plan = kb.plan("o1")
    assert isinstance(plan, Plan)
    assert [op.name for op in plan.operators] == ["move_to", "open_to", "descend", "close", "lift", "hold"]
    descend = plan.operators[2]
    assert descend.monitor is not None and descend.monitor.step == 2
    assert descend.monitor.expectation == "force(zed) < 30"
    assert descend.monitor.record == ("position(zed)", "force(zed)")
    assert descend.monitor.justification.startswith("no_gripper_collision(")
    assert plan.operators[0].monitor is None
    # one entry per reported field of the theory's parameters (parameter_field/4); the point
    # and angle of the grasp are the move_to step's
    assert set(plan.params) >= {"opening_width_mm", "face_pair", "face_angle_deg", "grasp_shift_mm",
                                "closing_offset_mm"}
    assert not {"grasp_x_mm", "grasp_y_mm", "grasp_angle_deg"} & set(plan.params)
    assert set(plan.operators[0].args) >= {"x_mm", "y_mm", "angle_deg"}
    assert plan.params["opening_width_mm"] == pytest.approx(plan.operators[1].args["width_mm"])
    assert plan.proof_nodes >= 200 and plan.proof_depth >= 8
    text, graph = kb.explanation(plan)
    assert len(graph.node_ids) == plan.proof_nodes
    assert len(graph.edges) == plan.proof_nodes - 1
    assert text.startswith("grasp_object(g,o1)")
    assert plan.from_stored_plan is False


def test_check_is_done_in_prolog(kb: KnowledgeBase) -> None:
    plan = kb.plan("o1")
    assert kb.check(plan, 2, {"force(zed)": 12.0, "position(zed)": 1.0}).ok is True
    v = kb.check(plan, 2, STUB)
    assert v.ok is False and v.expectation == "force(zed) < 30" and v.step == 2


def test_refine_tunes_opening_width_and_persists(kb: KnowledgeBase, tmp_path: Path) -> None:
    plan = kb.plan("o1")
    w0 = plan.params["opening_width_mm"]
    ref = kb.refine(plan, 2, STUB, trial_id=7)
    assert ref.tuned == (("opening_width", "increase"),)
    assert ref.preferences and "increasing" in ref.preferences[0]
    assert ref.tuning_proof_text.startswith("PS_up(")
    assert ref.tuning_proof_graph.node_ids
    assert ref.learned_file == tmp_path / "learned.pl" and ref.learned_file.exists()
    again = kb.plan("o1")
    assert again.from_stored_plan is True
    assert again.params["opening_width_mm"] == pytest.approx(90.0)
    assert again.params["opening_width_mm"] > w0
    (pref,) = kb.preferences()
    assert (pref.parameter, pref.relation, pref.failure_point, pref.trial) == ("opening_width", "increasing", "l_low", "7")
    q = kb.quality_function("opening_width")
    assert q.quality[0] == 0.0 and q.quality[-1] == 1.0 and q.x[-1] == pytest.approx(90.0)
    assert "neighbour_gaps" in kb.rules_text("opening_width")


def test_stub_at_the_widest_opening_without_neighbour_is_unexplained(kb: KnowledgeBase) -> None:
    first = kb.refine(kb.plan("o1"), 2, STUB, trial_id=1)
    assert first.unexplained is False and first.tuned == (("opening_width", "increase"),)
    # only the object clearances were within their error bound: PS_up of the justification
    # itself is proved, with no suspect ranking; the preference holds where it was learned
    assert first.suspect_ranking == ()
    assert first.contexts and "roomy" in first.contexts[0]
    wide = kb.plan("o1")
    assert wide.params["opening_width_mm"] == pytest.approx(90.0)
    ref = kb.refine(wide, 2, STUB, trial_id=2)
    assert ref.unexplained is True
    assert ref.tuned == () and ref.preferences == () and ref.tuning_id is None
    assert ref.notes and ref.notes[0].startswith("unexplained: no test under no_gripper_collision")
    assert len(ref.suspect_ranking) == 4  # both object clearances, both neighbour gaps
    assert all("not within its error bound" in line for line in ref.suspect_ranking)
    assert ref.tuning_proof_text.startswith("unexplained: ")
    assert len(kb.preferences()) == 1  # nothing learned


def test_reload_gives_the_same_choices(kb: KnowledgeBase, tmp_path: Path) -> None:
    plan = kb.plan("o1")
    kb.refine(plan, 2, STUB, trial_id=1)
    chosen = kb.plan("o1").params
    kb2 = KnowledgeBase(tmp_path)
    kb2.assert_scene([ellipse("o1", 330.0, 0.0)], "o1", 10.0)
    assert kb2.plan("o1").params == chosen
    assert len(kb2.preferences()) == 1


def test_fresh_sets_learned_knowledge_aside(kb: KnowledgeBase, tmp_path: Path) -> None:
    kb.refine(kb.plan("o1"), 2, STUB, trial_id=1)
    kb2 = KnowledgeBase(tmp_path, fresh=True)
    assert kb2.kept_as is not None and kb2.kept_as.exists()
    assert kb2.preferences() == []


def test_corrupt_learned_file_is_a_theory_error_and_kept(tmp_path: Path) -> None:
    (tmp_path / "learned.pl").write_text("learned_order(opening_width, [).\n", encoding="utf-8")
    with pytest.raises(TheoryError, match="learned.pl"):
        KnowledgeBase(tmp_path)
    assert list(tmp_path.glob("learned.pl.corrupt-*"))


@pytest.mark.parametrize(
    ("vertices", "error", "message"),
    [
        (((0.0, 0.0), (1.0, 0.0)), TheoryError, "polygon_with_3_or_more_vertices"),
        # a polygon the geometry cannot take is a refusal with the reason (issue 16)
        (((0.0, 0.0), (0.0, 10.0), (10.0, 0.0)), PlanningError,
         "No grasp exists for o1 in the current scene: o1's polygon is not a simple CCW one: clockwise"),
    ],
)
def test_malformed_scene_is_refused(kb: KnowledgeBase, vertices: tuple, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        kb.assert_scene([Obj("o1", vertices)], "o1", 10.0)
    assert kb.plan("o1").target == "o1"  # the previous scene is intact


def test_no_grasp_is_a_planning_error(kb: KnowledgeBase) -> None:
    kb.assert_scene([Obj("o1", ((0.0, 0.0), (200.0, 0.0), (200.0, 150.0), (0.0, 150.0)))], "o1", 10.0)
    with pytest.raises(PlanningError, match="o1"):
        kb.plan("o1")


def test_bad_requests(kb: KnowledgeBase, tmp_path: Path) -> None:
    plan = kb.plan("o1")
    with pytest.raises(TheoryError, match="torque"):
        kb.check(plan, 2, {"torque": 1.0})
    with pytest.raises(TheoryError, match="nope"):
        kb.quality_function("nope")
    with pytest.raises(TheoryError, match="violated_expectation"):
        kb.refine(plan, 2, {"force(zed)": 1.0, "position(zed)": 1.0}, trial_id=2)
    with pytest.raises(ValueError, match="kb_dir"):
        KnowledgeBase(tmp_path / "missing")


def _files(folder: Path) -> dict[str, tuple[bytes, int]]:
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in folder.iterdir() if p.is_file()}


def test_repository_kb_is_never_written(kb: KnowledgeBase, tmp_path: Path) -> None:
    before = _files(REPO_KB)
    names = sorted(p.name for p in REPO_KB.iterdir())
    ref = kb.refine(kb.plan("o1"), 2, STUB, trial_id=3)
    assert ref.learned_file.parent == tmp_path and ref.learned_file.is_file()  # it did write
    assert sorted(p.name for p in REPO_KB.iterdir()) == names  # nothing added or removed
    assert _files(REPO_KB) == before                            # nothing rewritten


def test_a_stored_plan_gives_what_the_full_explanation_gave(kb: KnowledgeBase) -> None:
    full = kb.plan("o1")
    kb.assert_scene([ellipse("o1", 330.0, 0.0)], "o1", 10.0)
    stored = kb.plan("o1")
    assert (full.from_stored_plan, stored.from_stored_plan) == (False, True)
    assert stored.params == full.params
    assert stored.operators == full.operators
    assert (stored.proof_nodes, stored.proof_depth) == (full.proof_nodes, full.proof_depth)
    (text_f, graph_f), (text_s, graph_s) = kb.explanation(full), kb.explanation(stored)
    assert graph_s.edges == graph_f.edges
    # the same proof, up to the names of its variables (labels are cut at 100 characters)
    assert [_until_a_variable(s) for s in graph_s.labels] == [_until_a_variable(s) for s in graph_f.labels]
    assert [_until_a_variable(s) for s in text_s.splitlines()] == [_until_a_variable(s) for s in text_f.splitlines()]


def _until_a_variable(label: str) -> str:
    return re.split(r"\b_[A-Z]?\d+\b", label)[0]


def test_plan_details_are_fetched_once_and_kept(kb: KnowledgeBase) -> None:
    plan = kb.plan("o1")
    assert plan.operators is plan.operators
    assert plan.proof_nodes == plan.proof_nodes > 0
