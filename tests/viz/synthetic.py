"""A small synthetic run for the recording tests: real plan, trace and record types, a
stand-in knowledge base, no simulator (fast and deterministic).

Trial 0: the close monitor is violated (the fingers closed to 12.8 mm where 27.3 +- 4 was
expected) and the tuning raises ``toy_width``.  Trial 1: a success, no tuning.  Trial 2:
refused (no plan, only an outcome).  The theory's parameters are ``toy_width`` (mm) and
``toy_faces`` (no unit): names no code of the view knows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from grasper.calibration import CameraCalibration
from grasper.executor import Execution, StepResult
from grasper.kb import (
    Monitor,
    Operator,
    Parameter,
    Preference,
    ProofGraph,
    QualityFunction,
    Refinement,
)
from grasper.records import TrialRecord, Violation
from grasper.rtx.host.kinematics import TablePose
from grasper.rtx.host.trace import Sample, Trace

PARAMETERS = [Parameter("toy_width", "continuous", "mm"), Parameter("toy_faces", "discrete", "")]
X, Y, A = 330.0, 5.0, 30.0  # the grasp pose, table mm / deg
OPEN_MM, FACES_MM, TOL_MM = 60.0, 27.3, 4.0
JUSTIFICATION = "stable_grasp(g,o1,f1,f3,3.1,0)"
EXPLANATION_TEXT = "\n".join([
    "grasp_object(g,o1)  [grasp_object]",
    "  gripper(g)",
    "  grasp_configuration(g,o1,f1,f3,3.14159265,330.0,5.0,30.0,1,1,0,0,330.0,5.0,330.0,5.0,27.3,60.0)"
    "  [grasp_configuration]",
    "    chosen_toy_width(g,330.0,5.0,30.0,o1,60.0)  [parameter toy_width, rule r_1, value l_high]",
    "      max_gripper_opening(g,90.0)",
    "      lt(59.99999991,90.0)",
    "    stable_grasp(g,o1,f1,f3,3.1,0)  [stable_grasp]",
    "      face_angle(o1,f1,f3,3.14159265)",
])
EXPLANATION_GRAPH = ProofGraph(
    node_ids=tuple(f"n{i}" for i in range(8)),
    labels=tuple(line.strip().split("  [")[0] for line in EXPLANATION_TEXT.splitlines()),
    edges=(("n0", "n1"), ("n0", "n2"), ("n2", "n3"), ("n3", "n4"), ("n3", "n5"), ("n2", "n6"),
           ("n6", "n7")))
TUNING_GRAPH = ProofGraph(("n0", "n1", "n2"), ("ps_up(le('Q1','Q2')) <= root",
                                              "q_up('Q9') <= general_qualitative_inference",
                                              "pp('Q9',toy_width) <= plan_parameter"),
                          (("n0", "n1"), ("n1", "n2")))


def plan() -> SimpleNamespace:
    mon = Monitor
    ops = (Operator("move_to", {"x_mm": X, "y_mm": Y, "z_mm": 40.0, "angle_deg": A}, None),
           Operator("open_to", {"width_mm": OPEN_MM}, None),
           Operator("descend", {"z_mm": 1.0}, mon(2, ("force(zed)",), "force(zed) < 30", "position(zed) =< 1.0",
                                                   "no_gripper_collision(g,o1,330.0,5.0,30.0,1,1,0,0,60.0)")),
           Operator("close", {}, mon(3, ("opening",), f"|opening - {FACES_MM}| =< {TOL_MM}",
                                     "stalled(gripper)", JUSTIFICATION)),
           Operator("lift", {"z_mm": 60.0}, mon(4, ("opening_change",), "opening_change =< 2.0",
                                                "position(zed) >= 60.0", JUSTIFICATION)))
    # what log_trial reads of a grasper.kb.Plan (whose details the KB fetches lazily)
    return SimpleNamespace(plan_id="p1", target="o1", params={"face_pair": "f1-f3"}, operators=ops,
                           from_stored_plan=False, proof_nodes=8, proof_depth=3)


def _trace(op: str, n: int, dt: float, height: tuple[float, float], opening: tuple[float, float],
           force: int = 5, before: float = 0.0) -> Trace:
    hs, os_ = np.linspace(*height, n), np.linspace(*opening, n)
    samples = tuple(Sample(dt * (k + 1), float(hs[k]), force, float(os_[k]), 0) for k in range(n))
    return Trace(op, samples, False, "target", before, float(hs[-1]), force, float(os_[-1]))


def execution(final_opening_mm: float, violated: bool) -> Execution:
    """move_to, open_to (no samples), descend (1.0 s), close (1.6 s) [, lift (0.8 s)]."""
    pose = TablePose(X, Y, 1.0, A)
    close = _trace("close", 16, 0.1, (1.0, 1.0), (OPEN_MM, final_opening_mm), before=OPEN_MM)
    close = Trace("close", close.samples, True, "stall:fingers", OPEN_MM, 1.0, 0, final_opening_mm)
    steps = [StepResult(0, "move_to", {}, {}, Trace("move_to", (), False, "target", 0.0, 40.0, 0, 0.0)),
             StepResult(1, "open_to", {}, {}, Trace("open_to", (), False, "target", 0.0, 40.0, 0, OPEN_MM)),
             StepResult(2, "descend", {}, {"force(zed)": 8.0}, _trace("descend", 10, 0.1, (40.0, 1.0),
                                                                      (OPEN_MM, OPEN_MM), force=8), pose=pose),
             StepResult(3, "close", {}, {"opening": final_opening_mm}, close, ok=not violated)]
    if violated:
        v = Violation(3, "close", f"|opening - {FACES_MM}| =< {TOL_MM}", JUSTIFICATION,
                      {"opening": final_opening_mm})
        return Execution(steps, v)
    steps.append(StepResult(4, "lift", {}, {"opening_change": 0.0},
                            _trace("lift", 8, 0.1, (1.0, 60.0), (final_opening_mm, final_opening_mm),
                                   before=final_opening_mm)))
    return Execution(steps, None)


def refinement() -> Refinement:
    return Refinement("tuning_1", JUSTIFICATION, "PS_up(le('Q1','Q2'))\n  q_up('Q9')\n",
                      TUNING_GRAPH, (("toy_width", "increase"),), ("toy_width toy_width_pref_1: <l_low, l_high, increasing>",),
                      (), Path("learned.pl"))


@dataclass
class StandInKB:
    """What log_trial asks of a knowledge base, with two toy parameters."""

    tuned: bool = False
    calls: list[str] = field(default_factory=list)

    def parameters(self) -> list[Parameter]:
        return list(PARAMETERS)

    def explanation(self, plan: object) -> tuple[str, ProofGraph]:
        return EXPLANATION_TEXT, EXPLANATION_GRAPH

    def preferences(self) -> list[Preference]:
        if not self.tuned:
            return []
        return [Preference("toy_width", "toy_width_pref_1", "l_low", "l_high", "increasing", "l_low",
                           "t0", "|opening - 27.3| =< 4.0", "tuning_1")]

    def quality_function(self, name: str) -> QualityFunction:
        self.calls.append(name)
        x = tuple(np.linspace(30.0, 90.0, 5))
        q = tuple(np.linspace(0.0, 1.0, 5)) if self.tuned and name == "toy_width" else (0.0,) * 5
        return QualityFunction(name, x, q, (("l_low", 30.0, 0.0), ("l_high", 90.0, q[-1])), chosen=60.0)


def objects() -> list[SimpleNamespace]:
    square = np.array([[315.0, -10.0], [345.0, -10.0], [345.0, 20.0], [315.0, 20.0]])
    return [SimpleNamespace(name="o1", vertices_mm=tuple(map(tuple, square)), contour_mm=square)]


def image_and_calibration() -> tuple[np.ndarray, CameraCalibration]:
    cal = CameraCalibration.nominal()
    return np.full((cal.height_px, cal.width_px), 128, dtype=np.uint8), cal


def record(index: int, success: bool, ex: Execution | None, tuned: bool) -> TrialRecord:
    return TrialRecord(index=index, piece="toy", scene={}, success=success,
                       outcome="held" if success else "not held",
                       violation=ex.violation if ex is not None else None,
                       tuned=[{"parameter": "toy_width", "direction": "increase"}] if tuned else [])
