"""`grasper compare`: the paired evaluation (issue 9; design.md section 5).

The same seeded scene sequence is run, per workcell seed, by

* **learning**: GRASPER from a fresh copy of the initial KB, refining on every violation;
* **fixed**: GRASPER from the initial KB with learning off (the paper's non-tuning runs);
* optionally the design.md section 5 **baselines** (guaranteed, montecarlo, tabular);

and, for the transfer rows, the KB each learning run ended with is used with learning off
on the held-out pieces, against the initial KB on the same held-out scenes.  Every trial
starts from the same rest state (:mod:`grasper.rig`), so a method's plan for a scene
depends only on the scene and on what the method itself learned.

Each row pools its seeds: success with a 95 % Wilson interval, first and last half,
failures by violated expectation and by scored outcome, the most violations of one
expectation in one run, trials to a rolling 90 %, preferences learned, tunings and
unexplained violations.  The paired rows give learning - fixed (and learned - initial KB
on held-out pieces) per seed, as a mean with a 95 % t interval over seeds.

Cells run in parallel worker processes (one embedded SWI-Prolog each); the output is a
table, a JSON document and a plot of the learning curves with their bands.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import queue
import re
import sys
import tempfile
import threading
from collections import Counter
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from grasper.atomic import AtomicOutput
from grasper.stats import mean_interval, trials_to_rolling, wilson_interval

__all__ = ["CompareConfig", "Cell", "cells_for", "run_compare", "summarize_rows", "format_table",
           "plot_curves", "write_json", "timing_summary", "BASELINES", "LEARNING", "FIXED", "TRANSFER_LEARNED", "TRANSFER_INITIAL"]

BASELINES = ("guaranteed", "montecarlo", "tabular")
LEARNING = "grasper, learning"
LEARNING_NO_HAND_EYE = "grasper, learning, no hand-eye offset"
FIXED = "fixed (initial KB, no learning)"
TRANSFER_LEARNED = "grasper, learned KB, no learning"
TRANSFER_INITIAL = "fixed (initial KB, no learning)"


@dataclass(frozen=True, slots=True)
class CompareConfig:
    """What to compare: seeds x trials per clutter level and piece set, and which methods."""

    seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    trials: int = 60
    clutter: tuple[str, ...] = ("low",)
    pieces: tuple[str, ...] = ("train",)
    transfer: str | None = "heldout"  # piece set for the transfer rows (None: no transfer rows)
    transfer_trials: int | None = None  # default: `trials`
    baselines: tuple[str, ...] = ()
    hand_eye_ablation: bool = False  # also learning that neither uses nor learns the hand-eye offset
    piece_size_mm: float = 60.0
    workers: int = 0  # 0: one per CPU core
    progress: bool = True

    def __post_init__(self) -> None:
        if not self.seeds:
            raise ValueError("`seeds` must name at least one workcell seed")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"`seeds` must be distinct, got {self.seeds}")
        if self.trials < 1 or (self.transfer_trials is not None and self.transfer_trials < 1):
            raise ValueError(f"`trials` must be >= 1, got {self.trials} / {self.transfer_trials}")
        for c in self.clutter:
            if c not in ("none", "low", "high"):
                raise ValueError(f"`clutter` must be none, low or high, got {c!r}")
        for b in self.baselines:
            if b not in BASELINES:
                raise ValueError(f"unknown baseline {b!r}: choose from {', '.join(BASELINES)}")
        if self.workers < 0:
            raise ValueError(f"`workers` must be >= 0, got {self.workers}")

    @property
    def n_transfer(self) -> int:
        return self.transfer_trials if self.transfer_trials is not None else self.trials


@dataclass(frozen=True, slots=True)
class Run:
    """One `grasper trials` run inside a cell (`kb` names the cell's KB it uses)."""

    row: str  # the method's row label
    group: str  # "<clutter> clutter, <pieces> pieces"
    pieces: str
    clutter: str
    trials: int
    learn: bool
    method: str = "grasper"
    kb: str = "own"  # "own": the cell's KB as the previous run left it; "fresh": reset first
    hand_eye: bool = True  # GRASPER uses (and, learning, learns) the workcell's hand-eye offset


@dataclass(frozen=True, slots=True)
class Cell:
    """Runs that share one workcell seed and one KB, in order (learning, then its transfer)."""

    seed: int
    runs: tuple[Run, ...]


def _group(clutter: str, pieces: str) -> str:
    return f"{clutter} clutter, {pieces} pieces"


def cells_for(cfg: CompareConfig) -> list[Cell]:
    """The grid: per seed and (clutter, pieces), learning (+ transfer), fixed (+ transfer), baselines."""
    cells: list[Cell] = []
    for clutter in cfg.clutter:
        for pieces in cfg.pieces:
            g, tg = _group(clutter, pieces), _group(clutter, cfg.transfer or "")
            for seed in cfg.seeds:
                learn = [Run(LEARNING, g, pieces, clutter, cfg.trials, True, kb="fresh")]
                fixed = [Run(FIXED, g, pieces, clutter, cfg.trials, False, kb="fresh")]
                if cfg.transfer:
                    learn.append(Run(TRANSFER_LEARNED, tg, cfg.transfer, clutter, cfg.n_transfer, False))
                    fixed.append(Run(TRANSFER_INITIAL, tg, cfg.transfer, clutter, cfg.n_transfer, False))
                cells += [Cell(seed, tuple(learn)), Cell(seed, tuple(fixed))]
                if cfg.hand_eye_ablation:
                    cells.append(Cell(seed, (Run(LEARNING_NO_HAND_EYE, g, pieces, clutter, cfg.trials, True,
                                                 kb="fresh", hand_eye=False),)))
                for b in cfg.baselines:
                    runs = [Run(b, g, pieces, clutter, cfg.trials, True, method=b)]
                    if cfg.transfer:
                        runs.append(Run(b, tg, cfg.transfer, clutter, cfg.n_transfer, True, method=b))
                    cells.append(Cell(seed, tuple(runs)))
    return cells


# -- running ----------------------------------------------------------------------------------

def _compact(trial: dict[str, Any]) -> dict[str, Any]:
    """What the comparison keeps of a trial record (the full records are `grasper trials --json`)."""
    v = trial.get("violation")
    return {"index": trial["index"], "piece": trial["piece"], "success": trial["success"],
            "outcome": trial["outcome"], "violation": None if v is None else v["expectation"],
            "tuned": trial.get("tuned", []), "unexplained": trial.get("unexplained", False),
            "refused": trial.get("refused"), "error": trial.get("error"), "params": trial.get("params", {}),
            "plan_ms": trial.get("timings_ms", {}).get("planning"), "timings_ms": trial.get("timings_ms", {})}


def run_cell(cell: Cell, piece_size_mm: float = 60.0, progress: Any = None) -> list[dict[str, Any]]:
    """Run a cell's runs in order in this process; one result per run."""
    from grasper.experiment import RunConfig, run_trials

    out: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="grasper-compare-") as tmp:
        kb_dir = Path(tmp) / "kb"
        kb_dir.mkdir()
        for run in cell.runs:
            cfg = RunConfig(trials=run.trials, seed=cell.seed, kb_dir=kb_dir, fresh=run.kb == "fresh",
                            learn=run.learn, pieces=run.pieces, piece_size_mm=piece_size_mm,
                            clutter=run.clutter, method=run.method, progress=False, hand_eye=run.hand_eye)
            on_trial = (lambda _r: progress.put(1)) if progress is not None else None
            result = run_trials(cfg, on_trial=on_trial)
            doc = result.document
            out.append({"seed": cell.seed, "row": run.row, "group": run.group, "method": run.method,
                        "clutter": run.clutter, "pieces": run.pieces, "learn": run.learn,
                        "config": doc["config"], "summary": doc["summary"],
                        "trials": [_compact(t) for t in doc["trials"]]})
    return out


