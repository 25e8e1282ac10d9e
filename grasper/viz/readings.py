"""The monitored readings of one trial on the trial's own time axis, one plot per unit.

The arm's traces (:class:`grasper.rtx.host.trace.Trace` samples: tip height, zed force,
gripper opening, grip force) of every executed operator are laid end to end: time 0 is
the first sample of the trial, and each operator starts where the previous one's samples
ended (operators that record no samples, such as ``move_to``, take no time here).  On
top go the operator boundaries, each monitored expectation drawn over its operator where
its form allows (``R < v``, ``R =< v``, ``R > v``, ``R >= v``, ``|R - c| =< tol``; an
``opening_change`` is relative to the opening before the operator), and the violated
reading, marked where it was read.

The expectation texts are the monitors' own (``grasper.kb.Monitor.expectation``); they are
parsed here only to be drawn.  Whether one held is decided in Prolog, never here: the
violated one is the :class:`~grasper.records.Violation` the executor reported.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import rerun as rr

from grasper.viz.plot2d import LABEL_DROP, PlotFrame, axes, format_number, nice_ticks, text_column

__all__ = ["SIGNALS", "UNITS", "OperatorSpan", "Threshold", "Marker", "TrialReadings",
           "parse_expectation", "trial_readings", "readings_plot"]

# Sample field -> (name, unit of its plot, colour, its series over the run); the unit names
# the plot it goes in.
SIGNALS: dict[str, tuple[str, str, list[int], str]] = {
    "height_mm": ("tip height", "mm", [40, 110, 230], "tip_height_mm"),
    "opening_mm": ("gripper opening", "mm", [150, 60, 190], "gripper_opening_mm"),
    "force": ("zed force", "force", [200, 60, 40], "zed_force"),
    "grip_force": ("grip force", "force", [40, 150, 130], "grip_force"),
}
# Each plot: its axis title and the y range shown (widened if the data go beyond it).
UNITS: dict[str, tuple[str, tuple[float, float]]] = {
    "mm": ("mm", (0.0, 100.0)),
    "force": ("drive units", (0.0, 70.0)),  # CURRENT_FORCE, on the MAX_FORCE scale
}
LEGEND_WIDTH = 470.0  # view units right of a readings plot for its legend
_LEGEND_LINE = 30.0  # view units between legend lines (labels keep their pixel size)
# The reading names of docs/interfaces.md section 2 -> the signal they are read from.
_READING_SIGNAL = {"force(zed)": "force", "position(zed)": "height_mm", "opening": "opening_mm",
                   "opening_change": "opening_mm"}
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_BAND = re.compile(rf"^\|\s*(?P<r>[\w()]+)\s*-\s*(?P<c>{_NUM})\s*\|\s*=<\s*(?P<tol>{_NUM})$")
_SIDE = re.compile(rf"^(?P<r>[\w()]+)\s*(?P<op><|=<|>|>=)\s*(?P<v>{_NUM})$")
_ORANGE, _RED = [235, 140, 20], [215, 30, 30]


@dataclass(frozen=True, slots=True)
class OperatorSpan:
    """Where one executed operator lies on the trial's time axis (s)."""

    step: int
    operator: str
    t0_s: float
    t1_s: float


@dataclass(frozen=True, slots=True)
class Threshold:
    """A monitored expectation drawn over its operator: the allowed band of one signal."""

    step: int
    signal: str
    t0_s: float
    t1_s: float
    low: float | None
    high: float | None
    text: str
    violated: bool


@dataclass(frozen=True, slots=True)
class Marker:
    """Where the violated reading was read: signal, time (s), value, what was expected."""

    signal: str
    t_s: float
    value: float
    text: str


@dataclass(frozen=True, slots=True)
class TrialReadings:
    """One trial's readings laid out on its own time axis."""

    spans: tuple[OperatorSpan, ...]
    signals: dict[str, tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]
    thresholds: tuple[Threshold, ...]
    violation: Marker | None
    untimed: tuple[str, ...]  # operators that recorded no samples ("0 move_to", ...)

    @property
    def duration_s(self) -> float:
        return max((s.t1_s for s in self.spans), default=0.0)


