"""`grasper sweep`: a grid of cells (seeds x clutter levels x piece sets x methods) on Ray (issue 14).

A **cell** is one `grasper trials` run: one workcell seed, one clutter level, one piece
set and one method, learning from a fresh KB of its own (``fixed`` is GRASPER with
learning off from the initial KB; ``grasper`` and the baselines learn).  Each cell is a
Ray task that runs in a fresh worker process (``max_calls=1``: SWI-Prolog is embedded
once per process, and its state must not leak from one cell into the next), so a cell's
trials are exactly those of `grasper trials` with the same options (the test compares
them).  A cell whose worker process dies, or whose run raises, is run again from scratch
by Ray (``max_retries``, ``retry_exceptions``) up to :data:`grasper.compare.CELL_ATTEMPTS`
times; then it is reported in ``failed_cells``, never silently lost.

By default Ray is started in-process on this machine with ``workers`` CPUs; ``address``
connects to an existing cluster instead (every node needs this checkout, set up with
`make setup`, see the README's "Sweeps on Ray").  The merged document has a top-level
``cells`` list, each cell with ``seed``, ``clutter``, ``pieces``, ``method`` and the
``config``, ``trials`` and ``summary`` that `grasper trials --json` writes; the paired
rows and the table and plot are those of :mod:`grasper.compare`.
"""

from __future__ import annotations

import logging
import os
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from grasper.compare import CELL_ATTEMPTS, FIXED, LEARNING, paired_rows, summarize_rows

__all__ = ["SweepConfig", "SweepCell", "METHODS", "TASK_OPTIONS", "cells_for", "run_sweep_cell", "run_sweep",
           "start_ray", "worker_scaling", "format_scaling", "compare_runs", "table_doc"]

METHODS = ("grasper", "fixed", "guaranteed", "montecarlo", "tabular")
_ROWS = {"grasper": LEARNING, "fixed": FIXED}  # the other methods' rows are their names


@dataclass(frozen=True, slots=True)
class SweepConfig:
    """The grid and where it runs."""

    seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    trials: int = 60
    clutter: tuple[str, ...] = ("low",)
    pieces: tuple[str, ...] = ("train",)
    methods: tuple[str, ...] = ("grasper", "fixed")
    piece_size_mm: float = 60.0
    workers: int = 0  # local Ray's CPUs (0: one per core); with `address`, tasks in flight (0: no cap)
    address: str | None = None  # an existing Ray cluster; None: start Ray in-process
    progress: bool = True

    def __post_init__(self) -> None:
        if not self.seeds or len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"`seeds` must name at least one workcell seed, none twice, got {self.seeds}")
        if self.trials < 1:
            raise ValueError(f"`trials` must be >= 1, got {self.trials}")
        for c in self.clutter:
            if c not in ("none", "low", "high"):
                raise ValueError(f"`clutter` must be none, low or high, got {c!r}")
        if not self.methods or any(m not in METHODS for m in self.methods):
            raise ValueError(f"`methods` must be out of {', '.join(METHODS)}, got {self.methods}")
        if not self.clutter or not self.pieces:
            raise ValueError("`clutter` and `pieces` must name at least one level and one piece set")
        if self.workers < 0:
            raise ValueError(f"`workers` must be >= 0, got {self.workers}")


@dataclass(frozen=True, slots=True)
class SweepCell:
    """One cell of the grid: one `grasper trials` run from a fresh KB."""

    seed: int
    clutter: str
    pieces: str
    method: str
    trials: int
    piece_size_mm: float = 60.0

    def run_config(self, kb_dir: Path) -> Any:
        """The `grasper trials` options of this cell, learning into `kb_dir` from a fresh KB."""
        from grasper.experiment import RunConfig

        return RunConfig(trials=self.trials, seed=self.seed, kb_dir=kb_dir, fresh=True,
                         learn=self.method != "fixed", pieces=self.pieces, piece_size_mm=self.piece_size_mm,
                         clutter=self.clutter, method="grasper" if self.method == "fixed" else self.method,
                         progress=False)


def cells_for(cfg: SweepConfig) -> list[SweepCell]:
    """The grid, clutter-major then piece set, seed and method."""
    return [SweepCell(seed, clutter, pieces, method, cfg.trials, cfg.piece_size_mm)
            for clutter in cfg.clutter for pieces in cfg.pieces for seed in cfg.seeds for method in cfg.methods]


