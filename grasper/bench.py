"""`grasper bench` / `make bench`: the figures that matter, measured (never asserted).

Every learning figure is paired (:mod:`grasper.compare`): the same seeded scenes with
learning and with learning off from the initial KB (the fixed baseline), over several
workcell seeds, with 95 % intervals.

* **low clutter, training pieces** (the targets of issue 9): learning vs fixed vs the
  design.md section 5 baselines (guaranteed, montecarlo, tabular), then the transfer
  rows: each learned KB with learning off on the held-out pieces vs the initial KB;
* **high clutter, training pieces**: learning vs fixed vs the baselines (the neighbour
  trade-off), then the transfer rows on the **complex pieces** (issue 16: thin limbs, deep
  concavities, spirals, near-touching parts): each learned KB with learning off vs the
  initial KB, and the baselines, in high clutter;
* per-trial timings of the learning runs (capture, perception, explanation, execution,
  tuning, rest; median and p95) and the component figures (physics, serial traffic,
  perception, reasoning);
* Ray (issue 14): a small sweep's wall time on 1 vs 2 local workers and its overhead per
  task, and the fleet against one workcell alone over 3 fleets, with 95 % intervals.

Prints the tables and writes everything as JSON (default recordings/bench.json), with the
learning-curve plots beside it.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from grasper.bench_explanation import explanation_figures, format_figures
from grasper.compare import (
    BASELINES,
    LEARNING,
    CompareConfig,
    format_table,
    plot_curves,
    run_compare,
    timing_summary,
)
from grasper.fleet_figures import format_fleet
from grasper.records import write_results
from grasper.sweep import format_scaling

__all__ = ["run_bench", "bench_configs"]


def _component_figures() -> dict[str, Any]:
    """Physics, serial and perception benches in this process; reasoning in a child process."""
    from grasper.perception.bench import run_perception_bench
    from grasper.rtx.bench import run_rtx_bench
    from grasper.sim.bench import run_sim_bench

    out: dict[str, Any] = {"sim": run_sim_bench(), "rtx": run_rtx_bench(), "perception": run_perception_bench()}
    with tempfile.TemporaryDirectory() as tmp:
        code = ("import json,sys; from grasper.kb import KnowledgeBase, reasoning_bench; "
                f"KnowledgeBase({tmp!r}, fresh=True); print(json.dumps(reasoning_bench(30)))")
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
        out["reasoning"] = json.loads(proc.stdout.strip().splitlines()[-1]) if proc.returncode == 0 else {
            "error": proc.stderr[-2000:]}
    code = "import json; from grasper.planning_bench import run_planning_bench; print(json.dumps(run_planning_bench()))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900)
    out["planning"] = json.loads(proc.stdout.strip().splitlines()[-1]) if proc.returncode == 0 else {
        "error": proc.stderr[-2000:]}
    return out


def _ray_figures(*, quick: bool) -> dict[str, Any]:
    """Issue 14, kept short: one small sweep on 1 and on 2 local Ray workers (wall-time ratio,
    overhead per task), and 3 fleets of 2 workcells against their first workcell alone."""
    from grasper.fleet import run_fleets
    from grasper.sweep import SweepConfig, worker_scaling

    grid = SweepConfig(seeds=(1, 2), trials=3 if quick else 6, clutter=("low",), methods=("grasper", "fixed"),
                       progress=False)
    scaling = worker_scaling(grid)
    with tempfile.TemporaryDirectory() as tmp:
        doc = run_fleets(seed=1, workcells=2, trials=4 if quick else 12, repeats=3, kb_dir=Path(tmp), fresh=True)
    fleets = [{k: v for k, v in f.items() if k not in ("trials", "events")} | {"learned_file": None}
              for f in doc["fleets"]]
    return {"sweep_scaling": scaling, "fleet": doc | {"fleets": fleets}}


def bench_configs(*, quick: bool, seeds: tuple[int, ...], workers: int = 0) -> dict[str, CompareConfig]:
    """The paired evaluations `make bench` runs (quick: a smoke run of the same shape)."""
    if quick:
        seeds = seeds[:2]
    n, n_transfer, n_clutter, n_complex = (12, 8, 10, 8) if quick else (60, 60, 60, 40)
    baselines = () if quick else BASELINES
    return {
        "low clutter": CompareConfig(seeds=seeds, trials=n, clutter=("low",), pieces=("train",), transfer="heldout",
                                     transfer_trials=n_transfer, baselines=baselines, workers=workers,
                                     hand_eye_ablation=not quick),
        "high clutter": CompareConfig(seeds=seeds, trials=n_clutter, clutter=("high",), pieces=("train",),
                                      transfer="complex", transfer_trials=n_complex, baselines=baselines,
                                      workers=workers, hand_eye_ablation=not quick),
    }


def run_bench(*, quick: bool = False, json_path: Path | None = None, seeds: tuple[int, ...] = (1, 2, 3, 4, 5),
              workers: int = 0) -> int:
    """Run the paired evaluations and the component benches; print and write the figures."""
    t0 = time.perf_counter()
    report: dict[str, Any] = {"quick": quick, "seeds": list(seeds), "paired": {}}
    texts = []
    for name, cfg in bench_configs(quick=quick, seeds=seeds, workers=workers).items():
        print(f"\n== paired evaluation, {name}: {len(cfg.seeds)} seeds x {cfg.trials} trials", flush=True)
        doc = run_compare(cfg)
        report["paired"][name] = doc
        texts.append(format_table(doc))
        if json_path is not None:
            plot_curves(doc, json_path.with_name(f"{json_path.stem}-{name.replace(' ', '-')}.png"))
    report["timings_ms"] = {name: timing_summary(doc, LEARNING) for name, doc in report["paired"].items()}
    report["components"] = _component_figures()
    report["explanation"] = explanation_figures(quick=quick)
    report["ray"] = _ray_figures(quick=quick)
    report["wall_s"] = time.perf_counter() - t0
    print("\n\n".join(["", "GRASPER bench", "=" * 100, *texts]))
    print(_format_rest(report))
    if json_path is not None:
        write_results(json_path, report)
        print(f"\nbench JSON: {json_path} (plots beside it)")
    failed = sum(len(doc["failed_cells"]) for doc in report["paired"].values())
    failed += sum(r["failed_cells"] for r in report["ray"]["sweep_scaling"]["runs"])
    failed += sum(len(f["failed_workcells"]) for f in report["ray"]["fleet"]["fleets"])
    if failed:
        print(f"grasper: {failed} cell(s) of the paired evaluations, the sweep or the fleets failed",
              file=sys.stderr)
        return 1
    return 0


def _format_rest(report: dict[str, Any]) -> str:
    lines = [""]
    for name, table in report["timings_ms"].items():
        lines.append(f"{'timing per trial (ms), learning, ' + name:48s} {'median':>8s} {'p95':>8s}")
        for k, st in table.items():
            lines.append(f"  {k:46s} {st['median']:8.1f} {st['p95']:8.1f}")
    c = report["components"]
    lines += ["", "components:", f"  sim: {json.dumps(c['sim'], default=str)}",
              f"  rtx: {json.dumps(c['rtx'], default=str)}",
              f"  perception: {json.dumps(c['perception'], default=str)}",
              f"  reasoning: {json.dumps(c['reasoning'], default=str)}",
              *format_figures(report),
              "", format_scaling(report["ray"]["sweep_scaling"]), "", format_fleet(report["ray"]["fleet"]), "",
              f"bench wall time {report['wall_s']:.0f} s"]
    return "\n".join(lines)