def _worker(cell: Cell, piece_size_mm: float, progress: Any) -> list[dict[str, Any]]:
    import logging

    logging.basicConfig(level=logging.ERROR)
    return run_cell(cell, piece_size_mm, progress)


CELL_ATTEMPTS = 3  # a cell whose process dies or whose run stops early is run again, this often


def _run_cells(cells: list[Cell], cfg: CompareConfig, workers: int, ctx: Any, ticks: Any,
               results: list[dict[str, Any]], bar: Any) -> list[dict[str, Any]]:
    """Run cells in worker processes, one process per cell; retry a cell that fails.

    A cell fails when its process dies (the pool breaks; the cells still pending are
    resubmitted to a new pool) or a run in it stops early (an error that ends runs, e.g. the
    serial line).  Its partial trials are dropped and it is run again from scratch, up to
    ``CELL_ATTEMPTS`` times; then it is reported in ``failed_cells``, never silently lost.
    """
    from concurrent.futures.process import BrokenProcessPool

    attempts = {i: 0 for i in range(len(cells))}
    pending = list(range(len(cells)))
    failed: list[dict[str, Any]] = []
    while pending:
        retry: list[int] = []
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, max_tasks_per_child=1) as pool:
            futures = {pool.submit(_worker, cells[i], cfg.piece_size_mm, ticks): i for i in pending}
            for i in pending:
                attempts[i] += 1
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    results.extend(fut.result())
                except BrokenProcessPool as err:
                    why = f"worker process died: {err}"
                except Exception as err:  # noqa: BLE001 - reported below, never lost
                    why = f"{type(err).__name__}: {err}"
                else:
                    continue
                if attempts[i] < CELL_ATTEMPTS:
                    bar.write(f"cell seed {cells[i].seed} ({cells[i].runs[0].row}) failed, running it again: {why}")
                    bar.total += sum(r.trials for r in cells[i].runs)
                    retry.append(i)
                else:
                    failed.append({"seed": cells[i].seed, "rows": [r.row for r in cells[i].runs],
                                   "attempts": attempts[i], "error": why})
        pending = retry
    return failed


