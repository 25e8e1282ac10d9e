"""`grasper fleet`: K workcells learning into one shared knowledge base on Ray (issue 14).

One Ray actor, :class:`KbOwner`, owns the shared KB: it is the one learner (it holds the
KB folder's lock, :mod:`grasper.kb_lock`) and the one Prolog that plans, checks and tunes
for every workcell.  Each workcell is a Ray task in a fresh process with its own simulated
rig (its own workcell seed, so its own calibration errors and scenes); it perceives,
executes and scores there and asks the owner to plan, to check each monitored expectation
and, after a violation, to refine.  The owner's calls run one at a time, each whole (the
scene is asserted and planned in one call, and asserted again before that plan's
refinement), so every preference is posted through ``post_preference/7`` and its
consistency conditions decide a conflict with what other workcells learned.  Each
workcell's hand-eye offset (:mod:`grasper.hand_eye`) is its own: its looks are kept in the
shared KB's ``hand_eye.pl`` under the workcell's name, through the owner too.  Nothing
learned is written anywhere else, so nothing is lost, and every plan is made with what the
whole fleet has learned up to then.
"""

from __future__ import annotations

import logging
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["KbOwner", "run_fleet", "run_fleets"]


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

    def hand_eye_looks(self, workcell: str) -> list[tuple[int, float, float]]:
        return self.kb.hand_eye_looks(workcell)

    def save_hand_eye(self, workcell: str, looks: list[tuple[int, float, float]],
                      offset: tuple[float, float, int]) -> str:
        """A workcell's hand-eye looks and offset, into the shared KB's file (each workcell its own)."""
        return str(self.kb.save_hand_eye(workcell, looks, offset))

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

    def hand_eye_looks(self, workcell: str) -> list[tuple[int, float, float]]:
        return self._get(self.owner.hand_eye_looks.remote(workcell))

    def save_hand_eye(self, workcell: str, looks: Any, offset: tuple[float, float, int]) -> str:
        return self._get(self.owner.save_hand_eye.remote(workcell, list(looks), tuple(offset)))


def _workcell(owner: Any, seed: int, trials: int, clutter: str, pieces: str, piece_size_mm: float) -> list[dict]:
    """One workcell's trials against the shared KB; each record with the time it ended."""
    from dataclasses import asdict

    from grasper.experiment import RunConfig, guarded_trial, open_rig
    from grasper.hand_eye import HandEye

    logging.basicConfig(level=logging.ERROR)
    cfg = RunConfig(trials=trials, seed=seed, kb_dir=Path("."), learn=True, pieces=pieces,
                    piece_size_mm=piece_size_mm, clutter=clutter, progress=False)
    kb = _RemoteKb(owner, seed)
    hand_eye = HandEye(kb, cfg.rig().workcell)  # the workcell's own offset, kept in the shared KB's file
    out = []
    with open_rig(cfg.rig()) as rig:
        for index in range(trials):
            kb.index = index
            record = guarded_trial(index, cfg, kb, kb, rig, hand_eye=hand_eye)  # type: ignore[arg-type]
            out.append(asdict(record) | {"workcell": seed, "ended": time.time()})
    return out


def run_fleet(*, seeds: tuple[int, ...], trials: int, kb_dir: Path, clutter: str = "low",
              pieces: str = "train", piece_size_mm: float = 60.0, fresh: bool = True,
              alone: bool = True, address: str | None = None) -> dict[str, Any]:
    """Run one workcell per seed on Ray, all learning into `kb_dir` through one owner.

    Ray is started here (one CPU per workcell, plus the owner and the cell alone) unless
    `address` names an existing cluster (or Ray is already initialized in this process).  With
    `alone`, the first seed's workcell also runs alone from a fresh KB (in parallel), for the
    fleet's learning curve against one cell's.
    """
    import ray

    from grasper.sweep import start_ray

    started = start_ray(address, len(seeds) + 2)
    try:
        return _fleet(seeds=seeds, trials=trials, kb_dir=kb_dir, clutter=clutter, pieces=pieces,
                      piece_size_mm=piece_size_mm, fresh=fresh, alone=alone)
    finally:
        if started:
            ray.shutdown()


