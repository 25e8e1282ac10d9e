"""MuJoCo model of the UMI RTX SCARA arm, generated as an MJCF string.

Derivation (numbers from ``rtx-protocol.md`` section 6, ``grasper/workcell.py`` and
``physics.md``; the world frame is the table frame of workcell.py in metres, table top
at z = 0):

1. **Zed** (``zed``): a vertical slide carrying the whole arm, qpos 0 at the top of travel,
   negative downwards, range -925..0 mm (ZED_TRAVEL_MM).  Its carriage is placed so that
   the finger-tip (pad-bottom) height above the table is ZED_TOP_TIP_HEIGHT_MM + zed.
2. **Shoulder** and **elbow** (``shoulder``, ``elbow``): hinges about vertical axes, the
   shoulder on the table-frame z axis; upper and lower arm 253.5 mm each (plus the
   workcell's true link-length errors).  Ranges +-90 deg and -180..+151 deg.  The shoulder
   angle is measured from the table x axis, the elbow relative to the upper arm.
3. **Yaw** (``yaw``): the hand's hinge about the vertical wrist axis at the end of the
   lower arm, relative to the lower arm.  The RTX yaw motor is coupled to the elbow
   (motor = yaw + elbow/2, motor range +-110 deg); the emulator applies the coupling and its
   count limits, so the physical hinge range here is the union over the elbow range:
   -110 - 151/2 .. 110 + 180/2 = -185.5 .. +200 deg.
4. **Wrist** (pitch/roll on IP0) is held pointing straight down: no joints.
5. **Gripper**: two finger bodies sliding along the hand's x axis (the closing axis), each
   qpos the distance from the centre line to that pad's inner face (0..45 mm), so the
   opening runs 0..90 mm.  One position actuator drives the fixed tendon
   ``opening = q_a + q_b``, so its force is the grip force of each pad; a joint equality
   keeps the two symmetric (physics.md section 0).  The gripper angle in the table frame
   (the closing-axis direction) is shoulder + elbow + yaw.
6. **Pads**: boxes PAD_WIDTH_MM along the face (hand y) x PAD_THICKNESS_MM along the closing
   axis x PAD_LENGTH_MM tall, priority 1.  A palm plate sits on top of the pads.  Only pads
   and palm collide; the links are 200 mm above the tips and have no collision.
7. **Drives**: position actuators with gains tuned for critical-ish damping on the
   reflected inertia (armature) of each axis.  ``forcerange`` = +-fraction x PEAK, where
   the fraction is MAX_FORCE (``ArmBackend.set_force_limit``).  Peaks: zed 40 N (the 20 W
   motor; half of it gives the 20 N cap of physics.md), shoulder 20 N m and elbow 12 N m
   (about 40-60 N at the tip), yaw 1.5 N m, gripper 20 N per pad (half gives 10 N).
8. **Contact/solver**: dt 2 ms, implicitfast, elliptic cone, impratio 10, 10 noslip
   iterations, solref 0.004/1, solimp 0.95/0.99/0.001 (physics.md, essential parameters),
   gravity compensation on every arm body.  Piece friction is set per piece through geom
   priority 2 (pieces) over the pads' 1, so each piece's own drawn friction is the
   pad-piece friction (the role physics.md gives pad priority: one known coefficient per
   pad-piece pair, never MuJoCo's max-mixing); the table (priority 3) gives 0.4 for
   piece-table and pad-table.
9. **Collision bits**: bit 1 = pads, palm, piece parts (pads/palm also carry bit 2's
   affinity, so they hit the table); bit 2 = table <-> each piece's *foot*, a massless
   convex-hull prism that carries the piece on the table.  The convex parts themselves do
   not touch the table: the support polygon of a rigid laminar piece is its convex hull
   anyway, and one hull gives ~4 table contacts instead of ~4 per part (3-5x faster in
   clutter).  Sleeping is enabled, so pieces at rest cost nothing until a pad wakes them.
"""

from __future__ import annotations

import math

