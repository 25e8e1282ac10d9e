"""`grasper fleet`: K workcells learning into one shared knowledge base on Ray (issue 14).

One Ray actor, :class:`KbOwner`, owns the shared KB: it is the one learner (it holds the
KB folder's lock, :mod:`grasper.kb_lock`) and the one Prolog that plans, checks and tunes
for every workcell.  Each workcell is a Ray task in a fresh process with its own simulated
rig (its own workcell seed, so its own calibration errors and scenes); it perceives,
executes and scores there and asks the owner to plan, to check each monitored expectation
and, after a violation, to refine.  The owner's calls run one at a time, each whole (the
scene is asserted and planned in one call, and asserted again before that plan's
refinement), so every preference is posted through ``post_preference/7`` and its
consistency conditions decide a conflict with what other workcells learned; nothing
learned is written anywhere else, so nothing is lost, and every plan is made with what the
whole fleet has learned up to then.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["KbOwner", "run_fleet"]


@dataclass(frozen=True, slots=True)
class _Object:
    """A perceived object as the KB reads it (name, n-gon vertices in mm)."""

    name: str
    vertices_mm: tuple[tuple[float, float], ...]


class KbOwner:
    """The shared KB's one owner (a Ray actor): plans, checks and refines for every workcell."""

    def __init__(self, kb_dir: str, fresh: bool = True) -> None:
        from grasper.kb import KnowledgeBase

        logging.basicConfig(level=logging.ERROR)
        self.kb = KnowledgeBase(Path(kb_dir), fresh=fresh)
        self.kb._hold()  # the one learner of this KB from the start
        self._scenes: dict[str, tuple[list[_Object], str, float]] = {}
        self.log: list[dict[str, Any]] = []  # every plan and refinement, in the order the owner ran them

    def plan(self, objects: list[_Object], target: str, opening_mm: float, trial: str) -> Any:
        """Assert the scene and plan in one call; the plan with its operators and proof size fetched."""
        self.kb.assert_scene(objects, target, opening_mm)
        self.log.append({"event": "plan", "trial": trial, "preferences": len(self.kb.preferences())})
        plan = self.kb.plan(target)
        plan.operators, plan.proof_nodes  # noqa: B018 - fetched here, where the plan lives
        self._scenes[plan.plan_id] = (objects, target, opening_mm)
        if len(self._scenes) > 400:
            self._scenes.pop(next(iter(self._scenes)))
        return plan

    def check(self, plan: Any, step: int, readings: dict[str, float]) -> Any:
        return self.kb.check(plan, step, readings)

    def refine(self, plan: Any, step: int, readings: dict[str, float], trial_id: str) -> Any:
        """Tune in the plan's own scene (another workcell may have asserted its own since)."""
        objects, target, opening = self._scenes[plan.plan_id]
        self.kb.assert_scene(objects, target, opening)
        refinement = self.kb.refine(plan, step, readings, trial_id)
        self.log.append({"event": "refine", "trial": trial_id, "posted": len(refinement.preferences),
                         "preferences": len(self.kb.preferences())})
        return refinement

    def events(self) -> list[dict[str, Any]]:
        return list(self.log)

    def preferences(self) -> list[Any]:
        return self.kb.preferences()

    def learned_file(self) -> str:
        return str(self.kb.learned_file)


class _RemoteKb:
    """The owner, seen from a workcell as its KB and its planner."""

    def __init__(self, owner: Any, workcell: int) -> None:
        self.owner = owner
        self.workcell = workcell
        self.index = 0  # the trial under way (set by the workcell's loop)

    @property
    def trial(self) -> str:
        return f"w{self.workcell}-t{self.index}"

    def _get(self, ref: Any) -> Any:
        import ray

        return ray.get(ref)

    def plan(self, objects: Any, target: str, gripper_opening_mm: float) -> Any:
        objs = [_Object(o.name, tuple((float(x), float(y)) for x, y in o.vertices_mm)) for o in objects]
        return self._get(self.owner.plan.remote(objs, target, float(gripper_opening_mm), self.trial))

    def check(self, plan: Any, step: int, readings: Any) -> Any:
        return self._get(self.owner.check.remote(plan, step, dict(readings)))

    def refine(self, plan: Any, step: int, readings: Any, trial_id: str) -> Any:
        """Refine at the owner, the trial named by its workcell too (``trial_id`` is the index's)."""
        return self._get(self.owner.refine.remote(plan, step, dict(readings), self.trial))

    def observe(self, plan: Any, success: bool) -> None:
        """GRASPER learns from violated expectations only."""

    def preferences(self) -> list[Any]:
        return self._get(self.owner.preferences.remote())