def run_compare(cfg: CompareConfig) -> dict[str, Any]:
    """Run every cell (in parallel worker processes) and summarize; the JSON document."""
    cells = cells_for(cfg)
    total = sum(r.trials for c in cells for r in c.runs)
    workers = cfg.workers or os.cpu_count() or 1
    results: list[dict[str, Any]] = []
    from tqdm import tqdm

    bar = tqdm(total=total, disable=not cfg.progress, unit="trial", desc="paired evaluation",
               dynamic_ncols=True, mininterval=0.2 if sys.stderr.isatty() else 10.0)
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager:
        ticks = manager.Queue()
        stop = threading.Event()

        def drain() -> None:
            while not stop.is_set():
                try:
                    bar.update(ticks.get(timeout=0.2))
                except queue.Empty:
                    continue

        drainer = threading.Thread(target=drain, daemon=True)
        drainer.start()
        try:
            failed = _run_cells(cells, cfg, min(workers, len(cells)), ctx, ticks, results, bar)
        finally:
            stop.set()
            drainer.join()
            bar.close()
    results.sort(key=lambda r: (r["group"], r["row"], r["seed"]))
    doc = {"config": asdict(cfg), "rows": summarize_rows(results), "paired": paired_rows(results),
           "runs": results, "failed_cells": failed}
    return doc


# -- summaries ----------------------------------------------------------------------------------

_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e-?\d+)?")


def failure_mode(expectation: str) -> str:
    """The violated expectation with its numbers abstracted: one failure mode per monitor.

    >>> failure_mode("|opening - 18.49| =< 4.0")
    '|opening - #| =< #'
    """
    return _NUMBER.sub("#", expectation)


def reversals(trials: Sequence[dict[str, Any]]) -> dict[str, int]:
    """How often each parameter reversed direction within one context over a run's trials.

    Keys are ``"<parameter> <context>"`` (context "" everywhere); a reversal is a tuning
    whose direction differs from the previous tuning of the same parameter in the same
    context.

    >>> reversals([{"tuned": [{"parameter": "w", "direction": "increase"}]},
    ...            {"tuned": [{"parameter": "w", "direction": "decrease"}]},
    ...            {"tuned": [{"parameter": "w", "direction": "increase", "context": "c"}]}])
    {'w': 1, 'w c': 0}
    """
    last: dict[str, str] = {}
    count: dict[str, int] = {}
    for t in trials:
        for tu in t.get("tuned", []):
            key = f"{tu['parameter']} {tu.get('context', '')}".strip()
            if key in last and last[key] != tu["direction"]:
                count[key] = count.get(key, 0) + 1
            count.setdefault(key, 0)
            last[key] = tu["direction"]
    return count


