"""Nominal geometry of the GRASPER workcell: what the installation sheet says.

Both sides read these numbers: the planner side (kinematics, perception) uses them as
the *nominal* values it believes; the simulator builds its *true* workcell from them
plus seeded per-workcell errors that the planner is never told (``grasper/sim``).

Frames and units
----------------
* Table frame: origin on the table top directly below the shoulder axis, x pointing
  away from the arm base into the workspace, y to the left, z up; millimetres.
* Angles in degrees, counter-clockwise seen from above.
* The gripper *angle* is the direction of the closing axis (the line joining the two
  finger pads) in the table frame.
"""

from __future__ import annotations

__all__ = [
    "LINK1_MM",
    "LINK2_MM",
    "ZED_TOP_TIP_HEIGHT_MM",
    "ZED_TRAVEL_MM",
    "GRIPPER_MAX_OPENING_MM",
    "PAD_WIDTH_MM",
    "PAD_THICKNESS_MM",
    "PAD_LENGTH_MM",
    "WORKSPACE_CENTER_MM",
    "WORKSPACE_HALF_SIZE_MM",
    "PIECE_THICKNESS_MM",
    "SAFE_HEIGHT_MM",
]

LINK1_MM = 253.5  # shoulder -> elbow (rtx-protocol.md section 6)
LINK2_MM = 253.5  # elbow -> wrist axis
ZED_TOP_TIP_HEIGHT_MM = 320.0  # finger-tip height above the table with zed at the top (0 counts)
ZED_TRAVEL_MM = 925.0  # zed range below the top (counts 0 .. -3478 at 3.75 counts/mm)
GRIPPER_MAX_OPENING_MM = 90.0  # inner distance between the pads, fully open
PAD_WIDTH_MM = 20.0  # pad extent along the grasped face (paper: finger parallel width)
PAD_THICKNESS_MM = 8.0  # pad extent along the closing axis (paper: finger perp width)
PAD_LENGTH_MM = 30.0  # pad extent vertically
WORKSPACE_CENTER_MM = (330.0, 0.0)  # centre of the camera's view and of piece placement
WORKSPACE_HALF_SIZE_MM = 120.0  # camera view and placement area: centre +- this, both axes
PIECE_THICKNESS_MM = 6.0  # nominal thickness of the laminar pieces
SAFE_HEIGHT_MM = 40.0  # finger-tip height for moves above the pieces
