"""`grasper explain`'s report: perceive one picture, plan it, and say what was chosen and why.

Planner side: it sees the scene only through the picture it is given (the runner,
:func:`grasper.experiment.explain_scene`, takes it with the simulated camera).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from grasper.calibration import CameraCalibration
from grasper.errors import PlanningError
from grasper.hand_eye import HandEye
from grasper.kb import KnowledgeBase
from grasper.perception import perceive
from grasper.rig import REST_OPENING_MM

__all__ = ["explain_picture"]


def explain_picture(image: np.ndarray, calibration: CameraCalibration, kb_dir: Path, scene: str,
                    workcell: str | None = None) -> str:
    """The explanation report of the picture (nothing is executed); `scene` is its first line.

    With `workcell`, the picture is moved by the hand-eye offset the KB holds for it
    (:mod:`grasper.hand_eye`), as a trial on that workcell would be.
    """
    seen = perceive(image, calibration)
    out = [scene]
    for o in seen.objects:
        out.append(f"  {o.name}: {o.n}-gon, approximation error {o.hausdorff_mm:.2f} mm, area {o.area_mm2:.0f} mm^2")
    if seen.outcome != "ok":
        out.append(f"perception outcome: {seen.outcome} (no plan)")
        return "\n".join(out)
    kb = KnowledgeBase(kb_dir)
    eye = HandEye(kb, workcell) if workcell else None
    if eye is not None and eye.fit.used:
        seen = eye.correct(seen)
        out.append(f"hand-eye offset of {workcell}: ({eye.fit.dx_mm:.2f}, {eye.fit.dy_mm:.2f}) mm, fitted to "
                   f"{eye.fit.used} looks; the scene is planned moved by it")
    kb.assert_scene(seen.objects, seen.target, REST_OPENING_MM)  # the rest state (grasper.rig)
    try:
        plan = kb.plan(seen.target)
    except PlanningError as err:
        out.append(f"no plan: {err}")
        return "\n".join(out)
    out.append("")
    out.append(f"plan for {plan.target} ({'stored generalized plan' if plan.from_stored_plan else 'full proof'}, "
               f"{plan.proof_nodes} nodes, depth {plan.proof_depth}):")
    for k, v in plan.params.items():
        out.append(f"  {k} = {v:.2f}" if isinstance(v, float) else f"  {k} = {v}")
    out.append("")
    out.append("operators and monitors:")
    for op in plan.operators:
        args = ", ".join(f"{k}={v:.1f}" for k, v in op.args.items())
        out.append(f"  {op.name}({args})")
        if op.monitor is not None:
            m = op.monitor
            out.append(f"      expect {m.expectation}; until {m.termination}; because {m.justification}")
    out.append("")
    out.append("why these parameter values (current rules):")
    for param in kb.parameters():  # the theory's parameters: no code names one
        out.append(kb.rules_text(param.name))
    out.append("")
    out.append("explanation:")
    out.append(kb.explanation(plan)[0])
    return "\n".join(out)