def _row_key(r: dict[str, Any]) -> tuple[str, str]:
    return r["group"], r["row"]


def summarize_rows(results: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (group, method), pooling its seeds."""
    keys: list[tuple[str, str]] = []
    for r in results:
        if _row_key(r) not in keys:
            keys.append(_row_key(r))
    rows = []
    for key in keys:
        runs = [r for r in results if _row_key(r) == key]
        trials = [t for r in runs for t in r["trials"]]
        n, k = len(trials), sum(t["success"] for t in trials)
        lo, hi = wilson_interval(k, n)
        halves = [(r["trials"][: len(r["trials"]) // 2], r["trials"][len(r["trials"]) // 2:]) for r in runs]
        first = [t for h in halves for t in h[0]]
        last = [t for h in halves for t in h[1]]
        by_exp = Counter(failure_mode(t["violation"]) for t in trials if t["violation"] is not None)
        by_outcome = Counter(t["outcome"] for t in trials if not t["success"])
        worst = {}
        for r in runs:
            for exp, c in Counter(failure_mode(t["violation"]) for t in r["trials"] if t["violation"]).items():
                worst[exp] = max(worst.get(exp, 0), c)
        to90 = [trials_to_rolling([t["success"] for t in r["trials"]]) for r in runs]
        plan_ms = sorted(t["plan_ms"] for t in trials if t.get("plan_ms") is not None)
        rows.append({
            "group": key[0], "row": key[1], "method": runs[0]["method"], "seeds": [r["seed"] for r in runs],
            "trials": n, "successes": k, "success_rate": k / n if n else math.nan, "wilson95": [lo, hi],
            "per_seed_success_rate": [sum(t["success"] for t in r["trials"]) / len(r["trials"]) for r in runs],
            "success_rate_first_half": sum(t["success"] for t in first) / len(first) if first else math.nan,
            "success_rate_last_half": sum(t["success"] for t in last) / len(last) if last else math.nan,
            "violations": sum(by_exp.values()),
            "failures_by_expectation": dict(by_exp),
            "failures_by_outcome": dict(by_outcome),
            "max_violations_of_one_expectation_per_run": worst,
            "trials_to_rolling_90": to90,
            "preferences_learned": [r["summary"]["preferences_learned"] for r in runs],
            "tunings": [sum(len(t["tuned"]) for t in r["trials"]) for r in runs],
            "max_reversals_in_one_context": [max(reversals(r["trials"]).values(), default=0) for r in runs],
            "unexplained": sum(bool(t.get("unexplained")) for t in trials),
            "refusals": sum(t["refused"] is not None for t in trials),
            "errors": sum(t.get("error") is not None for t in trials),
            "median_plan_ms": plan_ms[len(plan_ms) // 2] if plan_ms else math.nan,
        })
    return rows


def _paired(results: Sequence[dict[str, Any]], group: str, a: str, b: str, label: str) -> dict[str, Any] | None:
    ra = {r["seed"]: r for r in results if r["group"] == group and r["row"] == a}
    rb = {r["seed"]: r for r in results if r["group"] == group and r["row"] == b}
    seeds = sorted(set(ra) & set(rb))
    if not seeds:
        return None
    for s in seeds:  # the pairing is only honest on the same scenes
        if [t["piece"] for t in ra[s]["trials"]] != [t["piece"] for t in rb[s]["trials"]]:
            raise RuntimeError(f"seed {s}: {a!r} and {b!r} did not run the same scenes")

    def rate(r: dict[str, Any]) -> float:
        return sum(t["success"] for t in r["trials"]) / len(r["trials"])

    diffs = [rate(ra[s]) - rate(rb[s]) for s in seeds]
    m, lo, hi = mean_interval(diffs)
    fewer = [sum(t["violation"] is not None for t in rb[s]["trials"])
             - sum(t["violation"] is not None for t in ra[s]["trials"]) for s in seeds]
    return {"group": group, "comparison": label, "a": a, "b": b, "seeds": seeds,
            "per_seed_difference": diffs, "mean_difference": m, "t95": [lo, hi],
            "fewer_violations_per_seed": fewer}


def paired_rows(results: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Learning - fixed on the training groups (and learning - learning without the hand-eye
    offset, if that row ran); learned - initial KB on the transfer groups."""
    out = []
    groups = []
    for r in results:
        if r["group"] not in groups:
            groups.append(r["group"])
    for g in groups:
        for a, b, label in ((LEARNING, FIXED, "learning - fixed"),
                            (LEARNING, LEARNING_NO_HAND_EYE, "learning - learning without the hand-eye offset"),
                            (TRANSFER_LEARNED, TRANSFER_INITIAL, "learned KB - initial KB (no learning)")):
            p = _paired(results, g, a, b, label)
            if p is not None:
                out.append(p)
    return out


# -- output -------------------------------------------------------------------------------------

def _pct(x: float | None) -> str:
    return "n/a" if x is None or x != x else f"{100 * x:.0f}%"


def _to90(xs: list[int | None]) -> str:
    reached = sorted(x for x in xs if x is not None)
    if not reached:
        return f"never (0/{len(xs)})"
    return f"{reached[len(reached) // 2]} ({len(reached)}/{len(xs)})"


def format_table(doc: dict[str, Any]) -> str:
    """The paired table, as text (the README's headline table is this, produced by the code)."""
    c = doc["config"]
    lines = [f"paired evaluation: seeds {', '.join(map(str, c['seeds']))}; {c['trials']} trials a run"
             + (f", {c['transfer_trials'] or c['trials']} on the {c['transfer']} pieces" if c["transfer"] else ""),
             ""]
    head = (f"{'run':36s} {'trials':>6s} {'success [95% Wilson]':>22s} {'1st half':>8s} {'2nd half':>8s} "
            f"{'to 90%':>10s} {'viol.':>5s} {'max/exp':>7s} {'prefs':>5s} {'tunings':>7s} {'rev.':>4s} {'unexpl.':>7s} "
            f"{'refused':>7s} {'errors':>6s}")
    for g in dict.fromkeys(r["group"] for r in doc["rows"]):
        lines += [f"-- {g}", head]
        for r in (r for r in doc["rows"] if r["group"] == g):
            lo, hi = r["wilson95"]
            worst = max(r["max_violations_of_one_expectation_per_run"].values(), default=0)
            prefs = sum(r["preferences_learned"]) / len(r["preferences_learned"])
            tunings = sum(r["tunings"]) / len(r["tunings"])
            rev = max(r.get("max_reversals_in_one_context", [0]), default=0)
            lines.append(f"{r['row']:36s} {r['trials']:6d} {_pct(r['success_rate']):>5s} [{_pct(lo):>4s}, {_pct(hi):>4s}]"
                         f"       {_pct(r['success_rate_first_half']):>8s} {_pct(r['success_rate_last_half']):>8s} "
                         f"{_to90(r['trials_to_rolling_90']):>10s} {r['violations']:5d} {worst:7d} {prefs:5.1f} "
                         f"{tunings:7.1f} {rev:4d} {r['unexplained']:7d} {r['refusals']:7d} {r['errors']:6d}")
        for r in (r for r in doc["rows"] if r["group"] == g):
            if r["failures_by_expectation"]:
                exp = ", ".join(f"{n} x {e}" for e, n in sorted(r["failures_by_expectation"].items(), key=lambda kv: -kv[1]))
                lines.append(f"   {r['row']}: violated {exp}")
            if r["failures_by_outcome"]:
                out = ", ".join(f"{n} x {e}" for e, n in sorted(r["failures_by_outcome"].items(), key=lambda kv: -kv[1]))
                lines.append(f"   {r['row']}: failed as {out}")
        lines.append("")
    lines += ["columns: success pooled over seeds; to 90% = trials to a rolling 90% over 10 trials (median over",
              "  the seeds that reached it); viol. = violated expectations; max/exp = most violations of one",
              "  failure mode (expectation, numbers as #) in one run; prefs, tunings = per run (mean); rev. = most",
              "  reversals of one parameter's direction in one context in one run; unexpl. = violations nothing explained", ""]
    for f in doc.get("failed_cells", []):
        lines.append(f"FAILED CELL (not in the rows): seed {f['seed']} {', '.join(f['rows'])} after "
                     f"{f['attempts']} attempts: {f['error']}")
    if doc["paired"]:
        lines.append("paired differences in success, per seed, mean [95% t interval over seeds]:")
    for p in doc["paired"]:
        lo, hi = p["t95"]
        per = ", ".join(f"{100 * d:+.0f}" for d in p["per_seed_difference"])
        lines.append(f"  {p['group']}: {p['comparison']}: {100 * p['mean_difference']:+.1f} points "
                     f"[{100 * lo:+.1f}, {100 * hi:+.1f}]  (per seed: {per})")
    return "\n".join(lines)


_COLOURS = {LEARNING: "tab:orange", TRANSFER_LEARNED: "tab:orange", FIXED: "tab:blue",
            LEARNING_NO_HAND_EYE: "tab:brown", "guaranteed": "tab:gray", "montecarlo": "tab:green",
            "tabular": "tab:purple"}
_SPARE_COLOURS = ("tab:red", "tab:pink", "tab:olive", "tab:cyan")


def _colour(row: str, method: str, used: set[str]) -> str:
    """A row's line colour: its own, else its method's, else a spare one not yet used in the plot."""
    colour = _COLOURS.get(row) or _COLOURS.get(method)
    if colour is None or colour in used:
        colour = next((c for c in _SPARE_COLOURS if c not in used), "black")
    used.add(colour)
    return colour


def plot_curves(doc: dict[str, Any], path: Path, window: int = 10) -> Path:
    """Learning curves: success over the last `window` trials, pooled over seeds, with Wilson bands."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = list(dict.fromkeys(r["group"] for r in doc["runs"]))
    fig, axes = plt.subplots(len(groups), 1, figsize=(8, 3.4 * len(groups)), dpi=110, squeeze=False)
    for ax, g in zip(axes[:, 0], groups, strict=True):
        used: set[str] = set()
        for row in dict.fromkeys(r["row"] for r in doc["runs"] if r["group"] == g):
            runs = [r for r in doc["runs"] if r["group"] == g and r["row"] == row]
            n_trials = min(len(r["trials"]) for r in runs)
            xs, mid, lo, hi = [], [], [], []
            for i in range(n_trials):
                chunk = [t["success"] for r in runs for t in r["trials"][max(0, i + 1 - window): i + 1]]
                a, b = wilson_interval(sum(chunk), len(chunk))
                xs.append(i)
                mid.append(sum(chunk) / len(chunk))
                lo.append(a)
                hi.append(b)
            colour = _colour(row, runs[0]["method"], used)
            line = ax.plot(xs, mid, lw=2, color=colour, label=f"{row} ({len(runs)} seeds)")[0]
            ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.15)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("trial")
        ax.set_ylabel(f"success, last {window} trials")
        ax.set_title(g)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=7, framealpha=0.8)
    fig.suptitle("GRASPER paired evaluation: same seeded scenes, pooled over seeds (95% Wilson bands)",
                 fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    with AtomicOutput(path, keep_suffix=True) as out:  # the old PNG or the new one, never half
        fig.savefig(out.temp, format="png")
    plt.close(fig)
    return path


def timing_summary(doc: dict[str, Any], row: str = LEARNING) -> dict[str, dict[str, float]]:
    """Median and p95 of each per-trial timing (ms) of one row's trials, pooled over seeds;
    ``refused_planning`` is the planning time of the trials whose scene was refused."""
    def summary(xs: list[float]) -> dict[str, float]:
        xs = sorted(xs)
        return {"median": xs[len(xs) // 2], "p95": xs[min(len(xs) - 1, math.ceil(0.95 * len(xs)) - 1)],
                "n": len(xs)}

    out: dict[str, dict[str, float]] = {}
    trials = [t for r in doc["runs"] if r["row"] == row for t in r["trials"]]
    for key in ("capture", "perception", "explanation", "planning", "execution", "tuning", "hand_eye", "rest", "total",
                "physics"):
        xs = [t["timings_ms"][key] for t in trials if key in t.get("timings_ms", {})]
        if xs:
            out[key] = summary(xs)
    refused = [t["timings_ms"]["planning"] for t in trials
               if t.get("refused") is not None and "planning" in t.get("timings_ms", {})]
    if refused:
        out["refused_planning"] = summary(refused)
    return out


def write_json(doc: dict[str, Any], path: Path) -> Path:
    """The comparison document, written atomically (NaN as null)."""
    from grasper.records import write_results

    return write_results(path, doc)
