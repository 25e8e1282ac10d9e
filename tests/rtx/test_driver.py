"""Driver + emulator over a real pty: homing, Cartesian moves, descent stalls, limits."""

from __future__ import annotations

import math

import pytest

from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm
from grasper.rtx.errors import JointLimitError, ReachError
from grasper.rtx.host.arm import PARK_JOINTS, RtxArm
from grasper.rtx.host.driver import RtxDriver
from grasper.rtx.host.kinematics import forward
from grasper.rtx.protocol import Status
from grasper.workcell import (
    LINK1_MM,
    PIECE_THICKNESS_MM,
    SAFE_HEIGHT_MM,
    WORKSPACE_CENTER_MM,
    WORKSPACE_HALF_SIZE_MM,
    ZED_TOP_TIP_HEIGHT_MM,
)

from .conftest import PIECE_CENTRE_MM

REPEATABILITY_MM = 0.5  # assumed RTX repeatability (tip position)
JOINTS4 = ("zed", "shoulder", "elbow", "yaw")


def _true_pose(b: KinematicArm):  # the stand-in has no offsets: its joints are the truth
    from grasper.rtx.host.kinematics import JointAngles

    return forward(JointAngles(*(b.position(j) for j in JOINTS4)))


def test_homing_sets_the_reference(homed: tuple[RtxEmulator, KinematicArm, RtxArm]) -> None:
    emu, b, arm = homed
    assert abs(b.position("zed") - (-18 / 3.75)) < 0.3  # end position: zed -5 mm
    for j in ("shoulder", "elbow", "yaw"):
        assert abs(b.position(j)) < 0.2, j
    assert abs(b.position("gripper") - 30 / 13.667) < 0.1  # gripper 0 = 30 counts open
    for m in ("zed", "shoulder", "elbow", "yaw", "gripper", "wrist1", "wrist2"):
        st = arm.drv.motor_status(m)
        assert not st & (Status.RESET | Status.ERROR_LIMIT | Status.TASK_IN_PROGRESS), m


@pytest.mark.parametrize(
    ("x", "y", "z", "angle"),
    [(330, 0, 40, 0), (450, 120, 40, 90), (210, -120, 40, -45), (250, 100, 120, 170), (400, -80, 10, 200)],
)
def test_cartesian_moves_reach_their_targets(homed: tuple[RtxEmulator, KinematicArm, RtxArm],
                                             x: float, y: float, z: float, angle: float) -> None:
    emu, b, arm = homed
    arm.move_to(x, y, z, angle)
    for p in (arm.pose(), _true_pose(b)):  # the encoders (nominal FK) and the mechanism
        assert math.hypot(p.x_mm - x, p.y_mm - y) < REPEATABILITY_MM
        assert abs(p.z_mm - z) < REPEATABILITY_MM
        assert abs(((p.angle_deg - angle) + 90) % 180 - 90) < 0.5  # parallel gripper


def test_park_is_out_of_the_camera_view(homed: tuple[RtxEmulator, KinematicArm, RtxArm]) -> None:
    emu, b, arm = homed
    arm.park()
    s, e = math.radians(b.position("shoulder")), math.radians(b.position("shoulder") + b.position("elbow"))
    elbow = (LINK1_MM * math.cos(s), LINK1_MM * math.sin(s))
    wrist = _true_pose(b)
    cx, cy = WORKSPACE_CENTER_MM
    for t in [i / 20 for i in range(21)]:  # points along both links
        for (x0, y0), (x1, y1) in (((0.0, 0.0), elbow), (elbow, (wrist.x_mm, wrist.y_mm))):
            x, y = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
            assert max(abs(x - cx), abs(y - cy)) > WORKSPACE_HALF_SIZE_MM, (x, y)
    assert abs(b.position("zed") - PARK_JOINTS.zed_mm) < 0.3
    assert ZED_TOP_TIP_HEIGHT_MM + PARK_JOINTS.zed_mm > SAFE_HEIGHT_MM  # above the travel height
    assert not math.isnan(e)