from grasper.workcell import (
    LINK1_MM,
    LINK2_MM,
    PAD_LENGTH_MM,
    PAD_THICKNESS_MM,
    PAD_WIDTH_MM,
    ZED_TOP_TIP_HEIGHT_MM,
    ZED_TRAVEL_MM,
)

__all__ = [
    "TIMESTEP_S",
    "PEAK_FORCE",
    "JOINT_RANGE",
    "TOP_SPEED",
    "DEFAULT_FORCE_FRACTION",
    "PARK_POSE",
    "ARM_ACTUATORS",
    "arm_xml",
]

TIMESTEP_S = 0.002  # physics step
ARM_HEIGHT_M = 0.200  # links run this far above the finger tips
PEAK_FORCE: dict[str, float] = {  # actuator peak force: N (zed, gripper per pad), N m (hinges)
    "zed": 40.0,
    "shoulder": 20.0,
    "elbow": 12.0,
    "yaw": 1.5,
    "gripper": 20.0,
}
DEFAULT_FORCE_FRACTION = 0.5  # MAX_FORCE before any set_force_limit call
JOINT_RANGE: dict[str, tuple[float, float]] = {  # physical units of arm_backend.py (mm / deg)
    "zed": (-ZED_TRAVEL_MM, 0.0),
    "shoulder": (-90.0, 90.0),
    "elbow": (-180.0, 151.0),
    "yaw": (-185.5, 200.0),
    "gripper": (0.0, 90.0),
}
TOP_SPEED: dict[str, float] = {  # setpoint slew limit (motor top speed), units per second
    "zed": 200.0,
    "shoulder": 90.0,
    "elbow": 90.0,
    "yaw": 180.0,
    "gripper": 100.0,
}
PARK_POSE: dict[str, float] = {  # out of the camera's view (wrist near y = +490 mm), open
    "zed": 0.0,
    "shoulder": 80.0,
    "elbow": 30.0,
    "yaw": 0.0,
    "gripper": 90.0,
}
# name -> (kp, kv, armature) in SI joint units (N/m, N s/m, kg) or (N m/rad, N m s/rad, kg m^2)
_GAINS: dict[str, tuple[float, float, float]] = {
    "zed": (20000.0, 350.0, 1.0),
    "shoulder": (600.0, 25.0, 0.1),
    "elbow": (400.0, 12.0, 0.05),
    "yaw": (50.0, 1.5, 0.01),
    "gripper": (2000.0, 10.0, 0.02),
}
ARM_ACTUATORS: tuple[str, ...] = ("zed", "shoulder", "elbow", "yaw", "gripper")


def _si_range(joint: str) -> tuple[float, float]:
    lo, hi = JOINT_RANGE[joint]
    if joint in ("zed", "gripper"):
        return lo / 1000.0, hi / 1000.0
    return math.radians(lo), math.radians(hi)


def _rng(joint: str) -> str:
    lo, hi = _si_range(joint)
    return f"{lo:.6f} {hi:.6f}"


def defaults_xml(pad_friction: float = 0.6) -> str:
    """The ``<default>`` block: contact parameters and geom classes."""
    w, t, h = PAD_WIDTH_MM / 2000, PAD_THICKNESS_MM / 2000, PAD_LENGTH_MM / 2000
    return f"""
  <default>
    <geom solref="0.004 1" solimp="0.95 0.99 0.001" contype="0" conaffinity="0"/>
    <default class="link"><geom group="1" rgba="0.6 0.6 0.65 1"/></default>
    <default class="pad"><geom type="box" size="{t:.6f} {w:.6f} {h:.6f}" contype="1"
      conaffinity="3" priority="1" friction="{pad_friction} 0.005 0.0001" mass="0.02"/></default>
    <default class="piece"><geom type="mesh" contype="1" conaffinity="1" priority="2"
      density="700" rgba="0.8 0.6 0.3 1"/></default>
    <default class="foot"><geom type="mesh" contype="0" conaffinity="2" priority="2"
      density="0" group="3"/></default>
  </default>"""


