"""Proofs a person can read: leaves folded into their rule node, numbers rounded, the
failure's path highlighted, laid out as an indented tree.

An explanation has hundreds of nodes, most of them leaves (scene facts, thresholds,
calculations, tests).  :func:`readable_graph` keeps the nodes that have children and
folds each one's leaves into its label, a line each (at most :data:`MAX_FOLDED`), so the
graph shows the *rules* of the proof.  Numbers with more than two decimals are rounded
(:func:`round_numbers`); the exact values are in the JSON results.  Nodes are placed as
an indented tree (depth to the right, preorder down), so labels never overlap, and the
view's force layout is switched off (:mod:`grasper.viz.blueprint`).

Highlighting: the path through the tree from the violated expectation's justification to
the node of each tuned parameter (explanation), or from the tuning proof's root to each
tuned parameter's ``pp(Q, Parameter)`` (tuning proof).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from grasper.viz.plot2d import format_number

__all__ = ["MAX_FOLDED", "ReadableGraph", "round_numbers", "node_tags", "readable_graph",
           "path_between"]

MAX_FOLDED = 4  # leaves shown in their rule node's label; the rest are counted
_FLOAT = re.compile(r"(?<![\w.])-?\d+\.\d{3,}(?:[eE][-+]?\d+)?")
_QUOTED_Q = re.compile(r"'(Q\d+)'")
_LINE_UNITS = 22.0  # graph units per label line
_INDENT_UNITS = 60.0  # graph units per tree level
_HEAD_CHARS, _LEAF_CHARS = 90, 70  # longer labels are cut (the text tab has them whole)
GREY, ORANGE, RED, GREEN = [150, 160, 175], [235, 140, 20], [215, 30, 30], [40, 160, 60]


def round_numbers(text: str, digits: int = 2) -> str:
    """Round every number with more than two decimals; unquote quantity names.

    >>> round_numbers("face(o1,f1,317.67667099336694,-24.43997) lt(26.080257,60.0)")
    'face(o1,f1,317.68,-24.44) lt(26.08,60.0)'
    >>> round_numbers("le('Q31','Q32') r_opening_width_0_1")
    'le(Q31,Q32) r_opening_width_0_1'
    """
    out = _FLOAT.sub(lambda m: format_number(float(m.group(0)), digits), text)
    return _QUOTED_Q.sub(r"\1", out)


def node_tags(text: str, labels: Sequence[str]) -> list[str]:
    """Each node's tag (``[grasp_configuration]``, ``[parameter opening_width, ...]``) from
    the explanation text, whose lines are the nodes in the same preorder as the graph.

    Empty tags if the text does not line up with the labels (nothing is guessed).

    >>> node_tags("a(1)  [r1]\\n  b(2)\\n", ["a(1)", "b(2)"])
    ['[r1]', '']
    >>> node_tags("a(1)\\n", ["a(1)", "b(2)"])
    ['', '']
    """
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if len(lines) != len(labels) or not all(ln.startswith(lb) for ln, lb in zip(lines, labels, strict=True)):
        return [""] * len(labels)
    return [ln[len(lb):].strip() for ln, lb in zip(lines, labels, strict=True)]


@dataclass(frozen=True, slots=True)
class ReadableGraph:
    """A proof graph ready to log: kept nodes, folded labels, positions and colours."""

    node_ids: tuple[str, ...]
    labels: tuple[str, ...]
    edges: tuple[tuple[str, str], ...]
    positions: tuple[tuple[float, float], ...]
    colors: tuple[list[int], ...]
    highlighted: frozenset[str]
    folded: int  # leaves folded into their rule nodes


def path_between(parent: dict[str, str], a: str, b: str) -> list[str]:
    """The tree path from node a to node b (through their lowest common ancestor).

    >>> path_between({"b": "a", "c": "a", "d": "c"}, "b", "d")
    ['b', 'a', 'c', 'd']
    """
    up_a = [a]
    while up_a[-1] in parent:
        up_a.append(parent[up_a[-1]])
    up_b = [b]
    while up_b[-1] in parent and up_b[-1] not in up_a:
        up_b.append(parent[up_b[-1]])
    if up_b[-1] not in up_a:
        return []
    lca = up_b[-1]
    return up_a[: up_a.index(lca) + 1] + list(reversed(up_b[:-1]))


def readable_graph(node_ids: Sequence[str], labels: Sequence[str],
                   edges: Sequence[tuple[str, str]], *, tags: Sequence[str] = (),
                   start: Callable[[str, str], bool] | None = None,
                   targets: Callable[[str, str], bool] | None = None) -> ReadableGraph:
    """Fold leaves, round numbers, lay out, and highlight start -> each target.

    ``start`` and ``targets`` are called with (label, tag) of every node; the first node
    ``start`` accepts is the path's start (the root if none), every node ``targets``
    accepts is a target (a folded one counts as its rule node).
    """
    ids = list(node_ids)
    tag_of = dict(zip(ids, list(tags) + [""] * (len(ids) - len(tags)), strict=True))
    label_of = dict(zip(ids, labels, strict=True))
    children: dict[str, list[str]] = {i: [] for i in ids}
    parent: dict[str, str] = {}
    for a, b in edges:
        children[a].append(b)
        parent[b] = a
    root = next((i for i in ids if i not in parent), ids[0] if ids else "")
    keep = [i for i in ids if children[i] or i == root]
    owner = {i: (i if i in keep else parent.get(i, root)) for i in ids}
    hit = [owner[i] for i in ids if targets is not None and targets(label_of[i], tag_of[i])]
    first = next((owner[i] for i in ids if start is not None and start(label_of[i], tag_of[i])), root)
    on_path = {n for t in hit for n in path_between(parent, first, t)}
    text = {i: _folded_label(label_of[i], tag_of[i], [label_of[c] for c in children[i] if c not in keep])
            for i in keep}
    positions = _indented_layout(keep, parent, text, root)
    colors = tuple(RED if i == first and hit else GREEN if i in hit else ORANGE if i in on_path else GREY
                   for i in keep)
    kept = set(keep)
    return ReadableGraph(tuple(keep), tuple(text[i] for i in keep),
                         tuple((a, b) for a, b in edges if a in kept and b in kept),
                         tuple(positions[i] for i in keep), colors, frozenset(on_path | set(hit)),
                         len(ids) - len(keep))


def _short(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _folded_label(label: str, tag: str, leaves: Sequence[str]) -> str:
    head = _short(round_numbers(label) + (f"  {round_numbers(tag)}" if tag else ""), _HEAD_CHARS)
    lines = [head] + [f"  · {_short(round_numbers(lf), _LEAF_CHARS)}" for lf in leaves[:MAX_FOLDED]]
    if len(leaves) > MAX_FOLDED:
        lines.append(f"  · … {len(leaves) - MAX_FOLDED} more")
    return "\n".join(lines)


def _indented_layout(keep: Sequence[str], parent: dict[str, str], text: dict[str, str],
                     root: str) -> dict[str, tuple[float, float]]:
    """Depth to the right, preorder downwards, each node as tall as its label."""
    depth: dict[str, int] = {}
    for i in keep:  # preorder: a parent comes before its children
        depth[i] = 0 if i == root or i not in parent else depth.get(parent[i], -1) + 1
    out, y = {}, 0.0
    for i in keep:
        n = text[i].count("\n") + 1
        out[i] = (depth[i] * _INDENT_UNITS, y + 0.5 * (n - 1) * _LINE_UNITS)
        y += (n + 0.6) * _LINE_UNITS
    return out