def test_descent_onto_a_piece_stalls_by_force_and_status(homed: tuple[RtxEmulator, KinematicArm, RtxArm]) -> None:
    emu, b, arm = homed
    arm.move_to(PIECE_CENTRE_MM[0], PIECE_CENTRE_MM[1], 40.0, 0.0)
    arm.open_to(60.0)
    free = arm.descend(20.0, max_force=60)  # free air: reaches the target, low force
    assert not free.stalled and free.reason == "target"
    assert free.max_force is not None and free.max_force < 10
    assert abs(free.final_height_mm - 20.0) < 1.0
    hit = arm.descend(0.0, max_force=60)  # onto the 6 mm piece
    assert hit.stalled and hit.reason in ("stall:force", "stall:status")
    assert hit.max_force is not None and hit.max_force >= 48  # GRASPER expects < 30 if free
    assert abs(hit.final_height_mm - PIECE_THICKNESS_MM) < 1.0
    assert len(hit.samples) > 5 and all(s.opening_mm == pytest.approx(60.0, abs=0.2) for s in hit.samples)
    assert min(s.height_mm for s in hit.samples) > PIECE_THICKNESS_MM - 1.0
    lifted = arm.lift(40.0)
    assert not lifted.stalled and abs(lifted.final_height_mm - 40.0) < 1.0


def test_close_stalls_on_the_piece_and_holds(homed: tuple[RtxEmulator, KinematicArm, RtxArm]) -> None:
    emu, b, arm = homed
    arm.move_to(200.0 + 130.0, 0.0, 40.0, 0.0)
    arm.open_to(60.0)
    arm.descend(10.0)
    b.grip_width_mm = 30.0  # a 30 mm piece between the pads
    try:
        closed = arm.close(max_force=60)
        assert closed.stalled and abs(closed.final_opening_mm - 30.0) < 0.5
        assert closed.opening_change_mm == pytest.approx(-30.0, abs=0.5)
        assert closed.max_grip_force is not None and closed.max_grip_force >= 55
        lift = arm.lift(60.0)
        held = arm.hold(1.0)
        assert abs(held.opening_change_mm) < 0.1 and held.samples[-1].t_s >= 1.0
        assert abs(lift.final_height_mm - 60.0) < 1.0
    finally:
        b.grip_width_mm = None
    rel = arm.release()
    assert abs(rel.final_opening_mm - 60.0) < 0.5


def test_out_of_range_moves_are_refused_before_any_byte(homed: tuple[RtxEmulator, KinematicArm, RtxArm]) -> None:
    emu, b, arm = homed
    before = emu.stats.bytes_in
    with pytest.raises(JointLimitError, match="shoulder target 3000"):
        arm.drv.move({"shoulder": 3000})
    with pytest.raises(JointLimitError, match="yaw target"):
        arm.drv.move({"elbow": 2000, "yaw": -1000})
    with pytest.raises(ReachError, match="outside the reach"):
        arm.move_to(700.0, 0.0, 40.0, 0.0)
    with pytest.raises(ReachError, match="tip height"):
        arm.move_to(330.0, 0.0, -5.0, 0.0)
    with pytest.raises(ReachError, match="opening"):
        arm.open_to(95.0)
    assert emu.stats.bytes_in == before


def test_toggle_mode_driver(emulator: RtxEmulator, standin: KinematicArm) -> None:
    with RtxDriver.open(emulator.port, spacing_s=0.0, toggle_mode=True) as drv:
        assert [drv.identify(ip) for ip in (1, 0, 0, 1)] == [1, 0, 0, 1]
        drv.both(__import__("grasper.rtx.protocol", fromlist=["Op"]).Op.FREE_OFF)
        drv.move({"zed": -100})
        assert abs(drv.actual("zed") + 100) <= 1
        assert abs(standin.position("zed") - (-150.0 - 100 / 3.75)) < 0.5
    assert emulator.controller.ips[0].toggle and emulator.controller.ips[1].toggle


def test_descent_onto_a_piece_on_the_mujoco_workcell() -> None:
    from shapely.geometry import Polygon

    from grasper.sim import Workcell  # no skip: the workcell exists, a broken one must fail

    wc = Workcell(0)
    cx, cy = WORKSPACE_CENTER_MM
    polys = [Polygon(o) for o in wc.piece_outlines_mm()]
    target = min(polys, key=lambda p: math.hypot(p.centroid.x - cx, p.centroid.y - cy))
    spot = target.representative_point()
    with RtxEmulator(wc.backend) as emu, RtxArm.open(emu.port, spacing_s=0.0, clock="commands") as arm:
        arm.home()
        arm.move_to(spot.x, spot.y, 40.0, 0.0)
        arm.open_to(8.0)  # pads well inside the piece outline: they must stub on its top
        free = arm.descend(20.0, max_force=60)
        assert not free.stalled and free.max_force is not None and free.max_force < 30
        hit = arm.descend(0.0, max_force=60)
        assert hit.stalled and hit.reason in ("stall:force", "stall:status")
        assert hit.max_force is not None and hit.max_force >= 48
        assert abs(hit.final_height_mm - PIECE_THICKNESS_MM) < 2.0
