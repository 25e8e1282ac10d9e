"""Trial records and the `--json` results format (design.md section 4).

A :class:`TrialRecord` is what one grasp trial leaves behind; :func:`summarize` turns a
list of them into the ``summary`` object and :func:`results_document` into the stable
JSON document other tools read::

    {"config": {...}, "trials": [TrialRecord, ...], "summary": {...}}
"""

from __future__ import annotations

import json
import math
import os
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from grasper.atomic import atomic_write_text

__all__ = [
    "Violation",
    "TrialRecord",
    "summarize",
    "results_document",
    "write_results",
    "validate_results",
    "windowed_success",
]

SCHEMA_VERSION = 1


@dataclass(frozen=True, slots=True)
class Violation:
    """A violated expectation: which operator, what was expected, what was read."""

    step: int
    operator: str
    expectation: str
    justification: str
    readings: dict[str, float]


@dataclass(slots=True)
class TrialRecord:
    """Everything one trial leaves behind (design.md section 3, "Scoring")."""

    index: int
    piece: str
    scene: dict[str, Any]
    success: bool
    outcome: str
    params: dict[str, Any] = field(default_factory=dict)
    plan: list[dict[str, Any]] = field(default_factory=list)
    readings: list[dict[str, Any]] = field(default_factory=list)
    violation: Violation | None = None
    tuned: list[dict[str, str]] = field(default_factory=list)
    preferences_posted: list[str] = field(default_factory=list)
    tuning_proof_id: str | None = None
    from_stored_plan: bool = False
    proof_nodes: int = 0
    proof_depth: int = 0
    refused: str | None = None
    unexplained: bool = False  # a violation no test within its error bound explains: nothing tuned
    error: str | None = None  # an error inside the trial ("Type: message"); the run went on
    hand_eye: dict[str, Any] | None = None  # the put-back look after the grasp (grasper.hand_eye), if one was taken
    timings_ms: dict[str, float] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The record as a JSON-ready dict (``violation`` null or an object)."""
        d = asdict(self)
        d["violation"] = asdict(self.violation) if self.violation is not None else None
        return d


def _median(xs: list[float]) -> float:
    if not xs:
        return math.nan
    s = sorted(xs)
    mid = len(s) // 2
    return s[mid] if len(s) % 2 else 0.5 * (s[mid - 1] + s[mid])


def _percentile(xs: list[float], q: float) -> float:
    if not xs:
        return math.nan
    s = sorted(xs)
    k = min(len(s) - 1, max(0, math.ceil(q / 100.0 * len(s)) - 1))
    return s[k]


def _rate(xs: list[TrialRecord]) -> float:
    return sum(r.success for r in xs) / len(xs) if xs else math.nan


def windowed_success(trials: list[TrialRecord], window: int = 10) -> list[tuple[int, int, float]]:
    """Success rate per consecutive window: ``[(first_index, last_index, rate), ...]``."""
    out = []
    for start in range(0, len(trials), window):
        chunk = trials[start : start + window]
        out.append((chunk[0].index, chunk[-1].index, _rate(chunk)))
    return out


def summarize(trials: list[TrialRecord], preferences_learned: int) -> dict[str, Any]:
    """The ``summary`` object: success rates by half, timings, failures by expectation."""
    half = len(trials) // 2
    plan_ms = [r.timings_ms.get("planning", math.nan) for r in trials if "planning" in r.timings_ms]
    trial_ms = [r.timings_ms.get("total", math.nan) for r in trials if "total" in r.timings_ms]
    tune_ms = [r.timings_ms["tuning"] for r in trials if "tuning" in r.timings_ms]
    failures = Counter(r.violation.expectation for r in trials if r.violation is not None)
    outcomes = Counter(r.outcome for r in trials if not r.success)
    errors = Counter(r.error for r in trials if r.error is not None)
    return {
        "trials": len(trials),
        "successes": sum(r.success for r in trials),
        "success_rate": _rate(trials),
        "success_rate_first_half": _rate(trials[:half]),
        "success_rate_last_half": _rate(trials[half:]),
        "median_plan_ms": _median(plan_ms),
        "p95_plan_ms": _percentile(plan_ms, 95),
        "median_trial_ms": _median(trial_ms),
        "median_tuning_ms": _median(tune_ms),
        "preferences_learned": preferences_learned,
        "violations": sum(r.violation is not None for r in trials),
        "failures_by_expectation": dict(failures),
        "failed_outcomes": dict(outcomes),
        "refusals": sum(r.refused is not None for r in trials),
        "unexplained": sum(r.unexplained for r in trials),
        "errors": sum(errors.values()),
        "errors_by_message": dict(errors),
        "stored_plan_uses": sum(r.from_stored_plan for r in trials),
        "success_by_window": [list(w) for w in windowed_success(trials)],
    }


def results_document(
    config: dict[str, Any], trials: list[TrialRecord], preferences_learned: int
) -> dict[str, Any]:
    """The whole ``--json`` document."""
    return {
        "schema": SCHEMA_VERSION,
        "config": config,
        "trials": [t.to_json() for t in trials],
        "summary": summarize(trials, preferences_learned),
    }


def write_results(path: str | os.PathLike[str], document: dict[str, Any]) -> Path:
    """Write the document atomically as indented JSON (NaN written as null)."""
    text = json.dumps(_nan_to_none(document), indent=1, sort_keys=False) + "\n"
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(p, text)
    return p


def _nan_to_none(x: Any) -> Any:
    if isinstance(x, float) and math.isnan(x):
        return None
    if isinstance(x, dict):
        return {k: _nan_to_none(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_nan_to_none(v) for v in x]
    return x


_TRIAL_KEYS = {"index": int, "piece": str, "success": bool, "tuned": list, "params": dict,
               "timings_ms": dict}
_SUMMARY_KEYS = ("trials", "successes", "success_rate", "success_rate_first_half",
                 "success_rate_last_half", "median_plan_ms", "preferences_learned")


def validate_results(document: dict[str, Any]) -> list[str]:
    """Problems found in a results document (empty list = valid per design.md section 4)."""
    problems: list[str] = []
    for key in ("config", "trials", "summary"):
        if key not in document:
            problems.append(f"missing top-level key `{key}`")
    for i, t in enumerate(document.get("trials", [])):
        for key, typ in _TRIAL_KEYS.items():
            if not isinstance(t.get(key), typ):
                problems.append(f"trials[{i}].{key} is not a {typ.__name__}")
        v = t.get("violation", "absent")
        if v == "absent":
            problems.append(f"trials[{i}].violation missing")
        elif v is not None and not {"step", "expectation", "readings"} <= set(v):
            problems.append(f"trials[{i}].violation lacks step/expectation/readings")
        for tu in t.get("tuned", []):
            if not {"parameter", "direction"} <= set(tu) <= {"parameter", "direction", "context"}:
                problems.append(f"trials[{i}].tuned entry {tu!r} is not {{parameter, direction[, context]}}")
    summary = document.get("summary", {})
    for key in _SUMMARY_KEYS:
        if key not in summary:
            problems.append(f"summary.{key} missing")
    return problems
