"""Every arm and material uncertainty of the simulated workcell, in one place.

The planner is told none of these numbers.  Each is drawn from a seeded generator,
either once per workcell (calibration errors that a real installation would carry for
its whole life) or once per move / per piece.  Camera calibration and image noise are
documented next to the camera model, in ``grasper/sim/camera.py`` (``CameraNoise``:
per-workcell offset ~1 mm per axis, rotation ~0.3 deg, scale ~0.3 %, plus blur, pixel
noise and uneven lighting, each with its reasoning); together with the n-gon
approximation made by perception they complete the list of uncertainty sources in
design.md section 3.

Magnitudes and why (1 sigma unless said; every draw is clipped at 3 sigma)
---------------------------------------------------------------------------
Arm repeatability.  UMI quote a repeatability of the order of +-0.5 mm at the gripper for
the RTX.  We read that as the 95 % band of a per-move error, so the tip error per move is
about 0.25 mm (1 sigma) per horizontal axis.  Converted to joint angles at the workspace
centre (radius ~330 mm from the shoulder, 253.5 mm from the elbow):
shoulder 0.25/330 rad = 0.043 deg, elbow 0.25/253.5 rad = 0.056 deg; together they
give ~0.3 mm at the tip.  The zed, yaw and gripper servos get 0.1 mm, 0.1 deg, 0.1 mm:
one or two encoder counts (3.75 counts/mm, 9.74 counts/deg, 13.7-14.7 counts/mm).

Joint offsets (per workcell).  The RTX homes each axis against an end stop and then
defines the origin there (rtx-protocol.md section 8), so a homed arm carries a constant
offset between encoder zero and the nominal zero: the stop's position repeats to a few
counts, and the nominal counts-per-degree figures disagree between sources in their
fourth digit (14.611 vs 14.61, 29.221 vs 29.22).  We take 0.08 deg (2-3 counts) for
shoulder and elbow, which is 0.46 / 0.35 mm at the tip; 0.3 deg for the yaw (its
coupling to the elbow makes its zero the least certain); 0.4 mm for the zed (1.5 counts,
and the hand length itself is quoted as 150/177/189 mm, so the tip height above the
table is an installation measurement); 0.5 mm for the gripper (its scale is disputed:
14.706 vs 13.667 counts/mm, rtx-protocol.md section 9.5).

Link lengths (per workcell).  Sources quote 252, 253, 253.5 and 254 mm for the same link
(rtx-protocol.md section 6).  The nominal value is 253.5; the true lengths differ by
0.5 mm (1 sigma) each, a spread matching that disagreement.

Friction (per piece).  Pad-on-wood friction of a children's puzzle piece depends on the
paint or varnish and on the pad material, which the RTX documentation does not give.
Lacquered wood on hard plastic is about 0.3-0.4, on rubber 0.6-0.9.  Each piece draws its
pad friction uniformly from [0.35, 0.8]: two-finger holding needs the face angle below
2 atan(mu), i.e. 38.6 deg for the slipperiest piece and 77.3 deg for the grippiest.
The table (painted wood or laminate) is 0.4 for every piece.

Why these make the naive plan fail and a tolerant plan succeed.  With an opening exactly
equal to the sensed span, any error along the closing axis larger than about 0.6 mm puts a
pad on the piece's top (physics.md section 1); the arm alone contributes ~0.7 mm (1 sigma)
of systematic plus ~0.3 mm of per-move tip error, before the camera's share, so the naive
plan stubs most of the time.  A plan with a few millimetres of clearance per side clears
all of it (3 sigma is about 2.5 mm).  The numbers above were set from the arm facts, not
tuned to the learner.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from grasper.rtx.emulator.arm_backend import JOINTS

__all__ = [
    "ArmUncertainty",
    "WorkcellErrors",
    "REALISTIC",
    "NONE",
    "FRICTION_RANGE",
    "TABLE_FRICTION",
    "draw_workcell_errors",
    "draw_piece_friction",
    "RepeatabilityNoise",
]

CLIP_SIGMAS = 3.0  # every Gaussian draw is clipped at this many sigmas
FRICTION_RANGE = (0.35, 0.8)  # pad-piece Coulomb friction, uniform per piece
TABLE_FRICTION = 0.4  # piece-table and pad-table friction


@dataclass(frozen=True, slots=True)
class ArmUncertainty:
    """Standard deviations of the arm errors (joint units of arm_backend.py: mm / deg)."""

    offset_sigma: dict[str, float]  # per-workcell encoder offset, per joint
    repeat_sigma: dict[str, float]  # per-move servo end-point error, per joint
    link_sigma_mm: float  # per-workcell error of each link length

    def __post_init__(self) -> None:
        for table in (self.offset_sigma, self.repeat_sigma):
            if set(table) != set(JOINTS):
                raise ValueError(f"`sigma` tables need exactly the joints {JOINTS}, got {sorted(table)}")
            if any(v < 0 for v in table.values()):
                raise ValueError(f"sigmas must be >= 0, got {table}")
        if self.link_sigma_mm < 0:
            raise ValueError(f"`link_sigma_mm` must be >= 0, got {self.link_sigma_mm}")

    def scaled(self, factor: float) -> ArmUncertainty:
        """The same uncertainty with every sigma multiplied by `factor`."""
        return ArmUncertainty(
            {k: v * factor for k, v in self.offset_sigma.items()},
            {k: v * factor for k, v in self.repeat_sigma.items()},
            self.link_sigma_mm * factor,
        )


REALISTIC = ArmUncertainty(
    offset_sigma={"zed": 0.4, "shoulder": 0.08, "elbow": 0.08, "yaw": 0.3, "gripper": 0.5},
    repeat_sigma={"zed": 0.1, "shoulder": 0.043, "elbow": 0.056, "yaw": 0.1, "gripper": 0.1},
    link_sigma_mm=0.5,
)
NONE = REALISTIC.scaled(0.0)  # a perfect arm, for tests that need exact placement


@dataclass(frozen=True, slots=True)
class WorkcellErrors:
    """The true, per-workcell departures from the nominal geometry (never shown to the planner)."""

    joint_offsets: dict[str, float]  # encoder reading minus true joint value (mm / deg)
    link1_error_mm: float  # true minus nominal upper-arm length
    link2_error_mm: float  # true minus nominal lower-arm length

    @staticmethod
    def zero() -> WorkcellErrors:
        return WorkcellErrors({j: 0.0 for j in JOINTS}, 0.0, 0.0)


def _clipped_normal(rng: np.random.Generator, sigma: float) -> float:
    if sigma == 0.0:
        return 0.0
    return float(np.clip(rng.normal(0.0, sigma), -CLIP_SIGMAS * sigma, CLIP_SIGMAS * sigma))


def draw_workcell_errors(seed: int, unc: ArmUncertainty = REALISTIC) -> WorkcellErrors:
    """Draw the calibration errors of the workcell numbered `seed`."""
    rng = np.random.default_rng([seed, 0xA1])
    offsets = {j: _clipped_normal(rng, unc.offset_sigma[j]) for j in JOINTS}
    return WorkcellErrors(
        offsets, _clipped_normal(rng, unc.link_sigma_mm), _clipped_normal(rng, unc.link_sigma_mm)
    )


def draw_piece_friction(seed: int, piece_name: str) -> float:
    """Pad friction of the piece called `piece_name` in the workcell drawn with `seed`.

    The same piece keeps its friction for the workcell's whole life (it is a property of
    its paint), whichever scene it appears in.
    """
    rng = np.random.default_rng([seed, 0xF1, zlib.crc32(piece_name.encode())])
    lo, hi = FRICTION_RANGE
    return float(rng.uniform(lo, hi))


class RepeatabilityNoise:
    """Per-move servo end-point errors: a new draw each time a joint starts a new move."""

    def __init__(self, seed: int, unc: ArmUncertainty = REALISTIC) -> None:
        self._rng = np.random.default_rng([seed, 0x5E])
        self._sigma = dict(unc.repeat_sigma)
        self.enabled = any(v > 0 for v in self._sigma.values())

    def draw(self, joint: str) -> float:
        """A fresh end-point error for `joint` (mm or deg)."""
        return _clipped_normal(self._rng, self._sigma[joint])


def tip_sigma_mm(unc: ArmUncertainty, radius_mm: float = 330.0, link2_mm: float = 253.5) -> float:
    """Rough 1-sigma horizontal tip error per move at `radius_mm` (for documentation)."""
    s = math.radians(unc.repeat_sigma["shoulder"]) * radius_mm
    e = math.radians(unc.repeat_sigma["elbow"]) * link2_mm
    return math.hypot(s, e)
