"""Hand-made ObjectFacts scenes for the baseline tests (table frame, mm, CCW)."""

from __future__ import annotations

import numpy as np

from grasper.perception import ObjectFacts

CENTRE = (330.0, 0.0)


def facts(name: str, vertices: list[tuple[float, float]], hausdorff_mm: float = 0.5) -> ObjectFacts:
    v = tuple((float(x), float(y)) for x, y in vertices)
    return ObjectFacts(name, v, np.array(v, dtype=np.float64), hausdorff_mm, len(v))


def rectangle(name: str, cx: float, cy: float, w: float, h: float) -> ObjectFacts:
    """An axis-aligned ``w`` x ``h`` rectangle centred at (cx, cy); f1-f3 close along y."""
    return facts(name, [(cx - w / 2, cy - h / 2), (cx + w / 2, cy - h / 2),
                        (cx + w / 2, cy + h / 2), (cx - w / 2, cy + h / 2)])


def trapezoid(name: str, cx: float, cy: float) -> ObjectFacts:
    """Parallel f1 (bottom, 40 mm) and f3 (top, 20 mm), 20 mm apart; f2 and f4 at ~53 deg."""
    return facts(name, [(cx - 20, cy - 10), (cx + 20, cy - 10), (cx + 10, cy + 10), (cx - 10, cy + 10)])


def wedge(name: str, cx: float, cy: float) -> ObjectFacts:
    """Long faces f1, f3 13.7 deg from parallel (14 mm apart); parallel short ends f2-f4."""
    return facts(name, [(cx - 25, cy - 4), (cx + 25, cy - 10), (cx + 25, cy + 10), (cx - 25, cy + 4)])
