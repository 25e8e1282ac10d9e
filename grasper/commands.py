"""The bodies of the `grasper` subcommands (argument parsing lives in grasper.cli)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from grasper.errors import GrasperError, RunAbortedError

__all__ = ["trials", "demo", "explain", "repl", "compare", "sweep", "fleet", "bench", "closing_table"]

REPO_ROOT = Path(__file__).resolve().parent.parent


def _pct(x: float | None) -> str:
    return "  n/a" if x is None or x != x else f"{100.0 * x:5.1f}%"


def closing_table(doc: dict[str, Any]) -> str:
    """The table printed after a run: success by window, failures, what was learned."""
    s = doc["summary"]
    lines = [
        f"trials {s['trials']}   successes {s['successes']}   success {_pct(s['success_rate'])}"
        f"   first half {_pct(s['success_rate_first_half'])}   last half {_pct(s['success_rate_last_half'])}",
        "",
        "success by window:",
    ]
    for first, last, rate in s["success_by_window"]:
        bar = "#" * round(20 * rate)
        lines.append(f"  trials {first:3d}-{last:3d}  {_pct(rate)}  {bar}")
    lines.append("")
    lines.append("violated expectations:" if s["failures_by_expectation"] else "violated expectations: none")
    for exp, n in sorted(s["failures_by_expectation"].items(), key=lambda kv: -kv[1]):
        lines.append(f"  {n:3d} x  {exp}")
    if s["failed_outcomes"]:
        lines.append("failed trials, as scored by the simulator:")
        for why, n in sorted(s["failed_outcomes"].items(), key=lambda kv: -kv[1]):
            lines.append(f"  {n:3d} x  {why}")
    tuned = [(t["index"], tu["parameter"], tu["direction"]) for t in doc["trials"] for tu in t["tuned"]]
    if s.get("errors"):
        lines.append(f"errors inside a trial (recorded, the run went on): {s['errors']}")
        for msg, n in sorted(s["errors_by_message"].items(), key=lambda kv: -kv[1]):
            lines.append(f"  {n:3d} x  {msg}")
    if s.get("unexplained"):
        lines.append(f"unexplained violations (no test within its error bound, nothing tuned): {s['unexplained']}")
    lines.append(f"preferences learned: {s['preferences_learned']}")
    for index, param, direction in tuned:
        lines.append(f"  trial {index:3d}: {param} -> {direction}")
    lines.append(f"median planning {s['median_plan_ms']:.1f} ms (p95 {s['p95_plan_ms']:.1f} ms), "
                 f"median trial {s['median_trial_ms']:.0f} ms, stored-plan uses {s['stored_plan_uses']}, "
                 f"refusals {s['refusals']}")
    return "\n".join(lines)


def _run(*, trials: int, seed: int, kb: Path, fresh: bool, learn: bool,
         pieces: str, clutter: str, json_path: Path | None, rerun_path: Path | None, piece_size: float = 60.0,
         port: str | None = None, images: Path | None = None, progress: bool = True,
         method: str = "grasper", hand_eye: bool = True) -> int:
    from grasper.experiment import RunConfig, run_trials

    cfg = RunConfig(trials=trials, seed=seed, kb_dir=kb, fresh=fresh, learn=learn, pieces=pieces,
                    piece_size_mm=piece_size, clutter=clutter, json_path=json_path, rerun_path=rerun_path,
                    port=port, images=images, progress=progress, method=method, hand_eye=hand_eye)
    try:
        result = run_trials(cfg)
    except RunAbortedError as err:
        if err.result is not None and err.result.records:
            print(closing_table(err.result.document))
        print(f"grasper: {err}", file=sys.stderr)
        return 1
    except (GrasperError, ValueError, OSError) as err:
        print(f"grasper: {err}", file=sys.stderr)
        return 2
    print(closing_table(result.document))
    for label, path in (("JSON", result.json_path), ("learning curve", result.curve_path),
                        ("rerun recording", result.rerun_path)):
        if path is not None:
            print(f"{label}: {path}")
    if method == "grasper":
        print(f"learned knowledge: {Path(kb) / 'learned.pl'}")
    return 0


def trials(args: argparse.Namespace) -> int:
    """`grasper trials`: the main job."""
    return _run(trials=args.trials, seed=args.seed, kb=args.kb, fresh=args.fresh, learn=not args.no_learn,
                pieces=args.pieces, clutter=args.clutter, json_path=args.json, rerun_path=args.rerun,
                piece_size=args.piece_size, port=args.port, images=args.images, progress=not args.no_progress,
                method=args.method, hand_eye=not args.no_hand_eye)


def demo(args: argparse.Namespace) -> int:
    """`make demo`: fresh KB, 60 learning trials, then the fixed baseline's figure on the same scenes.

    The fixed baseline (initial KB, learning off) runs the same seeded scenes in a worker
    process alongside, so the demo ends with what learning changed, paired.
    """
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    from grasper.compare import FIXED, Cell, Run, run_cell

    rec = REPO_ROOT / "recordings"
    print(f"GRASPER demo: fresh KB in {args.kb}, {args.trials} trials, training pieces, low clutter, seed {args.seed}")
    if args.trials < 1:
        print(f"grasper: `--trials` must be >= 1, got {args.trials}", file=sys.stderr)
        return 2
    fixed_cell = Cell(args.seed, (Run(FIXED, "low clutter, train pieces", "train", "low", args.trials, False,
                                      kb="fresh"),))
    with ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn")) as pool:
        fixed = pool.submit(run_cell, fixed_cell)
        code = _run(trials=args.trials, seed=args.seed, kb=args.kb, fresh=True, learn=True, pieces="train",
                    clutter="low", json_path=rec / "demo.json", rerun_path=rec / "demo.rrd")
        if code != 0:
            return code
        print("\nthe fixed baseline (initial KB, learning off) on the same scenes ...", flush=True)
        baseline = fixed.result()[0]
    learned = json.loads((rec / "demo.json").read_text())
    print(paired_lines(learned["trials"], baseline["trials"], seed=args.seed))
    return 0


def paired_lines(learning: list[dict[str, Any]], fixed: list[dict[str, Any]], *, seed: int) -> str:
    """What learning changed on the same seeded scenes: both success rates, with intervals."""
    from grasper.stats import wilson_interval

    if [t["piece"] for t in learning] != [t["piece"] for t in fixed]:
        raise RuntimeError("the learning and the fixed run did not see the same scenes")
    lines = [f"\nwhat learning changed, on the same {len(learning)} seeded scenes (workcell seed {seed}):"]
    for name, trials in (("learning (fresh KB)", learning), ("fixed (initial KB, no learning)", fixed)):
        k, n = sum(t["success"] for t in trials), len(trials)
        lo, hi = wilson_interval(k, n)
        v = sum(t["violation"] is not None for t in trials)
        lines.append(f"  {name:33s} {k:3d}/{n} = {_pct(k / n)} [95% Wilson {_pct(lo)}, {_pct(hi)}], "
                     f"{v} violated expectations")
    diff = (sum(t["success"] for t in learning) - sum(t["success"] for t in fixed)) / len(learning)
    lines.append(f"  difference: {100 * diff:+.0f} points (one seed; `grasper compare` pairs several)")
    return "\n".join(lines)


def explain(args: argparse.Namespace) -> int:
    """`grasper explain`: plan one scene and print the proof, the parameters and why."""
    from grasper.experiment import explain_scene

    try:
        print(explain_scene(seed=args.seed, trial=args.trial, kb_dir=args.kb, pieces=args.pieces,
                            clutter=args.clutter, piece_size_mm=args.piece_size))
    except (GrasperError, ValueError) as err:
        print(f"grasper: {err}", file=sys.stderr)
        return 2
    return 0


def repl(args: argparse.Namespace) -> int:
    """`grasper repl`: SWI-Prolog's toplevel in-process, KB and helpers loaded."""
    from grasper.kb import KnowledgeBase

    kb = KnowledgeBase(args.kb)
    records = json.loads(Path(args.records).read_text()) if args.records else None
    kb.toplevel(records)
    return 0


