"""The fleet's figures (issue 14): its learning curve against one workcell alone, over several fleets.

A fleet's curve is its trials in the order they ended; one workcell alone is `grasper trials`
from a fresh KB.  For each: success, trials to a rolling 90 % (10 trials) and failures per
mode.  Over several fleets (each with its own seeds, from a fresh KB): success pooled with
its 95 % Wilson interval, the mean trials to a rolling 90 % over the runs that reached it
with a 95 % t interval (and how many did), failures of each mode per 100 trials (mean over
the runs, 95 % t interval), and the paired difference in success, fleet - alone.
Pure functions of the documents: no Ray, no Prolog.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from typing import Any

__all__ = ["curve_summary", "fleet_figures", "format_fleet", "ERROR", "UNEXPLAINED"]

ARMS = ("fleet", "alone")


ERROR, UNEXPLAINED = "trial error", "failed, no expectation violated"


def _mode(t: dict[str, Any]) -> str | None:
    """A trial's failure mode: its violated expectation (numbers abstracted), else an error or
    an unexplained failure; None for a success without a violation."""
    from grasper.compare import failure_mode

    if t.get("violation"):
        return failure_mode(t["violation"]["expectation"])
    if t.get("error"):
        return ERROR
    return None if t["success"] else UNEXPLAINED


def curve_summary(trials: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Success, trials to a rolling 90 % (10 trials) and failures per mode of trials in order
    (every failure has one: a trial that raised or failed unexplained is counted too)."""
    from grasper.stats import trials_to_rolling

    ok = [bool(t["success"]) for t in trials]
    modes = Counter(m for m in map(_mode, trials) if m is not None)
    return {"trials": len(ok), "successes": sum(ok), "trials_to_rolling_90": trials_to_rolling(ok),
            "failures_by_mode": dict(modes), "curve": ok}


def _interval(xs: Sequence[float]) -> dict[str, Any]:
    from grasper.stats import mean_interval

    m, lo, hi = mean_interval(list(xs))
    return {"mean": m, "low": lo, "high": hi, "n": len(xs)}


def _arm(summaries: Sequence[dict[str, Any]]) -> dict[str, Any]:
    from grasper.stats import wilson_interval

    n, k = sum(s["trials"] for s in summaries), sum(s["successes"] for s in summaries)
    lo, hi = wilson_interval(k, n)
    to90 = [s["trials_to_rolling_90"] for s in summaries]
    reached = [float(x) for x in to90 if x is not None]
    modes = sorted({m for s in summaries for m in s["failures_by_mode"]})
    per100 = {m: _interval([100.0 * s["failures_by_mode"].get(m, 0) / s["trials"] for s in summaries])
              for m in modes}
    return {"runs": len(summaries), "trials": n, "successes": k, "success": k / n if n else math.nan,
            "success_low": lo, "success_high": hi,
            "trials_to_rolling_90": {"per_run": to90, "reached": len(reached)} | _interval(reached),
            "failures_per_100_trials": per100,
            "failures_by_mode": dict(sum((Counter(s["failures_by_mode"]) for s in summaries), Counter()))}


def fleet_figures(fleets: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The figures over `fleets` (documents of :func:`grasper.fleet.run_fleet`), fleet and alone."""
    out: dict[str, Any] = {"fleets": len(fleets), "seeds": [f["seeds"] for f in fleets],
                           "fleet": _arm([f["summary"]["fleet"] for f in fleets])}
    paired = [f for f in fleets if "alone" in f["summary"]]
    if paired:
        out["alone"] = _arm([f["summary"]["alone"] for f in paired])
        out["alone_seeds"] = [f["alone_workcell"] for f in paired]

        def rate(s: dict[str, Any]) -> float:
            return s["successes"] / s["trials"]

        out["success_difference_points"] = _interval(
            [100.0 * (rate(f["summary"]["fleet"]) - rate(f["summary"]["alone"])) for f in paired])
    return out


def _num(x: float, fmt: str = ".1f") -> str:
    return "?" if math.isnan(x) else format(x, fmt)


def _bounds(d: dict[str, Any], fmt: str = ".1f", lo: float = -math.inf, hi: float = math.inf) -> str:
    """The interval, clipped to what the figure can be (a rate is never below 0)."""
    if math.isnan(d["low"]):
        return ""
    return f" [{_num(max(lo, d['low']), fmt)}, {_num(min(hi, d['high']), fmt)}]"


def _curve_line(name: str, s: dict[str, Any]) -> str:
    to90 = s["trials_to_rolling_90"]
    modes = ", ".join(f"{n} x {m}" for m, n in sorted(s["failures_by_mode"].items(), key=lambda kv: -kv[1]))
    return (f"  {name:22s} {s['successes']:4d}/{s['trials']:<4d} {100 * s['successes'] / s['trials']:3.0f}%   "
            f"trials to a rolling 90%: {'never' if to90 is None else to90}   failures: {modes or 'none'}")


def _arm_lines(name: str, a: dict[str, Any]) -> list[str]:
    t = a["trials_to_rolling_90"]
    to90 = (f"{_num(t['mean'])}{_bounds(t, lo=10)} trials ({t['reached']} of {a['runs']} runs reached it)"
            if t["reached"] else f"never (0 of {a['runs']} runs)")
    fails = "; ".join(f"{m}: {_num(d['mean'])}{_bounds(d, lo=0, hi=100)}" for m, d in
                      sorted(a["failures_per_100_trials"].items(), key=lambda kv: -kv[1]["mean"]))
    return [f"  {name:6s} success {a['successes']}/{a['trials']} {100 * a['success']:.0f}% "
            f"[{100 * a['success_low']:.0f}, {100 * a['success_high']:.0f}]   trials to a rolling 90%: {to90}",
            f"         failures per 100 trials: {fails or 'none'}"]


def format_fleet(doc: dict[str, Any]) -> str:
    """The fleets' curves, one line each, then the figures over them (intervals from 2 fleets on)."""
    lines: list[str] = []
    for f in doc["fleets"]:
        seeds = f["seeds"]
        lines.append(f"fleet of {len(seeds)} workcells (seeds {', '.join(map(str, seeds))}), "
                     f"{f['trials_per_workcell']} trials each, one shared KB ({f['learned_file'] or 'a temporary one'}), "
                     f"{len(f['preferences'])} preferences")
        lines.append(_curve_line("fleet", f["summary"]["fleet"]))
        if "alone" in f["summary"]:
            lines.append(_curve_line(f"alone (workcell {f['alone_workcell']})", f["summary"]["alone"]))
        for w in f["failed_workcells"]:
            lines.append(f"  FAILED WORKCELL (its trials are not in the figures): seed {w['workcell']}: {w['error']}")
    fig = doc["figures"]
    if fig["fleets"] < 2:
        lines.append("one fleet: no intervals (--repeats 3 --fresh for the figures over several fleets)")
        return "\n".join(lines)
    lines.append(f"\nover {fig['fleets']} fleets, each from a fresh KB, 95% intervals "
                 "(success: Wilson, pooled; the rest: t, over the runs):")
    lines += _arm_lines("fleet", fig["fleet"])
    if "alone" in fig:
        lines += _arm_lines("alone", fig["alone"])
        d = fig["success_difference_points"]
        lines.append(f"  fleet - alone, success: {_num(d['mean'], '+.1f')}{_bounds(d, '+.1f', -100, 100)} points "
                     f"(paired by fleet; alone = its first workcell's seed)")
    return "\n".join(lines)