def run_sweep_cell(cell: SweepCell) -> dict[str, Any]:
    """Run one cell in this process, in a temporary KB folder; the cell's part of the document."""
    from grasper.experiment import run_trials

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="grasper-sweep-") as tmp:
        kb_dir = Path(tmp) / "kb"
        kb_dir.mkdir()
        doc = run_trials(cell.run_config(kb_dir)).document
    return {"seed": cell.seed, "clutter": cell.clutter, "pieces": cell.pieces, "method": cell.method,
            "config": doc["config"], "trials": doc["trials"], "summary": doc["summary"],
            "cell_s": time.perf_counter() - t0}


def _task(cell: SweepCell) -> dict[str, Any]:
    """The body of the Ray task: quiet logging, then the cell; with the process it ran in (its pid,
    and whether SWI-Prolog was already embedded in it: never, with ``max_calls=1``)."""
    preloaded = "janus_swi" in sys.modules
    logging.basicConfig(level=logging.ERROR)
    return run_sweep_cell(cell) | {"process": {"pid": os.getpid(), "prolog_preloaded": preloaded}}


# one CPU; a fresh worker process per cell (Prolog's state must not reach the next); retried on failure
TASK_OPTIONS: dict[str, Any] = {"num_cpus": 1, "max_calls": 1, "max_retries": CELL_ATTEMPTS - 1,
                                "retry_exceptions": True}


def _remote() -> Any:
    """The Ray remote function of a cell (:data:`TASK_OPTIONS`)."""
    import ray

    return ray.remote(**TASK_OPTIONS)(_task)


def start_ray(address: str | None, num_cpus: int) -> bool:
    """Connect to the Ray cluster at `address`, or start a local Ray with `num_cpus` CPUs and no
    dashboard; True if this call started Ray here (the caller then shuts it down).  Used by
    `grasper sweep` and `grasper fleet` alike; a Ray already initialized in this process is used as is.
    """
    import ray

    if ray.is_initialized():
        return False
    if address:
        ray.init(address=address, log_to_driver=False, logging_level=logging.WARNING)
    else:
        # "local": a new instance here, even if another Ray runs on this machine (or left its address)
        ray.init(address="local", num_cpus=max(1, num_cpus), include_dashboard=False, log_to_driver=False,
                 logging_level=logging.WARNING)
    return True


def run_sweep(cfg: SweepConfig) -> dict[str, Any]:
    """Run every cell as a Ray task; the merged document (cells, rows, paired, failed cells, timing)."""
    import ray
    from tqdm import tqdm

    cells = cells_for(cfg)
    t0 = time.perf_counter()
    started = start_ray(cfg.address, cfg.workers or os.cpu_count() or 1)
    ready_s = time.perf_counter() - t0
    try:
        remote = _remote()
        cap = cfg.workers or len(cells)
        todo = list(range(len(cells)))
        running: dict[Any, int] = {}
        done: dict[int, dict[str, Any]] = {}
        failed: list[dict[str, Any]] = []
        bar = tqdm(total=len(cells), disable=not cfg.progress, unit="cell", desc="sweep",
                   dynamic_ncols=True, mininterval=0.2 if sys.stderr.isatty() else 10.0)
        try:
            while todo or running:
                while todo and len(running) < cap:
                    i = todo.pop(0)
                    running[remote.remote(cells[i])] = i
                (ref,), _ = ray.wait(list(running), num_returns=1)
                i = running.pop(ref)
                try:
                    done[i] = ray.get(ref)
                except ray.exceptions.RayError as err:  # after every attempt: reported, never lost
                    c = cells[i]
                    why = str(err).strip().splitlines()[-1] if str(err).strip() else type(err).__name__
                    failed.append({"seed": c.seed, "clutter": c.clutter, "pieces": c.pieces, "method": c.method,
                                   "rows": [_ROWS.get(c.method, c.method)], "attempts": CELL_ATTEMPTS,
                                   "error": f"{type(err).__name__}: {why}"})
                    bar.write(f"cell seed {c.seed} {c.method} ({c.clutter} clutter, {c.pieces}) failed "
                              f"after {CELL_ATTEMPTS} attempts: {why}")
                bar.update(1)
        finally:
            bar.close()
    finally:
        if started:
            ray.shutdown()
    wall_s = time.perf_counter() - t0
    out = [done[i] for i in sorted(done)]
    cell_s = [c.pop("cell_s") for c in out]
    processes = [c.pop("process") for c in out]
    runs = compare_runs(out)
    slots = cfg.workers or (os.cpu_count() or 1)
    return {"config": asdict(cfg), "cells": out, "rows": summarize_rows(runs), "paired": paired_rows(runs),
            "failed_cells": failed,
            "timing": {"wall_s": wall_s, "ray_start_s": ready_s, "cell_s": cell_s, "workers": slots,
                       "overhead_per_task_s": _overhead(wall_s - ready_s, cell_s, slots) if not cfg.address else None,
                       "processes": processes}}


