"""Ground-truth probes of a workcell state: scoring, grip margins and penetration.

These read contacts, so they are for scoring and tests, called once per trial or per
tick in a test, never inside ``MujocoArm.step``.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import mujoco
import numpy as np

__all__ = ["Outcome", "GripReport", "SUCCESS_LIFT_MM", "pad_contacts", "grip_report", "max_penetration_mm"]

SUCCESS_LIFT_MM = 20.0  # design.md section 3: lifted at least this far, held after 1 s


@dataclass(frozen=True, slots=True)
class Outcome:
    """Scored result of a trial (simulator ground truth; never fed to learning)."""

    success: bool
    lift_mm: float  # rise of the target above its settled height
    held: bool  # both pads touch the target
    reason: str


@dataclass(frozen=True, slots=True)
class GripReport:
    """How close the pad contacts on the target are to sliding (friction-cone margin)."""

    normal_n: tuple[float, float]  # total normal force on the target from pad a, pad b (N)
    tangential_n: tuple[float, float]  # total tangential (friction) force from each pad (N)
    friction: float  # the target's pad friction coefficient
    ratio: float  # largest tangential / normal over the two pads
    margin: float  # friction - ratio: > 0 holds, the size says by how much

    @property
    def margin_fraction(self) -> float:
        """`margin` as a fraction of the friction coefficient (1 = no load on friction)."""
        return self.margin / self.friction


def pad_contacts(
    model: mujoco.MjModel, data: mujoco.MjData, pad: int, targets: Collection[int]
) -> list[tuple[float, float]]:
    """(normal N, tangential N) of every contact between geom `pad` and geoms `targets`."""
    out = []
    f6 = np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        if (g1 == pad and g2 in targets) or (g2 == pad and g1 in targets):
            mujoco.mj_contactForce(model, data, i, f6)
            out.append((float(f6[0]), float(np.hypot(f6[1], f6[2]))))
    return out


def grip_report(
    model: mujoco.MjModel, data: mujoco.MjData, pads: tuple[int, int], targets: Collection[int], friction: float
) -> GripReport:
    """Friction-cone margin of the current pad contacts on the target."""
    sums = []
    for pad in pads:
        cs = pad_contacts(model, data, pad, targets)
        sums.append((sum(c[0] for c in cs), sum(c[1] for c in cs)))
    ratio = max((t / n if n > 1e-9 else float("inf")) for n, t in sums)
    return GripReport(
        (sums[0][0], sums[1][0]), (sums[0][1], sums[1][1]), friction, ratio, friction - ratio
    )


def max_penetration_mm(model: mujoco.MjModel, data: mujoco.MjData, geoms: Collection[int] | None = None) -> float:
    """Deepest current contact penetration (mm, >= 0), optionally only contacts touching `geoms`."""
    worst = 0.0
    for i in range(data.ncon):
        c = data.contact[i]
        if geoms is not None and int(c.geom1) not in geoms and int(c.geom2) not in geoms:
            continue
        worst = max(worst, -float(c.dist))
    return worst * 1000.0
