"""The simulated workcell: MuJoCo RTX arm, laminar puzzle pieces, scenes, uncertainty.

Sim side only: nothing on the planner side imports this package (design.md, "the wall").
The camera model lives in ``grasper.sim.camera``.
"""

from __future__ import annotations

from grasper.sim.backend import MujocoArm
from grasper.sim.cell import GripReport, Outcome, PiecePose, Workcell
from grasper.sim.errors import PieceRejectedError, SimError
from grasper.sim.importers import load_piece_dir, load_pieces, piece_from_json, piece_from_png
from grasper.sim.pieces import PieceShape, make_piece
from grasper.sim.scene import CLUTTER, Scene, make_scene
from grasper.sim.shapes import generate_piece, heldout_set, piece_set, training_set
from grasper.sim.world import Placement

__all__ = [
    "CLUTTER",
    "GripReport",
    "MujocoArm",
    "Outcome",
    "PiecePose",
    "PieceRejectedError",
    "PieceShape",
    "Placement",
    "Scene",
    "SimError",
    "Workcell",
    "generate_piece",
    "heldout_set",
    "load_piece_dir",
    "load_pieces",
    "make_piece",
    "make_scene",
    "piece_from_json",
    "piece_from_png",
    "piece_set",
    "training_set",
]
