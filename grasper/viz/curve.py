"""The learning curve: success per trial, a rolling rate, and where tuning happened."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from grasper.atomic import AtomicOutput  # noqa: E402

if TYPE_CHECKING:
    from grasper.records import TrialRecord

__all__ = ["rolling_rate", "plot_learning_curve"]


def rolling_rate(successes: list[bool], window: int = 10) -> list[float]:
    """Success rate over the last `window` trials (fewer at the start).

    >>> rolling_rate([True, False, True, True], window=2)
    [1.0, 0.5, 0.5, 1.0]
    >>> rolling_rate([])
    []
    """
    out = []
    for i in range(len(successes)):
        chunk = successes[max(0, i + 1 - window) : i + 1]
        out.append(sum(chunk) / len(chunk))
    return out


def plot_learning_curve(
    trials: list[TrialRecord],
    path: str | os.PathLike[str],
    *,
    title: str = "GRASPER learning curve",
    window: int = 10,
) -> Path:
    """Write a PNG: per-trial outcome dots, rolling success rate, tuning events."""
    idx = [t.index for t in trials]
    ok = [t.success for t in trials]
    fig, ax = plt.subplots(figsize=(8, 3.6), dpi=110)
    ax.scatter(idx, [1.04 if s else -0.04 for s in ok], s=14,
               c=["tab:green" if s else "tab:red" for s in ok], label="trial (success / failure)")
    ax.plot(idx, rolling_rate(ok, window), color="tab:blue", lw=2,
            label=f"success rate, last {window} trials")
    for t in trials:
        for tu in t.tuned:
            ax.axvline(t.index, color="tab:orange", alpha=0.35, lw=1)
            ax.annotate(f"{tu['parameter']} {tu['direction']}", (t.index, 0.5), rotation=90,
                        fontsize=6, color="tab:orange", ha="right", va="center")
    ax.set_ylim(-0.12, 1.12)
    ax.set_xlabel("trial")
    ax.set_ylabel("success")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with AtomicOutput(p, keep_suffix=True) as out:  # the old PNG or the new one, never half
        fig.savefig(out.temp, format="png")
    plt.close(fig)
    return p