def compare(args: argparse.Namespace) -> int:
    """`grasper compare`: the paired evaluation, as a table, a JSON document and a plot."""
    from grasper.compare import (
        BASELINES,
        CompareConfig,
        format_table,
        plot_curves,
        run_compare,
        write_json,
    )

    baselines = BASELINES if tuple(args.baselines) == ("all",) else tuple(args.baselines)
    try:
        cfg = CompareConfig(seeds=tuple(args.seeds), trials=args.trials, clutter=tuple(args.clutter),
                            pieces=tuple(args.pieces),
                            transfer=None if args.transfer in ("none", "") else args.transfer,
                            transfer_trials=args.transfer_trials, baselines=baselines,
                            hand_eye_ablation=args.hand_eye_ablation,
                            piece_size_mm=args.piece_size, workers=args.workers, progress=not args.no_progress)
        doc = run_compare(cfg)
    except (GrasperError, ValueError, OSError) as err:
        print(f"grasper: {err}", file=sys.stderr)
        return 2
    print(format_table(doc))
    path = write_json(doc, args.json)
    print(f"\nJSON: {path}\nplot: {plot_curves(doc, path.with_suffix('.png'))}")
    if doc["failed_cells"]:
        print(f"grasper: {len(doc['failed_cells'])} cell(s) failed after every attempt and are not in the rows",
              file=sys.stderr)
        return 1
    return 0


