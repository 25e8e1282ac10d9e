"""`grasper explain`: one scene's proof, parameters and monitors, from the initial KB."""

from __future__ import annotations

import re
from pathlib import Path

from grasper.experiment import explain_scene


def test_explain_reports_the_plan_its_monitors_and_the_rules(tmp_path: Path) -> None:
    text = explain_scene(seed=3, trial=0, kb_dir=tmp_path)
    assert "plan for o1 (full proof" in text
    assert "opening_width_mm = " in text and "face_pair = f" in text
    assert "expect force(zed) < 30" in text and "because no_gripper_collision(" in text
    assert "chosen_opening_width" in text  # the parameter rules that made the choice
    # the explanation itself follows: the proof tree, one line per node of the plan's proof
    nodes = re.search(r"plan for o1 \(full proof, (\d+) nodes", text)
    assert nodes is not None
    _, sep, explanation = text.partition("\nexplanation:\n")
    assert sep and explanation.startswith("grasp_object(g,o1)")
    assert len(explanation.strip("\n").splitlines()) == int(nodes.group(1))