def parse_expectation(text: str) -> tuple[str, float | None, float | None] | None:
    """(reading, low, high) of an expectation text, or None if it has another form.

    >>> parse_expectation("force(zed) < 30")
    ('force(zed)', None, 30.0)
    >>> parse_expectation("|opening - 27.3| =< 4.0")
    ('opening', 23.3, 31.3)
    >>> parse_expectation("opening_change =< 2.0")
    ('opening_change', None, 2.0)
    >>> parse_expectation("stalled(gripper)") is None
    True
    """
    t = text.strip()
    if m := _BAND.match(t):
        c, tol = float(m["c"]), float(m["tol"])
        return m["r"], round(c - tol, 9), round(c + tol, 9)
    if m := _SIDE.match(t):
        v = float(m["v"])
        return (m["r"], None, v) if m["op"] in ("<", "=<") else (m["r"], v, None)
    return None


def trial_readings(execution: Any, monitors: Sequence[Any | None]) -> TrialReadings:
    """Lay out an :class:`~grasper.executor.Execution`; ``monitors[i]`` is operator i's."""
    spans, untimed, parts = [], [], {k: ([], []) for k in SIGNALS}
    marks: list[Threshold] = []
    violation = getattr(execution, "violation", None)
    marker: Marker | None = None
    t0 = 0.0
    for step in execution.steps:
        samples = list(getattr(step.trace, "samples", ()) or ())
        if not samples:
            untimed.append(f"{step.step} {step.operator}")
            continue
        ts = np.array([float(s.t_s) for s in samples]) + t0
        t1 = float(ts[-1])
        spans.append(OperatorSpan(step.step, step.operator, t0, t1))
        for k in SIGNALS:
            parts[k][0].append(ts)
            parts[k][1].append(np.array([float(getattr(s, k)) for s in samples]))
        monitor = monitors[step.step] if step.step < len(monitors) else None
        violated = violation is not None and violation.step == step.step
        if monitor is not None:
            th = _threshold(step, monitor.expectation, t0, t1, violated)
            marks.extend([th] if th is not None else [])
        if violated:
            marker = _marker(step, samples, ts, violation)
        t0 = t1
    signals = {k: (np.concatenate(v[0]), np.concatenate(v[1])) for k, v in parts.items() if v[0]}
    return TrialReadings(tuple(spans), signals, tuple(marks), marker, tuple(untimed))


def _threshold(step: Any, text: str, t0: float, t1: float, violated: bool) -> Threshold | None:
    parsed = parse_expectation(text)
    if parsed is None or parsed[0] not in _READING_SIGNAL:
        return None
    reading, low, high = parsed
    if reading == "opening_change":  # relative to the opening before the operator
        before = float(getattr(step.trace, "opening_before_mm", 0.0) or 0.0)
        width = high if high is not None else low
        assert width is not None
        low, high = before - width, before + width
        text = f"{text} ({format_number(before, 1)} ± {format_number(width, 1)} mm)"
    return Threshold(step.step, _READING_SIGNAL[reading], t0, t1, low, high, text, violated)


def _marker(step: Any, samples: list[Any], ts: npt.NDArray[np.float64], violation: Any) -> Marker:
    parsed = parse_expectation(violation.expectation)
    reading = parsed[0] if parsed is not None else ""
    signal = _READING_SIGNAL.get(reading, "force")
    values = np.array([float(getattr(s, signal)) for s in samples])
    i = int(np.argmax(values)) if reading == "force(zed)" else len(samples) - 1
    read = violation.readings.get(reading)
    shown = f"{reading} = {format_number(float(read), 1)}" if read is not None else "read"
    return Marker(signal, float(ts[i]), float(values[i]), f"violated: {shown}")


