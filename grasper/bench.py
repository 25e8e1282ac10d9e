"""`grasper bench` / `make bench`: the figures that matter, measured (never asserted).

* learning: `make demo`'s settings (fresh KB, 60 trials, training pieces, low clutter,
  seed 7): success in the first vs the last half, what was learned;
* clutter: the same from a fresh KB with `--clutter high` (the neighbour trade-off), and
  the initial KB with learning off on the same scenes;
* transfer: held-out pieces with the learned KB and learning off, against the initial
  KB with learning off (the paper's non-tuning runs, the **fixed** baseline);
* the baselines of design.md section 5 (guaranteed, montecarlo, tabular) on the same
  training and held-out scenes, where grasper.baselines is built;
* timings per trial (perception, planning, execution, tuning; median and p95), trials
  until a rolling 90% success, refusals, and the component figures (physics, serial
  traffic, perception, reasoning).

Prints a table and writes everything as JSON (default recordings/bench.json).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from grasper.atomic import atomic_write_text
from grasper.experiment import RunConfig, RunResult, run_trials

__all__ = ["run_bench", "timing_table"]


def _stats(xs: list[float]) -> dict[str, float]:
    if not xs:
        return {"median": math.nan, "p95": math.nan, "n": 0}
    s = sorted(xs)
    return {"median": s[len(s) // 2] if len(s) % 2 else 0.5 * (s[len(s) // 2 - 1] + s[len(s) // 2]),
            "p95": s[min(len(s) - 1, math.ceil(0.95 * len(s)) - 1)], "n": len(s)}


def timing_table(result: RunResult) -> dict[str, dict[str, float]]:
    """Median and p95 of each timing (ms) over the trials that have it."""
    keys = ("perception", "explanation", "planning", "execution", "tuning", "total")
    return {k: _stats([r.timings_ms[k] for r in result.records if k in r.timings_ms]) for k in keys}


def trials_to_rolling(result: RunResult, rate: float = 0.9, window: int = 10) -> int | None:
    """Trials until the success rate over the last `window` trials first reaches `rate`."""
    ok = [r.success for r in result.records]
    for i in range(window, len(ok) + 1):
        if sum(ok[i - window : i]) / window >= rate:
            return i
    return None


def _learned(result: RunResult) -> list[str]:
    return [f"trial {r.index}: {t['parameter']} {t['direction']}" for r in result.records for t in r.tuned]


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
    return out


def run_bench(*, quick: bool = False, json_path: Path | None = None, seed: int = 7) -> int:
    """Run the learning, clutter and transfer experiments plus component benches."""
    n_train, n_clutter, n_transfer = (12, 10, 8) if quick else (60, 40, 28)
    report: dict[str, Any] = {"seed": seed, "quick": quick}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        learned_kb, clutter_kb, initial_kb = (Path(tmp) / n for n in ("learned", "clutter", "initial"))
        for d in (learned_kb, clutter_kb, initial_kb):
            d.mkdir()
        runs = {
            "learning (demo settings)": RunConfig(trials=n_train, seed=seed, kb_dir=learned_kb, fresh=True,
                                                  clutter="low", progress=True),
            "learning, high clutter": RunConfig(trials=n_clutter, seed=seed + 1, kb_dir=clutter_kb, fresh=True,
                                                clutter="high", progress=True),
            "fixed baseline: high clutter, initial KB, no learning": RunConfig(
                trials=n_clutter, seed=seed + 1, kb_dir=initial_kb, fresh=True, learn=False, clutter="high",
                progress=True),
            "transfer: held-out, learned KB, no learning": RunConfig(
                trials=n_transfer, seed=seed + 2, kb_dir=learned_kb, learn=False, pieces="heldout",
                clutter="low", progress=True),
            "fixed baseline: held-out, initial KB, no learning": RunConfig(
                trials=n_transfer, seed=seed + 2, kb_dir=initial_kb, fresh=True, learn=False, pieces="heldout",
                clutter="low", progress=True),
        }
        for method in _baselines():
            runs[f"baseline {method}: training pieces"] = RunConfig(
                trials=n_train, seed=seed, kb_dir=initial_kb, clutter="low", method=method, progress=True)
            runs[f"baseline {method}: held-out pieces"] = RunConfig(
                trials=n_transfer, seed=seed + 2, kb_dir=initial_kb, clutter="low", pieces="heldout",
                method=method, progress=True)
        results: dict[str, RunResult] = {}
        for name, cfg in runs.items():
            print(f"\n== {name}: {cfg.trials} trials", flush=True)
            results[name] = run_trials(cfg)
    for name, res in results.items():
        s = res.document["summary"]
        report[name] = {"summary": s, "timings_ms": timing_table(res), "learned": _learned(res),
                        "trials_to_rolling_90": trials_to_rolling(res)}
    report["components"] = _component_figures()
    report["wall_s"] = time.perf_counter() - t0
    print(_format(report, results))
    if json_path is not None:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(json_path, json.dumps(report, indent=1, default=str) + "\n")
        print(f"\nbench JSON: {json_path}")
    return 0


def _baselines() -> tuple[str, ...]:
    """The design.md section 5 baselines that are built (the package may be absent)."""
    try:
        import grasper.baselines  # noqa: F401
    except ImportError:
        return ()
    return ("guaranteed", "montecarlo", "tabular")


def _pct(x: float | None) -> str:
    return "n/a" if x is None or x != x else f"{100 * x:.0f}%"


def _format(report: dict[str, Any], results: dict[str, RunResult]) -> str:
    lines = ["", "GRASPER bench", "=" * 78,
             f"{'run':52s} {'trials':>6s} {'success':>8s} {'1st half':>8s} {'2nd half':>8s} "
             f"{'to 90%':>6s} {'refused':>7s} {'plan ms':>8s}"]
    for name in results:
        s = report[name]["summary"]
        to90 = report[name]["trials_to_rolling_90"]
        plan_ms = report[name]["timings_ms"]["planning"]["median"]
        lines.append(f"{name:52s} {s['trials']:6d} {_pct(s['success_rate']):>8s} "
                     f"{_pct(s['success_rate_first_half']):>8s} {_pct(s['success_rate_last_half']):>8s} "
                     f"{'-' if to90 is None else to90:>6} {s['refusals']:7d} {plan_ms:8.1f}")
    lines += ["", "what was learned:"]
    for name in results:
        for item in report[name]["learned"]:
            lines.append(f"  [{name}] {item}")
    lines += ["", f"{'timing per trial (ms), demo settings':40s} {'median':>8s} {'p95':>8s}"]
    for k, st in report["learning (demo settings)"]["timings_ms"].items():
        lines.append(f"  {k:38s} {st['median']:8.1f} {st['p95']:8.1f}")
    c = report["components"]
    lines += ["", "components:", f"  sim: {json.dumps(c['sim'], default=str)}",
              f"  rtx: {json.dumps(c['rtx'], default=str)}",
              f"  perception: {json.dumps(c['perception'], default=str)}",
              f"  reasoning: {json.dumps(c['reasoning'], default=str)}",
              f"bench wall time {report['wall_s']:.0f} s"]
    return "\n".join(lines)