def _owner_options() -> dict[str, Any]:
    """The owner runs on the driver's node, where the KB folder is (on a cluster too)."""
    import ray
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    here = ray.get_runtime_context().get_node_id()
    return {"num_cpus": 1, "scheduling_strategy": NodeAffinitySchedulingStrategy(node_id=here, soft=False)}


def _fleet(*, seeds: tuple[int, ...], trials: int, kb_dir: Path, clutter: str, pieces: str,
           piece_size_mm: float, fresh: bool, alone: bool) -> dict[str, Any]:
    """One fleet on the Ray this process is connected to."""
    import ray

    from grasper.fleet_figures import curve_summary
    from grasper.sweep import SweepCell, _remote

    cpus = ray.cluster_resources().get("CPU", 0)
    if cpus < 2:
        raise ValueError(f"the Ray cluster has {cpus:g} CPUs; a fleet needs at least 2, one for the KB's "
                         "owner and one for a workcell at a time")
    owner = ray.remote(**_owner_options())(KbOwner).remote(str(Path(kb_dir).resolve()), fresh)
    # not retried: a workcell run again would repeat its trials against what it already taught the KB
    cell = ray.remote(num_cpus=1, max_calls=1, max_retries=0)(_workcell)
    refs = [cell.remote(owner, s, trials, clutter, pieces, piece_size_mm) for s in seeds]
    # the first workcell's seed, alone from a fresh KB of its own: `grasper trials`, as a sweep's cell
    alone_ref = _remote().remote(SweepCell(seeds[0], clutter, pieces, "grasper", trials, piece_size_mm)) \
        if alone else None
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
    records.sort(key=lambda r: r["ended"])
    summary = {"fleet": curve_summary(records)}
    if alone_trials is not None:
        summary["alone"] = curve_summary(alone_trials)
    return {"seeds": list(seeds), "trials_per_workcell": trials, "clutter": clutter, "pieces": pieces,
            "alone_workcell": seeds[0] if alone else None, "ray_cpus": cpus, "ray_nodes": len(ray.nodes()),
            "summary": summary, "trials": records, "preferences": [str(p) for p in prefs],
            "learned_file": learned_file, "events": events, "failed_workcells": failed}


def run_fleets(*, seed: int, workcells: int, trials: int, repeats: int, kb_dir: Path, clutter: str = "low",
               pieces: str = "train", piece_size_mm: float = 60.0, fresh: bool = True, alone: bool = True,
               address: str | None = None) -> dict[str, Any]:
    """`repeats` fleets of `workcells` one after another on one Ray, fleet r with the seeds
    ``seed + r*workcells ..`` (none shared); the first learns into `kb_dir`, the others each into a
    fresh KB of its own (a temporary folder); then the figures over them.  More than one fleet
    needs `fresh`: the figures compare learning from the initial KB."""
    import ray

    from grasper.fleet_figures import fleet_figures
    from grasper.sweep import start_ray

    if repeats < 1 or workcells < 1:
        raise ValueError(f"need at least one fleet of at least one workcell, got {repeats} x {workcells}")
    if repeats > 1 and not fresh:
        raise ValueError("the figures over several fleets compare learning from the initial KB: start it fresh")
    started = start_ray(address, workcells + 2)
    fleets = []
    try:
        for r in range(repeats):
            seeds = tuple(range(seed + r * workcells, seed + (r + 1) * workcells))
            with tempfile.TemporaryDirectory(prefix="grasper-fleet-") as tmp:
                kb = Path(kb_dir) if r == 0 else Path(tmp) / "kb"
                kb.mkdir(exist_ok=True)
                doc = _fleet(seeds=seeds, trials=trials, kb_dir=kb, clutter=clutter, pieces=pieces,
                             piece_size_mm=piece_size_mm, fresh=fresh, alone=alone)
            fleets.append(doc | ({"learned_file": None} if r else {}))  # a temporary KB's file is gone
    finally:
        if started:
            ray.shutdown()
    return {"config": {"seed": seed, "workcells": workcells, "trials": trials, "repeats": repeats,
                       "clutter": clutter, "pieces": pieces, "piece_size_mm": piece_size_mm, "fresh": fresh,
                       "alone": alone, "address": address},
            "fleets": fleets, "figures": fleet_figures(fleets)}
