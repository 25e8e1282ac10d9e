"""Assemble the full MuJoCo world: table, RTX arm (true geometry) and placed pieces."""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco

from grasper.sim.arm_model import TIMESTEP_S, arm_tail_xml, arm_xml, defaults_xml
from grasper.sim.pieces import PieceShape, convex_parts
from grasper.sim.uncertainty import TABLE_FRICTION, WorkcellErrors
from grasper.workcell import LINK1_MM, LINK2_MM, WORKSPACE_CENTER_MM

__all__ = ["Placement", "build_world", "piece_body_name"]

logger = logging.getLogger(__name__)

_SPAWN_GAP_M = 0.0002  # pieces start this far above the table and settle
_FOOT_SIMPLIFY_MM = 0.5  # tolerance of the table-support hull


@dataclass(frozen=True, slots=True)
class Placement:
    """A piece on the table: pose of its centroid (table frame, mm / deg) and its friction."""

    piece: PieceShape
    x_mm: float
    y_mm: float
    yaw_deg: float
    friction: float

    def __post_init__(self) -> None:
        if not 0.0 < self.friction <= 2.0:
            raise ValueError(f"`friction` must be in (0, 2], got {self.friction}")


def piece_body_name(index: int) -> str:
    """MuJoCo body name of the `index`-th placed piece (names are the pieces' own)."""
    return f"piece{index}"


def _piece_xml(i: int, pl: Placement) -> tuple[str, str]:
    h = pl.piece.thickness_mm / 2000.0
    assets, geoms = [], []
    for k, part in enumerate(convex_parts(pl.piece)):
        verts = " ".join(
            f"{x / 1000:.6f} {y / 1000:.6f} {z:.6f}" for z in (-h, h) for (x, y) in part
        )
        assets.append(f'    <mesh name="p{i}_m{k}" vertex="{verts}"/>')
        geoms.append(
            f'      <geom name="p{i}_g{k}" class="piece" mesh="p{i}_m{k}" '
            f'friction="{pl.friction:.4f} 0.005 0.0001"/>'
        )
    foot = _foot_outline(pl.piece)
    verts = " ".join(f"{x / 1000:.6f} {y / 1000:.6f} {z:.6f}" for z in (-h, h) for (x, y) in foot)
    assets.append(f'    <mesh name="p{i}_foot" vertex="{verts}"/>')
    geoms.append(f'      <geom name="p{i}_foot" class="foot" mesh="p{i}_foot"/>')
    half = math.radians(pl.yaw_deg) / 2
    body = (
        f'    <body name="{piece_body_name(i)}" pos="{pl.x_mm / 1000:.6f} {pl.y_mm / 1000:.6f} '
        f'{h + _SPAWN_GAP_M:.6f}" quat="{math.cos(half):.9f} 0 0 {math.sin(half):.9f}">\n'
        f'      <freejoint name="{piece_body_name(i)}_free"/>\n' + "\n".join(geoms) + "\n    </body>"
    )
    return "\n".join(assets), body


def _foot_outline(piece: PieceShape) -> list[tuple[float, float]]:
    """The piece's convex hull, simplified: its table-support geometry (mm)."""
    hull = piece.polygon.convex_hull.simplify(_FOOT_SIMPLIFY_MM, preserve_topology=True)
    return [(float(x), float(y)) for x, y in list(hull.exterior.coords)[:-1]]


def world_xml(placements: Sequence[Placement], errors: WorkcellErrors) -> str:
    """The MJCF text of the workcell with `placements` and the true arm geometry."""
    assets, bodies = [], []
    for i, pl in enumerate(placements):
        a, b = _piece_xml(i, pl)
        assets.append(a)
        bodies.append(b)
    cx, cy = (c / 1000 for c in WORKSPACE_CENTER_MM)
    arm = arm_xml(LINK1_MM + errors.link1_error_mm, LINK2_MM + errors.link2_error_mm)
    return f"""<mujoco model="grasper_workcell">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{TIMESTEP_S}" integrator="implicitfast" cone="elliptic" impratio="10"
    noslip_iterations="10">
    <flag sleep="enable"/>
  </option>
{defaults_xml()}
  <asset>
{chr(10).join(assets)}
  </asset>
  <worldbody>
    <light pos="{cx} {cy} 1.5" dir="0 0 -1"/>
    <geom name="table" type="plane" size="0.7 0.7 0.01" pos="{cx} {cy} 0" contype="2"
      conaffinity="0" priority="3" friction="{TABLE_FRICTION} 0.005 0.0001"/>
{arm}
{chr(10).join(bodies)}
  </worldbody>
{arm_tail_xml()}
</mujoco>"""


def build_world(placements: Sequence[Placement], errors: WorkcellErrors) -> mujoco.MjModel:
    """Compile the workcell model."""
    model = mujoco.MjModel.from_xml_string(world_xml(placements, errors))
    logger.debug("compiled workcell: nbody=%d ngeom=%d", model.nbody, model.ngeom)
    return model
