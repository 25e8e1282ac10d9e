"""A parameter's quality function as a plot of its own: axis with units, the learned
preferences as intervals, the value the trial's plan chose.

The function is the one the knowledge base holds after the trial (so a tuning of this
trial already shows), sampled in the context of the trial's plan between L_low(C) and
L_high(C) (:meth:`grasper.kb.KnowledgeBase.quality_function`).  A preference's bounds are
expressions (``l_low``, ``mid(...)``); their values in this context are the quality
function's breakpoints of the same expression, so nothing is evaluated here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import rerun as rr

from grasper.viz.plot2d import LABEL_DROP, PlotFrame, axes, format_number, nice_ticks

__all__ = ["preference_intervals", "quality_plot", "axis_title"]

_CURVE, _CHOSEN = [235, 140, 20], [30, 30, 30]
_RELATION_COLOR = {"increasing": [40, 160, 60], "decreasing": [150, 60, 190]}
_BAR_GAP = 26.0  # view units between stacked preference bars (each has a label below)


def axis_title(parameter: Any) -> str:
    """``opening_width (mm)``, or the bare name if the theory gives no unit."""
    return f"{parameter.name} ({parameter.unit})" if parameter.unit else str(parameter.name)


def preference_intervals(quality: Any, preferences: Sequence[Any]) -> list[tuple[Any, float, float]]:
    """(preference, low, high) in the plan's context, for the preferences of this parameter
    whose bounds are breakpoints of the quality function (all of them, by construction).

    >>> from types import SimpleNamespace as S
    >>> q = S(parameter="w", breakpoints=(("l_low", 30.0, 0.0), ("l_high", 90.0, 1.0)))
    >>> p = S(parameter="w", low="l_low", high="l_high", relation="increasing")
    >>> [(lo, hi) for _, lo, hi in preference_intervals(q, [p, S(parameter="v")])]
    [(30.0, 90.0)]
    """
    at = {expr: x for expr, x, _ in quality.breakpoints}
    return [(p, at[p.low], at[p.high]) for p in preferences
            if p.parameter == quality.parameter and p.low in at and p.high in at]


def quality_plot(parameter: Any, quality: Any, preferences: Sequence[Any], *,
                 y_range: tuple[float, float], width: float = 600.0,
                 height: float = 150.0) -> dict[str, rr.AsComponents]:
    """The plot of one parameter: entity name -> archetype to log."""
    xs, qs = list(quality.x), list(quality.quality)
    x0, x1 = (min(xs), max(xs)) if xs else (0.0, 1.0)
    if x1 - x0 < 1e-9:
        x0, x1 = x0 - 1.0, x1 + 1.0
    frame = PlotFrame((x0, x1), y_range, width=width, height=height)
    lo_q, hi_q = y_range
    out = axes(frame, axis_title(parameter), "quality",
               y_ticks=[t for t in nice_ticks(lo_q, hi_q, 4) if float(t).is_integer()] or None)
    out["curve"] = rr.LineStrips2D([frame.to_view(xs, qs)], colors=[_CURVE], radii=1.4,
                                   draw_order=3.0)
    bars, colors, labels = [], [], []
    for i, (p, lo, hi) in enumerate(preference_intervals(quality, preferences)):
        y = 10.0 + _BAR_GAP * i
        bars.append([[frame.x_view(lo), y], [frame.x_view(hi), y]])
        colors.append(_RELATION_COLOR.get(p.relation, _CURVE))
        labels.append(f"{p.id}: {p.relation} (trial {p.trial.lstrip('t')})")
    out["preferences"] = rr.LineStrips2D(bars, colors=colors, radii=2.5, labels=labels,
                                         show_labels=True, draw_order=4.0)
    if quality.chosen is not None:
        xc = frame.x_view(float(quality.chosen))
        unit = f" {parameter.unit}" if parameter.unit else ""
        text = f"chosen {format_number(float(quality.chosen))}{unit}"
        out["chosen"] = rr.LineStrips2D([[[xc, -4.0], [xc, height]]], colors=[_CHOSEN], radii=0.8,
                                        draw_order=5.0)
        out["chosen_label"] = rr.Points2D([[min(max(xc, 50.0), width - 50.0), -18.0 - LABEL_DROP]],
                                          radii=0.01, colors=[_CHOSEN], labels=[text], show_labels=True)
    else:
        out["chosen"] = rr.Clear(recursive=False)
        out["chosen_label"] = rr.Clear(recursive=False)
    return out
