"""GRASPER's explanation time against the Monte-Carlo baseline's (not a test).

Two steps, both on the simulated workcell (training pieces, one clutter level, one
workcell seed):

1. **Where Monte-Carlo's success stops improving.**  The baseline runs the same seeded
   trials at each sample count of a sweep; its *plateau* is the smallest count whose
   success is within one trial of the best success of the sweep (more samples do not
   buy more than one trial's worth).
2. **Explanation time on the same perceived scenes.**  Each scene's picture is perceived
   once; GRASPER (a fresh knowledge base whose generalized plan is stored by a warm-up
   scene) and Monte-Carlo at its plateau count then plan every perceived scene, and
   each planner's time is the median over the scenes (several timed calls each).  Only
   the planning call is timed: GRASPER's includes asserting the scene in Prolog.

Run: ``python -m grasper.bench_explanation`` (it prints the figures as JSON).
"""

from __future__ import annotations

import json
import logging
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from grasper.baselines.montecarlo import MonteCarloBaseline
from grasper.errors import GrasperError
from grasper.experiment import RunConfig, guarded_trial, open_rig
from grasper.kb import KnowledgeBase
from grasper.perception import PerceptionResult, perceive
from grasper.sim.rig import simulated_picture

__all__ = ["montecarlo_sweep", "plateau_samples", "explanation_times", "run_explanation_bench",
           "planning_drift", "explanation_figures", "format_figures"]

logger = logging.getLogger(__name__)

SAMPLE_COUNTS = (2, 4, 8, 16, 32, 64, 128)  # Monte-Carlo worlds per plan in the sweep


def montecarlo_sweep(counts: Sequence[int] = SAMPLE_COUNTS, *, trials: int = 30, seed: int = 1,
                     clutter: str = "low") -> list[dict[str, float]]:
    """Monte-Carlo's success over the same seeded trials at each sample count."""
    cfg = RunConfig(trials=trials, seed=seed, clutter=clutter, method="montecarlo", progress=False)
    out = []
    for count in counts:
        planner = MonteCarloBaseline(seed, samples=count)
        with open_rig(cfg.rig()) as rig:
            records = [guarded_trial(i, cfg, None, planner, rig) for i in range(trials)]
        wins = sum(r.success for r in records)
        out.append({"samples": float(count), "success_rate": wins / trials, "successes": float(wins),
                    "trials": float(trials),
                    "refused": float(sum(1 for r in records if r.refused))})
        logger.info("montecarlo sweep: %s", out[-1])
    return out


def plateau_samples(sweep: Sequence[dict[str, float]]) -> dict[str, float]:
    """The smallest sample count whose success is within one trial of the sweep's best.

    >>> plateau_samples([{"samples": 2, "success_rate": 0.5, "trials": 10},
    ...                  {"samples": 4, "success_rate": 0.8, "trials": 10},
    ...                  {"samples": 8, "success_rate": 0.9, "trials": 10}])["samples"]
    4
    """
    if not sweep:
        raise ValueError("`sweep` is empty")
    best = max(s["success_rate"] for s in sweep)
    return next(dict(s) for s in sorted(sweep, key=lambda s: s["samples"])
                if s["success_rate"] >= best - 1.0 / s["trials"] - 1e-12)


def _perceived_scenes(seed: int, clutter: str, scenes: int, first: int) -> list[PerceptionResult]:
    seen = []
    for trial in range(first, first + scenes):
        pic = simulated_picture(seed=seed, trial=trial, clutter=clutter)
        result = perceive(pic.image, pic.calibration)
        if result.outcome == "ok":
            seen.append(result)
    return seen


def _median_ms(plan: Callable[[PerceptionResult], Any], scenes: Sequence[PerceptionResult],
               repeats: int) -> dict[str, float]:
    per_scene, per_scene_cpu, refused = [], [], 0
    for seen in scenes:
        times, cpu = [], []
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.thread_time()
            try:
                plan(seen)
            except GrasperError:
                refused += 1
            times.append(1e3 * (time.perf_counter() - t0))
            cpu.append(1e3 * (time.thread_time() - c0))
        per_scene.append(float(np.median(times)))
        per_scene_cpu.append(float(np.median(cpu)))
    return {"median_ms": float(np.median(per_scene)), "p95_ms": float(np.percentile(per_scene, 95)),
            "median_cpu_ms": float(np.median(per_scene_cpu)), "scenes": float(len(scenes)),
            "refused_calls": float(refused)}


