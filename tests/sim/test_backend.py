"""MujocoArm honours the ArmBackend contract of grasper/rtx/emulator/arm_backend.py."""

from __future__ import annotations

import pytest

from grasper.rtx.emulator.arm_backend import JOINTS, ArmBackend
from grasper.sim import Workcell
from grasper.sim.arm_model import PARK_POSE, PEAK_FORCE
from grasper.sim.uncertainty import NONE

from .helpers import CENTRE, cell, grasp, rect


def test_is_an_arm_backend_with_offset_encoder_readings() -> None:
    wc = Workcell(8, pieces="train")
    arm = wc.backend
    assert isinstance(arm, ArmBackend)
    for j in JOINTS:
        assert arm.position(j) - arm.true_position(j) == pytest.approx(wc.errors.joint_offsets[j], abs=1e-9)
        assert arm.true_position(j) == pytest.approx(PARK_POSE[j], abs=0.05)
        assert 0.0 <= arm.effort(j) <= 1.0
    assert any(abs(v) > 0 for v in wc.errors.joint_offsets.values())


def test_setpoint_is_ramped_over_one_step_and_time_advances() -> None:
    wc = Workcell(0, pieces="train", uncertainty=NONE)
    arm = wc.backend
    t0 = arm.time()
    arm.set_setpoint("zed", -10.0)
    arm.step(0.1)  # 10 mm in 0.1 s: ramped, within the 200 mm/s top speed
    assert arm.time() - t0 == pytest.approx(0.1)
    for _ in range(40):
        arm.step(0.008)
    assert arm.position("zed") == pytest.approx(-10.0, abs=0.05)


def test_top_speed_limits_a_setpoint_jump() -> None:
    wc = Workcell(0, pieces="train", uncertainty=NONE)
    arm = wc.backend
    arm.set_setpoint("gripper", 0.0)
    arm.step(0.1)  # at most 100 mm/s * 0.1 s = 10 mm of the 90 mm closing
    assert arm.position("gripper") > 75.0


def test_force_limit_scales_the_stall_effort() -> None:
    x, y = CENTRE
    wc = cell([(rect(), x, y, 0.0, 0.5)])
    wc.backend.set_force_limit("zed", 0.25)  # 10 N
    trace, _ = grasp(wc, x, y, 90.0, 20.0, stop_after_descent=True)  # both pads land on the top
    assert trace.descend_effort == pytest.approx(0.25, abs=0.01)
    assert wc.backend.effort("zed") * PEAK_FORCE["zed"] == pytest.approx(10.0, abs=0.5)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda a: a.set_setpoint("wrist", 0.0), "`joint`"),
        (lambda a: a.set_force_limit("zed", 0.0), "`fraction`"),
        (lambda a: a.set_force_limit("zed", 1.5), "`fraction`"),
        (lambda a: a.step(-1.0), "`seconds`"),
    ],
)
def test_misuse_raises_value_error(call, match: str) -> None:  # type: ignore[no-untyped-def]
    arm = Workcell(0, pieces="train", uncertainty=NONE).backend
    with pytest.raises(ValueError, match=match):
        call(arm)


def test_park_drives_the_arm_out_of_view() -> None:
    x, y = CENTRE
    wc = cell([(rect(), x, y, 0.0, 0.5)])
    grasp(wc, x, y, 90.0, 50.0, hold_s=0.1)
    wc.park()
    tip = wc.tip_position_mm()
    assert abs(tip[1]) > 300.0 and tip[2] > 300.0
