"""Readable proof graphs: leaves folded, numbers rounded, the failure's path highlighted."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

import pytest

from grasper.viz.proof_view import GREEN, ORANGE, RED, node_tags, readable_graph

from . import synthetic as syn


def _graph(**kw):  # type: ignore[no-untyped-def]
    g = syn.EXPLANATION_GRAPH
    return readable_graph(g.node_ids, g.labels, g.edges, tags=node_tags(syn.EXPLANATION_TEXT, g.labels), **kw)


def test_leaves_fold_into_their_rule_node() -> None:
    rg = _graph()
    assert rg.node_ids == ("n0", "n2", "n3", "n6") and rg.folded == 4
    assert rg.edges == (("n0", "n2"), ("n2", "n3"), ("n2", "n6"))
    label = dict(zip(rg.node_ids, rg.labels, strict=True))["n3"]
    assert label.splitlines() == ["chosen_toy_width(g,330.0,5.0,30.0,o1,60.0)  [parameter toy_width, rule r_1, value l_high]",
                                  "  · max_gripper_opening(g,90.0)", "  · lt(60,90.0)"]


def test_rows_never_overlap() -> None:
    rg = _graph()
    half = [11.0 * (label.count("\n") + 1) for label in rg.labels]  # 22 graph units a line
    tops = [y - h for (_, y), h in zip(rg.positions, half, strict=True)]
    bottoms = [y + h for (_, y), h in zip(rg.positions, half, strict=True)]
    assert all(b < t for b, t in zip(bottoms, tops[1:], strict=False))


def test_the_path_from_the_justification_to_the_tuned_parameter_is_highlighted() -> None:
    rg = _graph(start=lambda label, tag: label == syn.JUSTIFICATION,
                targets=lambda label, tag: tag.startswith("[parameter toy_width,"))
    color = dict(zip(rg.node_ids, rg.colors, strict=True))
    assert (color["n6"], color["n2"], color["n3"]) == (RED, ORANGE, GREEN)  # start, via, parameter
    assert color["n0"] not in (RED, ORANGE, GREEN) and rg.highlighted == {"n6", "n2", "n3"}


def test_without_a_tuning_nothing_is_highlighted() -> None:
    rg = _graph(start=lambda label, tag: label == syn.JUSTIFICATION)
    assert rg.highlighted == frozenset() and RED not in rg.colors


@pytest.fixture(scope="module")
def explanation() -> tuple[str, object]:
    from grasper.kb import KnowledgeBase

    kb = KnowledgeBase(Path(tempfile.mkdtemp()), fresh=True)
    from types import SimpleNamespace

    square = ((310.0, -12.0), (350.0, -12.0), (350.0, 12.0), (310.0, 12.0))
    kb.assert_scene([SimpleNamespace(name="o1", vertices_mm=square)], "o1", 10.0)
    return kb.explanation(kb.plan("o1"))


def test_a_real_explanation_shrinks_to_its_rules_and_lines_up_with_its_text(explanation) -> None:  # type: ignore[no-untyped-def]
    text, g = explanation
    tags = node_tags(text, g.labels)
    assert tags[0] == "[grasp_object]" and any(t.startswith("[parameter opening_width,") for t in tags)
    rg = readable_graph(g.node_ids, g.labels, g.edges, tags=tags)
    assert len(rg.node_ids) * 3 < len(g.node_ids)  # well over two thirds are leaves
    assert not re.search(r"\d\.\d{3,}", " ".join(rg.labels))