def _workcell(owner: Any, seed: int, trials: int, clutter: str, pieces: str, piece_size_mm: float) -> list[dict]:
    """One workcell's trials against the shared KB; each record with the time it ended."""
    from dataclasses import asdict

    from grasper.experiment import RunConfig, guarded_trial, open_rig

    logging.basicConfig(level=logging.ERROR)
    cfg = RunConfig(trials=trials, seed=seed, kb_dir=Path("."), learn=True, pieces=pieces,
                    piece_size_mm=piece_size_mm, clutter=clutter, progress=False)
    kb = _RemoteKb(owner, seed)
    out = []
    with open_rig(cfg.rig()) as rig:
        for index in range(trials):
            kb.index = index
            record = guarded_trial(index, cfg, kb, kb, rig)  # type: ignore[arg-type]
            out.append(asdict(record) | {"workcell": seed, "ended": time.time()})
    return out


def run_fleet(*, seeds: tuple[int, ...], trials: int, kb_dir: Path, clutter: str = "low",
              pieces: str = "train", piece_size_mm: float = 60.0, fresh: bool = True,
              alone: bool = True) -> dict[str, Any]:
    """Run one workcell per seed on a local Ray, all learning into `kb_dir` through one owner.

    With `alone`, the first seed's workcell also runs alone from a fresh KB (in parallel),
    for the fleet's learning curve against one cell's.
    """
    import ray

    started = not ray.is_initialized()
    if started:
        ray.init(address="local", num_cpus=len(seeds) + 2, include_dashboard=False, log_to_driver=False,
                 logging_level=logging.WARNING)
    try:
        owner = ray.remote(num_cpus=1)(KbOwner).remote(str(Path(kb_dir).resolve()), fresh)
        # not retried: a workcell run again would repeat its trials against what it already taught the KB
        cell = ray.remote(num_cpus=1, max_calls=1, max_retries=0)(_workcell)
        refs = [cell.remote(owner, s, trials, clutter, pieces, piece_size_mm) for s in seeds]
        alone_ref = None
        if alone:  # the first workcell's seed, alone from a fresh KB of its own: `grasper trials`
            from grasper.sweep import SweepCell, run_sweep_cell

            one = SweepCell(seeds[0], clutter, pieces, "grasper", trials, piece_size_mm)
            alone_ref = ray.remote(num_cpus=1, max_calls=1)(run_sweep_cell).remote(one)
        records: list[dict[str, Any]] = []
        failed: list[dict[str, Any]] = []
        for seed, ref in zip(seeds, refs, strict=True):
            try:
                records += ray.get(ref)
            except ray.exceptions.RayTaskError as err:  # reported, and the other workcells' records kept
                failed.append({"workcell": seed, "error": str(err).strip().splitlines()[-1]})
            except ray.exceptions.WorkerCrashedError as err:
                failed.append({"workcell": seed, "error": f"the workcell's process died: {err}"})
        alone_trials = ray.get(alone_ref)["trials"] if alone_ref is not None else None
        prefs = ray.get(owner.preferences.remote())
        learned_file = ray.get(owner.learned_file.remote())
        events = ray.get(owner.events.remote())
        ray.kill(owner)
    finally:
        if started:
            ray.shutdown()
    records.sort(key=lambda r: r["ended"])
    summary = {"fleet": curve_summary(records)}
    if alone_trials is not None:
        summary[f"alone (workcell {seeds[0]})"] = curve_summary(alone_trials)
    return {"seeds": list(seeds), "trials_per_workcell": trials, "clutter": clutter, "pieces": pieces,
            "summary": summary, "trials": records, "preferences": [str(p) for p in prefs],
            "learned_file": learned_file, "events": events, "failed_workcells": failed}


def curve_summary(trials: list[dict[str, Any]]) -> dict[str, Any]:
    """Success, trials to a rolling 90 % (10 trials) and failures per mode of trials in order."""
    from collections import Counter

    from grasper.compare import failure_mode
    from grasper.stats import trials_to_rolling

    ok = [bool(t["success"]) for t in trials]
    modes = Counter(failure_mode(t["violation"]["expectation"]) for t in trials if t.get("violation"))
    return {"trials": len(ok), "successes": sum(ok), "trials_to_rolling_90": trials_to_rolling(ok),
            "failures_by_mode": dict(modes), "curve": ok}
