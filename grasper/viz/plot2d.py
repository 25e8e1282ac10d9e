"""Small line plots with axes, drawn as 2-D primitives for rerun's 2-D views.

rerun's time series view plots against the timeline the viewer is on.  A plot that
belongs to one trial (its readings over the trial's own time, a quality function over
a parameter's values) must still change with the ``trial`` timeline, so it is drawn
here: line strips and labelled points in a fixed box of view units, with its own axes,
ticks and units.  The view shows the box through fixed visual bounds
(:func:`visual_bounds`), so the axes do not move from trial to trial.

View units: x to the right, y *down* (as in an image); a data y is flipped into it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import rerun as rr
import rerun.blueprint as rrb

__all__ = ["PlotFrame", "nice_ticks", "format_number", "axes", "text_column", "visual_bounds",
           "AXIS_GREY", "LABEL_DROP"]

AXIS_GREY = [90, 90, 90]
LABEL_DROP = 7.0  # a label is drawn centred *below* its anchor: lift the anchor this much
_TICK_LEN = 5.0  # view units
_MARGIN = (150.0, 34.0, 54.0)  # left, top, bottom: room for labels (view units)


@dataclass(frozen=True, slots=True)
class PlotFrame:
    """A data rectangle mapped onto a box of ``width`` x ``height`` view units.

    >>> f = PlotFrame((0.0, 10.0), (0.0, 100.0), width=200.0, height=100.0)
    >>> f.to_view([0.0, 10.0], [0.0, 100.0]).tolist()
    [[0.0, 100.0], [200.0, 0.0]]
    >>> PlotFrame((1.0, 1.0), (0.0, 1.0))
    Traceback (most recent call last):
    ...
    ValueError: `x_range` must be increasing, got (1.0, 1.0)
    """

    x_range: tuple[float, float]
    y_range: tuple[float, float]
    width: float = 600.0
    height: float = 200.0

    def __post_init__(self) -> None:
        for name, (lo, hi) in (("x_range", self.x_range), ("y_range", self.y_range)):
            if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
                raise ValueError(f"`{name}` must be increasing, got {(lo, hi)!r}")

    def to_view(self, x: npt.ArrayLike, y: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """(N,2) view positions of data points (x, y), clipped to the box."""
        xs = np.clip(np.asarray(x, dtype=np.float64), *self.x_range)
        ys = np.clip(np.asarray(y, dtype=np.float64), *self.y_range)
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        u = (xs - x0) / (x1 - x0) * self.width
        v = self.height - (ys - y0) / (y1 - y0) * self.height
        return np.column_stack([np.atleast_1d(u), np.atleast_1d(v)])

    def x_view(self, x: float) -> float:
        return float(self.to_view([x], [self.y_range[0]])[0, 0])

    def y_view(self, y: float) -> float:
        return float(self.to_view([self.x_range[0]], [y])[0, 1])


def nice_ticks(lo: float, hi: float, count: int = 5) -> list[float]:
    """Round tick values (1, 2 or 5 times a power of ten apart) covering [lo, hi].

    >>> nice_ticks(0.0, 5.5)
    [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    >>> nice_ticks(30.04, 90.0)
    [40.0, 50.0, 60.0, 70.0, 80.0, 90.0]
    >>> nice_ticks(-1.0, 1.0, 4)
    [-1.0, -0.5, 0.0, 0.5, 1.0]
    >>> nice_ticks(2.0, 2.0)
    [2.0]
    """
    if not hi > lo:
        return [float(lo)]
    raw = (hi - lo) / max(count, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1.0, 2.0, 5.0, 10.0)), key=lambda st: abs(math.log(st / raw)))
    first = math.ceil(lo / step - 1e-9) * step
    ticks = []
    k = 0
    while first + k * step <= hi + 1e-9 * step:
        ticks.append(round(first + k * step, 10) + 0.0)
        k += 1
    return ticks


def format_number(v: float, digits: int = 2) -> str:
    """A number for people: no trailing zeros, at most ``digits`` decimals (two
    significant digits below 0.1, so a small value does not read as 0).

    >>> [format_number(x) for x in (5.0, 26.080257, -0.004821, 0.0, 1e6)]
    ['5', '26.08', '-0.0048', '0', '1000000']
    >>> format_number(100.0, digits=0)
    '100'
    """
    if 0.0 < abs(v) < 0.1:
        return f"{v:.2g}"
    s = f"{v:.{digits}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def axes(frame: PlotFrame, x_label: str, y_label: str, *, x_ticks: Sequence[float] | None = None,
         y_ticks: Sequence[float] | None = None) -> dict[str, rr.AsComponents]:
    """The axes of a plot: entity name (relative to the plot) -> archetype to log.

    Tick labels below the x axis and left of the y axis, the x title under the ticks, the
    y title in the left margin, light grid lines at the y ticks.
    """
    xt = list(x_ticks) if x_ticks is not None else nice_ticks(*frame.x_range)
    yt = list(y_ticks) if y_ticks is not None else nice_ticks(*frame.y_range, count=4)
    h, w = frame.height, frame.width
    lines = [[[0.0, 0.0], [0.0, h], [w, h]]]
    lines += [[[frame.x_view(x), h], [frame.x_view(x), h + _TICK_LEN]] for x in xt]
    lines += [[[0.0, frame.y_view(y)], [-_TICK_LEN, frame.y_view(y)]] for y in yt]
    grid = [[[0.0, frame.y_view(y)], [w, frame.y_view(y)]] for y in yt]
    return {
        "axes/lines": rr.LineStrips2D(lines, colors=[AXIS_GREY], radii=0.6, draw_order=1.0),
        "axes/grid": rr.LineStrips2D(grid, colors=[[228, 228, 228]], radii=0.3, draw_order=0.5),
        "axes/x_ticks": rr.Points2D([[frame.x_view(x), h + 6.0] for x in xt], radii=0.01,
                                    colors=[AXIS_GREY], labels=[format_number(x) for x in xt],
                                    show_labels=True),
        "axes/y_ticks": rr.Points2D([[-24.0, frame.y_view(y) - LABEL_DROP] for y in yt],
                                    radii=0.01, colors=[AXIS_GREY],
                                    labels=[format_number(y) for y in yt], show_labels=True),
        "axes/titles": rr.Points2D([[w / 2.0, h + 28.0], [-92.0, h / 2.0 - LABEL_DROP]],
                                   radii=0.01, colors=[[50, 50, 50]], labels=[x_label, y_label],
                                   show_labels=True),
    }


def text_column(x: float, y0: float, texts: Sequence[str], colors: Sequence[list[int]],
                line: float = 18.0) -> rr.Points2D:
    """Labels one under another, centred on x (a legend), in their colours."""
    return rr.Points2D([[x, y0 + line * i - LABEL_DROP] for i in range(len(texts))], radii=0.01,
                       colors=list(colors), labels=list(texts), show_labels=True)


def visual_bounds(width: float = 600.0, height: float = 200.0,
                  right: float = 40.0) -> rrb.VisualBounds2D:
    """What a view of a plot of this box size should show: the box, its labels, and
    ``right`` view units beside it (for a legend)."""
    left, top, bottom = _MARGIN
    return rrb.VisualBounds2D(x_range=[-left, width + right], y_range=[-top, height + bottom])