def worker_scaling(cfg: SweepConfig, workers: Sequence[int] = (1, 2)) -> dict[str, Any]:
    """The same grid on a local Ray of 1 and then 2 workers (by default): each run's wall time
    (Ray's start included, and without it), overhead per task and mean cell time; the ratio of
    the first run's wall time to the last's, and the same without Ray's start."""
    if cfg.address:
        raise ValueError("the worker scaling is measured on a local Ray, not on a cluster (`address`)")
    runs = []
    for w in workers:
        t = run_sweep(SweepConfig(**(asdict(cfg) | {"workers": w, "progress": False})))
        doc_t, failed = t["timing"], len(t["failed_cells"])
        runs.append({"workers": w, "wall_s": doc_t["wall_s"], "ray_start_s": doc_t["ray_start_s"],
                     "tasks_s": doc_t["wall_s"] - doc_t["ray_start_s"],
                     "overhead_per_task_s": doc_t["overhead_per_task_s"],
                     "cell_s_mean": sum(doc_t["cell_s"]) / len(doc_t["cell_s"]) if doc_t["cell_s"] else None,
                     "failed_cells": failed,  # and what the cells did, to tell a sound run from a broken one
                     "trials_run": sum(len(c["trials"]) for c in t["cells"]),
                     "successes": sum(sum(bool(x["success"]) for x in c["trials"]) for c in t["cells"]),
                     "trial_errors": sum(sum(bool(x.get("error")) for x in c["trials"]) for c in t["cells"])})
    first, last = runs[0], runs[-1]
    return {"cells": len(cells_for(cfg)), "seeds": list(cfg.seeds), "trials": cfg.trials,
            "clutter": list(cfg.clutter), "methods": list(cfg.methods), "runs": runs,
            "ratio": first["wall_s"] / last["wall_s"], "tasks_ratio": first["tasks_s"] / last["tasks_s"]}


def format_scaling(s: dict[str, Any]) -> str:
    """One paragraph: the ratio and each run's wall time and overhead per task."""
    runs = "; ".join(f"{r['workers']} worker{'s' if r['workers'] > 1 else ''} {r['wall_s']:.1f} s (Ray ready in "
                     f"{r['ray_start_s']:.1f} s, overhead {r['overhead_per_task_s']:.1f} s a task, cells "
                     f"{r['cell_s_mean']:.1f} s)" for r in s["runs"])
    failed = sum(r["failed_cells"] for r in s["runs"])
    errors = sum(r["trial_errors"] for r in s["runs"])
    ok = "; ".join(f"{r['successes']}/{r['trials_run']}" for r in s["runs"])
    return (f"sweep on Ray, {s['cells']} cells (seeds {','.join(map(str, s['seeds']))} x {','.join(s['methods'])}, "
            f"{s['trials']} trials): wall-time ratio {s['ratio']:.2f} (without Ray's start {s['tasks_ratio']:.2f}); "
            f"{runs}; trials held {ok}" + (f"; {failed} FAILED CELL(S)" if failed else "")
            + (f"; {errors} TRIAL ERROR(S)" if errors else ""))


def _overhead(tasks_s: float, cell_s: Sequence[float], slots: int) -> float:
    """Worker time per task not spent in the cell itself: slots x wall time of the tasks, less the
    cells' own time, over the tasks (a fresh worker's start and imports, scheduling, idle slots)."""
    return (slots * tasks_s - sum(cell_s)) / len(cell_s) if cell_s else float("nan")


def compare_runs(cells: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The cells as :mod:`grasper.compare` runs (seed, row, group, method, compact trials, summary)."""
    from grasper.compare import _compact  # the compare's view of a trial record, shared on purpose

    return [{"seed": c["seed"], "row": _ROWS.get(c["method"], c["method"]),
             "group": f"{c['clutter']} clutter, {c['pieces']} pieces", "method": c["method"],
             "trials": [_compact(t) for t in c["trials"]], "summary": c["summary"]} for c in cells]


def table_doc(doc: dict[str, Any]) -> dict[str, Any]:
    """What :func:`grasper.compare.format_table` and :func:`~grasper.compare.plot_curves` read."""
    c = doc["config"]
    return {"config": {"seeds": c["seeds"], "trials": c["trials"], "transfer": None, "transfer_trials": None},
            "rows": doc["rows"], "paired": doc["paired"], "failed_cells": doc["failed_cells"],
            "runs": compare_runs(doc["cells"])}