def readings_plot(readings: TrialReadings, unit: str, *, duration_s: float = 0.0,
                  width: float = 600.0, height: float = 200.0) -> dict[str, rr.AsComponents]:
    """The plot of one unit (``mm`` or ``force``): entity name -> archetype to log."""
    y_title, (y0, y1) = UNITS[unit]
    names = [k for k in SIGNALS if SIGNALS[k][1] == unit and k in readings.signals]
    top = max([y1] + [float(readings.signals[k][1].max()) for k in names])
    frame = PlotFrame((0.0, max(duration_s, readings.duration_s, 1.0)), (y0, top),
                      width=width, height=height)
    out = axes(frame, "time in the trial (s)", y_title, y_ticks=nice_ticks(y0, top, 4))
    for k in names:
        t, v = readings.signals[k]
        out[f"signals/{k}"] = rr.LineStrips2D([frame.to_view(t, v)], colors=[SIGNALS[k][2]],
                                              radii=1.0, draw_order=3.0)
    out.update(_operators(readings, frame))
    ths = [t for t in readings.thresholds if SIGNALS[t.signal][1] == unit]
    out["expectations"] = _expectations(ths, frame)
    legend = [(SIGNALS[k][0], SIGNALS[k][2]) for k in names] + _expectation_legend(readings, ths)
    if readings.untimed:
        legend.append((f"no samples: {', '.join(readings.untimed)}", [130, 130, 130]))
    out["legend"] = text_column(width + LEGEND_WIDTH / 2.0, 8.0, [t for t, _ in legend],
                                [c for _, c in legend], line=_LEGEND_LINE)
    marker = readings.violation
    if marker is not None and SIGNALS[marker.signal][1] == unit:
        out["violation"] = rr.Points2D(frame.to_view([marker.t_s], [marker.value]), radii=5.0,
                                       colors=[_RED], labels=[marker.text], show_labels=True,
                                       draw_order=5.0)
    else:
        out["violation"] = rr.Clear(recursive=False)
    return out


def _expectation_legend(readings: TrialReadings, ths: Sequence[Threshold]) -> list[tuple[str, list[int]]]:
    """One line per expectation text, naming the operators it monitors (red if violated)."""
    by_text: dict[str, list[Threshold]] = {}
    for t in ths:
        by_text.setdefault(t.text, []).append(t)
    names = {s.step: f"{s.step} {s.operator}" for s in readings.spans}
    return [(f"{', '.join(names.get(t.step, str(t.step)) for t in group)}: {text}",
             _RED if any(t.violated for t in group) else _ORANGE) for text, group in by_text.items()]


def _operators(readings: TrialReadings, frame: PlotFrame) -> dict[str, rr.AsComponents]:
    """A boundary line at the start of each operator, its step and name above the plot."""
    xs = [frame.x_view(s.t0_s) for s in readings.spans] + [frame.x_view(readings.duration_s)]
    mids = [0.5 * (frame.x_view(s.t0_s) + frame.x_view(s.t1_s)) for s in readings.spans]
    return {
        "operators/bounds": rr.LineStrips2D([[[x, 0.0], [x, frame.height]] for x in xs],
                                            colors=[[170, 170, 170]], radii=0.5, draw_order=2.0),
        "operators/names": rr.Points2D([[x, -14.0 - LABEL_DROP] for x in mids], radii=0.01,
                                       colors=[[60, 60, 60]],
                                       labels=[f"{s.step} {s.operator}" for s in readings.spans],
                                       show_labels=True),
    }


def _expectations(ths: Sequence[Threshold], frame: PlotFrame) -> rr.LineStrips2D:
    """Each expectation's bound(s) over its operator, red if it was the violated one."""
    strips, colors = [], []
    for th in ths:
        for b in (th.high, th.low):
            if b is not None:
                strips.append(frame.to_view([th.t0_s, th.t1_s], [b, b]).tolist())
                colors.append(_RED if th.violated else _ORANGE)
    return rr.LineStrips2D(strips, colors=colors, radii=1.2, draw_order=4.0)