def arm_xml(link1_mm: float = LINK1_MM, link2_mm: float = LINK2_MM) -> str:
    """The arm's worldbody subtree (true link lengths in mm)."""
    l1, l2, ah = link1_mm / 1000, link2_mm / 1000, ARM_HEIGHT_M
    z0 = ZED_TOP_TIP_HEIGHT_MM / 1000 + ah
    t = PAD_THICKNESS_MM / 2000
    h = PAD_LENGTH_MM / 2000
    g = _GAINS
    return f"""
    <geom name="column" class="link" type="cylinder" size="0.06 {z0 / 2:.4f}" pos="-0.08 0 {z0 / 2:.4f}"/>
    <body name="carriage" pos="0 0 {z0:.6f}" gravcomp="1">
      <joint name="zed" type="slide" axis="0 0 1" range="{_rng("zed")}" armature="{g["zed"][2]}" damping="5"/>
      <geom class="link" type="box" size="0.05 0.05 0.03" pos="-0.04 0 0" mass="1.0"/>
      <body name="upper_arm" gravcomp="1">
        <joint name="shoulder" type="hinge" axis="0 0 1" range="{_rng("shoulder")}" armature="{g["shoulder"][2]}" damping="1"/>
        <geom class="link" type="capsule" fromto="0 0 0 {l1:.6f} 0 0" size="0.03" mass="0.6"/>
        <body name="lower_arm" pos="{l1:.6f} 0 0" gravcomp="1">
          <joint name="elbow" type="hinge" axis="0 0 1" range="{_rng("elbow")}" armature="{g["elbow"][2]}" damping="0.5"/>
          <geom class="link" type="capsule" fromto="0 0 -0.03 {l2:.6f} 0 -0.03" size="0.025" mass="0.5"/>
          <body name="hand" pos="{l2:.6f} 0 {-ah:.6f}" gravcomp="1">
            <joint name="yaw" type="hinge" axis="0 0 1" range="{_rng("yaw")}" armature="{g["yaw"][2]}" damping="0.05"/>
            <geom class="link" type="cylinder" fromto="0 0 0.040 0 0 {ah - 0.03:.4f}" size="0.015" mass="0.2"/>
            <geom name="palm" type="box" size="0.058 0.012 0.005" pos="0 0 {2 * h + 0.005:.4f}"
              contype="1" conaffinity="3" mass="0.2" rgba="0.3 0.3 0.3 1"/>
            <body name="finger_a" gravcomp="1">
              <joint name="finger_a" type="slide" axis="1 0 0" range="0 0.045" armature="{g["gripper"][2]}" damping="2"/>
              <geom name="pad_a" class="pad" pos="{t:.6f} 0 {h:.6f}"/>
            </body>
            <body name="finger_b" gravcomp="1">
              <joint name="finger_b" type="slide" axis="-1 0 0" range="0 0.045" armature="{g["gripper"][2]}" damping="2"/>
              <geom name="pad_b" class="pad" pos="{-t:.6f} 0 {h:.6f}"/>
            </body>
          </body>
        </body>
      </body>
    </body>"""


def arm_tail_xml() -> str:
    """Tendon, equality, contact exclusions and actuators (after the worldbody)."""
    acts = []
    for name in ARM_ACTUATORS:
        kp, kv, _ = _GAINS[name]
        f = PEAK_FORCE[name] * DEFAULT_FORCE_FRACTION
        target = 'tendon="opening"' if name == "gripper" else f'joint="{name}"'
        acts.append(
            f'    <position name="{name}" {target} kp="{kp}" kv="{kv}" '
            f'ctrlrange="{_rng(name)}" forcerange="{-f} {f}"/>'
        )
    return f"""
  <tendon><fixed name="opening"><joint joint="finger_a" coef="1"/><joint joint="finger_b" coef="1"/></fixed></tendon>
  <equality><joint name="mimic" joint1="finger_b" joint2="finger_a" polycoef="0 1 0 0 0" solref="0.004 1"/></equality>
  <contact>
    <exclude body1="hand" body2="finger_a"/><exclude body1="hand" body2="finger_b"/>
    <exclude body1="finger_a" body2="finger_b"/>
  </contact>
  <actuator>
{chr(10).join(acts)}
  </actuator>"""