def sweep(args: argparse.Namespace) -> int:
    """`grasper sweep`: the grid as Ray tasks; the merged JSON, the paired table and the plot."""
    from grasper.compare import format_table, plot_curves, write_json
    from grasper.sweep import SweepConfig, run_sweep, table_doc

    try:
        cfg = SweepConfig(seeds=tuple(args.seeds), trials=args.trials, clutter=tuple(args.clutter),
                          pieces=tuple(args.pieces), methods=tuple(args.methods), piece_size_mm=args.piece_size,
                          workers=args.workers, address=args.address, progress=not args.no_progress)
        doc = run_sweep(cfg)
    except (GrasperError, ValueError, OSError, ConnectionError) as err:
        print(f"grasper: {err}", file=sys.stderr)
        return 2
    view = table_doc(doc)
    print(format_table(view))
    t = doc["timing"]
    over = t["overhead_per_task_s"]
    print(f"\n{len(doc['cells'])} cells in {t['wall_s']:.1f} s on {t['workers']} workers (Ray ready in "
          f"{t['ray_start_s']:.1f} s" + (f", overhead {over:.1f} s a task)" if over is not None else ")"))
    path = write_json(doc, args.json)
    print(f"JSON: {path}\nplot: {plot_curves(view, path.with_suffix('.png'))}")
    return 1 if doc["failed_cells"] else 0


def fleet(args: argparse.Namespace) -> int:
    """`grasper fleet`: K workcells, one shared KB; the fleet's curve against one workcell alone
    (with --repeats, over several fleets with intervals)."""
    import ray

    from grasper.fleet import run_fleets
    from grasper.fleet_figures import format_fleet
    from grasper.records import write_results

    try:
        doc = run_fleets(seed=args.seed, workcells=args.workcells, trials=args.trials, repeats=args.repeats,
                         kb_dir=args.kb, clutter=args.clutter, pieces=args.pieces, piece_size_mm=args.piece_size,
                         fresh=args.fresh, alone=not args.no_alone, address=args.address)
    except (GrasperError, ValueError, OSError, ConnectionError, ray.exceptions.RayError) as err:
        print(f"grasper: {err}", file=sys.stderr)
        return 2
    print(format_fleet(doc))
    print(f"JSON: {write_results(args.json, doc)}")
    return 1 if any(f["failed_workcells"] for f in doc["fleets"]) else 0


def bench(args: argparse.Namespace) -> int:
    """`grasper bench`: timings and learning figures, printed and written as JSON."""
    from grasper.bench import run_bench

    return run_bench(quick=args.quick, json_path=args.json, seeds=tuple(args.seeds), workers=args.workers)