def explanation_times(samples: int, *, seed: int = 1, clutter: str = "low", scenes: int = 20,
                      repeats: int = 3) -> dict[str, dict[str, float]]:
    """GRASPER's and Monte-Carlo's (at ``samples``) planning time on the same perceived scenes."""
    warm, *rest = _perceived_scenes(seed, clutter, scenes + 1, first=1000)
    opening_mm = 10.0  # the rest state: gripper closed to its rest opening
    with tempfile.TemporaryDirectory() as tmp:
        kb = KnowledgeBase(Path(tmp), fresh=True)

        def grasper_plan(seen: PerceptionResult) -> Any:
            kb.assert_scene(seen.objects, str(seen.target), opening_mm)
            return kb.plan(str(seen.target))

        grasper_plan(warm)  # stores the generalized plan, as the first trial of a run does
        mc = MonteCarloBaseline(seed, samples=samples)
        out = {"grasper": _median_ms(grasper_plan, rest, repeats),
               "montecarlo": _median_ms(lambda s: mc.plan(s.objects, str(s.target), opening_mm), rest, repeats)}
    out["montecarlo"]["samples"] = float(samples)
    return out


def run_explanation_bench(*, seed: int = 1, clutter: str = "low", trials: int = 30, scenes: int = 20,
                          counts: Sequence[int] = SAMPLE_COUNTS) -> dict[str, Any]:
    """The sweep, the plateau and both planners' explanation times at it."""
    sweep = montecarlo_sweep(counts, trials=trials, seed=seed, clutter=clutter)
    plateau = plateau_samples(sweep)
    times = explanation_times(int(plateau["samples"]), seed=seed, clutter=clutter, scenes=scenes)
    return {"clutter": clutter, "seed": seed, "sweep": sweep, "plateau": plateau, "times": times,
            "montecarlo_over_grasper": times["montecarlo"]["median_ms"] / times["grasper"]["median_ms"],
            "montecarlo_over_grasper_cpu": times["montecarlo"]["median_cpu_ms"] / times["grasper"]["median_cpu_ms"]}


class _MeteredPlanner:
    """GRASPER's planner as the trial loop drives it, keeping each plan's Prolog
    inferences and the thread CPU time of the explanation (both load-independent)."""

    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb
        self.inferences: list[int] = []
        self.cpu_ms: list[float] = []

    def plan(self, objects: Any, target: str, gripper_opening_mm: float) -> Any:
        t0 = time.thread_time()
        self.kb.assert_scene(objects, target, gripper_opening_mm)
        try:
            plan = self.kb.plan(target)
        finally:
            self.cpu_ms.append(1e3 * (time.thread_time() - t0))
        self.inferences.append(plan.inferences)
        return plan

    def check(self, plan: Any, step: int, readings: dict[str, float]) -> Any:
        return self.kb.check(plan, step, readings)

    def observe(self, plan: Any, success: bool) -> None:
        """GRASPER never learns from the scored outcome."""


def planning_drift(*, trials: int = 200, seeds: Sequence[int] = (1, 2, 3),
                   clutter: str = "low") -> dict[str, Any]:
    """Whether planning drifts over a long learning run (a fresh knowledge base): the
    medians of the last 50 trials against those of trials 20-69, of the planning wall
    time the trial loop records, of the explanation's thread CPU time and of the plans'
    Prolog inferences.

    One run per seed, one after another.  The two windows of a run hold different scenes,
    so a run's ratio moves with its scene mix (and the machine's speed) by several per
    cent; the headline figures pool the windows of every run (trials 20-69 of each against
    the last 50 of each), and ``per_seed`` keeps each run's own."""
    if trials < 120:
        raise ValueError(f"`trials` must be >= 120, got {trials}")
    if not seeds:
        raise ValueError("`seeds` must name at least one seed")
    pooled: dict[str, tuple[list[float], list[float]]] = {}
    per_seed: list[dict[str, float]] = []
    uses = 0
    for seed in seeds:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = RunConfig(trials=trials, seed=seed, clutter=clutter, kb_dir=Path(tmp), fresh=True, progress=False)
            kb = KnowledgeBase(Path(tmp), fresh=True)
            planner = _MeteredPlanner(kb)
            with open_rig(cfg.rig()) as rig:
                records = [guarded_trial(i, cfg, kb, planner, rig) for i in range(trials)]
        uses += sum(bool(r.from_stored_plan) for r in records)
        series = {"planning_ms": [r.timings_ms.get("planning", np.nan) for r in records],
                  "explanation_cpu_ms": planner.cpu_ms, "inferences": [float(i) for i in planner.inferences]}
        run: dict[str, float] = {"seed": float(seed)}
        for name, xs in series.items():
            early, late = pooled.setdefault(name, ([], []))
            early += xs[20:70]
            late += xs[-50:]
            run[f"{name}_late_over_early"] = float(np.nanmedian(xs[-50:]) / np.nanmedian(xs[20:70]))
        per_seed.append(run)
    out: dict[str, Any] = {"trials": float(trials), "seeds": [float(s) for s in seeds],
                           "stored_plan_uses": float(uses), "per_seed": per_seed}
    for name, (early_xs, late_xs) in pooled.items():
        early, late = float(np.nanmedian(early_xs)), float(np.nanmedian(late_xs))
        out[f"{name}_20_69"], out[f"{name}_last_50"], out[f"{name}_late_over_early"] = early, late, late / early
    return out


