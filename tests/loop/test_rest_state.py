"""Every trial starts from the rest state (grasper/rig.py): nothing a trial did reaches
the next plan.  With learning off, a scene's plan is the initial theory's plan for that
scene after a success, after a violated expectation and after an error inside a trial."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from grasper.errors import ArmError
from grasper.experiment import RunConfig, guarded_trial, make_planner, one_trial, open_rig
from grasper.kb import KnowledgeBase
from grasper.records import TrialRecord
from grasper.rig import REST_OPENING_MM

SEED = 21
SCENE = 5  # the scene planned again and again


class _SilentLineDuringDescent:
    """The arm, except that the serial line dies at the first descent (an error mid-trial)."""

    def __init__(self, arm: Any) -> None:
        self._arm = arm
        self.failed = False

    def __getattr__(self, name: str) -> Any:
        return getattr(self._arm, name)

    def descend(self, *args: Any, **kwargs: Any) -> Any:
        if not self.failed:
            self.failed = True
            raise ArmError("no reply on the serial line (injected)")
        return self._arm.descend(*args, **kwargs)


def _at_rest(arm: Any) -> None:
    assert abs(arm.opening_mm - REST_OPENING_MM) <= 1.0, f"gripper not closed at rest: {arm.opening_mm} mm"


def test_no_learn_plan_is_the_same_after_a_success_a_violation_and_an_error(tmp_path: Path) -> None:
    kb_dir = tmp_path / "kb"
    kb_dir.mkdir()
    cfg = RunConfig(trials=1, seed=SEED, kb_dir=kb_dir, fresh=True, learn=False, clutter="low", progress=False)
    kb = KnowledgeBase(kb_dir, fresh=True)
    planner = make_planner(cfg, kb)
    plans: dict[str, dict[str, Any]] = {}
    with open_rig(cfg.rig()) as rig:
        _at_rest(rig.arm)
        plans["first"] = one_trial(SCENE, cfg, kb, planner, rig).params
        history: list[TrialRecord] = []
        success = violation = False
        for index in range(8):  # the seeded sequence's first success and first violation
            record = one_trial(index, cfg, kb, planner, rig)
            history.append(record)
            _at_rest(rig.arm)
            if record.success and not success:
                success = True
                plans["after a success"] = one_trial(SCENE, cfg, kb, planner, rig).params
            if record.violation is not None and not violation:
                violation = True
                plans["after a violation"] = one_trial(SCENE, cfg, kb, planner, rig).params
        assert success and violation, [(r.index, r.success, r.violation) for r in history]
        arm = rig.arm
        rig.arm = _SilentLineDuringDescent(arm)  # type: ignore[assignment]
        errored = guarded_trial(0, cfg, kb, planner, rig)
        rig.arm = arm
        assert errored.outcome.startswith("error:") and "injected" in errored.outcome
        _at_rest(rig.arm)
        plans["after an error"] = one_trial(SCENE, cfg, kb, planner, rig).params
    assert len(plans) == 4
    first = plans["first"]
    assert first, "the scene should have a plan"
    for when, params in plans.items():
        assert params == first, f"the plan {when} differs from the first: {params} vs {first}"