def explanation_figures(*, quick: bool = False, seed: int = 1) -> dict[str, Any]:
    """What `grasper bench` reports of issue 11: GRASPER against Monte-Carlo, and the drift."""
    if quick:
        return {"vs_montecarlo": run_explanation_bench(seed=seed, trials=8, scenes=6, counts=(4, 16, 64)),
                "drift": planning_drift(trials=120, seeds=(seed,))}
    return {"vs_montecarlo": run_explanation_bench(seed=seed),
            "drift": planning_drift(trials=200, seeds=(seed, seed + 1, seed + 2))}


def format_figures(report: dict[str, Any]) -> list[str]:
    """Lines for the bench's closing text: planning against n and the object count (from
    ``components.planning``), GRASPER against Monte-Carlo and the drift (``explanation``)."""
    lines: list[str] = []
    planning = report.get("components", {}).get("planning", {})
    for key, label in (("vs_n", "planning vs the target's n"), ("vs_objects", "planning vs the object count")):
        rows = planning.get(key, [])
        if rows:
            lines.append(f"{label + ' (ms, median / p95 / cpu)':48s} " + "  ".join(
                f"n={r['n']:.0f},k={r['objects']:.0f}: {r['planning_ms']:.1f}/{r['planning_p95_ms']:.1f}"
                f"/{r['planning_cpu_ms']:.1f}"
                + (f" ({r['refused']:.0f} refused)" if r["refused"] else "") for r in rows))
    ex = report.get("explanation", {})
    mc = ex.get("vs_montecarlo")
    if mc:
        t, p = mc["times"], mc["plateau"]
        lines.append(f"{'explanation, same perceived scenes (ms, median)':48s} GRASPER "
                     f"{t['grasper']['median_ms']:.2f}, Monte-Carlo at {p['samples']:.0f} samples "
                     f"{t['montecarlo']['median_ms']:.2f} ({mc['montecarlo_over_grasper']:.1f}x, thread CPU "
                     f"{mc['montecarlo_over_grasper_cpu']:.1f}x); Monte-Carlo "
                     f"success there {p['success_rate']:.0%} (sweep: " + ", ".join(
                         f"{s['samples']:.0f}:{s['success_rate']:.0%}" for s in mc["sweep"]) + ")")
    drift = ex.get("drift")
    if drift:
        lines.append(f"{'planning drift over ' + format(drift['trials'], '.0f') + ' trials':48s} " + ", ".join(
            f"{name} {drift[name + '_20_69']:.1f} -> {drift[name + '_last_50']:.1f} "
            f"({drift[name + '_late_over_early']:.2f}x)"
            for name in ("planning_ms", "explanation_cpu_ms", "inferences")) + " (trials 20-69 -> last 50, "
            + f"{len(drift.get('per_seed', [])) or 1} runs pooled; planning per run: "
            + ", ".join(f"{r['planning_ms_late_over_early']:.2f}x" for r in drift.get("per_seed", [])) + ")")
    return lines


if __name__ == "__main__":  # pragma: no cover - entry script
    logging.basicConfig(level=logging.INFO)
    print(json.dumps(run_explanation_bench(), indent=2))  # noqa: T201 - entry script output
