"""Test (f): the same seed gives the same trajectory; a different seed gives different noise."""

from __future__ import annotations

import numpy as np

from grasper.sim import Workcell
from grasper.sim.uncertainty import REALISTIC, RepeatabilityNoise, draw_workcell_errors

from .helpers import grasp


def _run(seed: int) -> tuple[Workcell, np.ndarray]:
    wc = Workcell(seed, pieces="train", clutter="low")
    pose = wc.piece_pose(wc.target_name)
    _, watch = grasp(wc, pose.x_mm, pose.y_mm, pose.yaw_deg + 90.0, 85.0, hold_s=0.3)
    return wc, np.array(watch.trajectory)


def test_f_same_seed_same_trajectory_different_seed_different_noise() -> None:
    a, traj_a = _run(11)
    b, traj_b = _run(11)
    assert a.scene == b.scene
    assert np.array_equal(traj_a, traj_b)  # bit-identical
    c, traj_c = _run(12)
    assert c.errors != a.errors
    assert traj_c.shape != traj_a.shape or not np.allclose(traj_c, traj_a)


def test_f_workcell_errors_are_seeded_and_bounded() -> None:
    e1, e2, e3 = draw_workcell_errors(5), draw_workcell_errors(5), draw_workcell_errors(6)
    assert e1 == e2 and e1 != e3
    for j, v in e1.joint_offsets.items():
        assert abs(v) <= 3 * REALISTIC.offset_sigma[j] + 1e-12
    n1, n2 = RepeatabilityNoise(3), RepeatabilityNoise(3)
    assert [n1.draw("shoulder") for _ in range(5)] == [n2.draw("shoulder") for _ in range(5)]


def test_f_repeatability_noise_changes_each_move_not_each_tick() -> None:
    wc = Workcell(21, pieces="train")  # realistic uncertainty
    arm = wc.backend
    start = arm.setpoint("shoulder")
    ends = []
    for _ in range(4):  # the same target reached four times, from alternating sides
        for target in (start + 5.0, start):
            for i in range(1, 26):
                arm.set_setpoint("shoulder", arm.setpoint("shoulder") + (target - arm.setpoint("shoulder")) * i / 25)
                arm.step(0.008)
            for _ in range(40):
                arm.step(0.008)
        ends.append(arm.true_position("shoulder"))
    spread = max(ends) - min(ends)
    assert 0.0 < spread < 6 * REALISTIC.repeat_sigma["shoulder"] + 0.01
    steady = arm.true_position("shoulder")
    for _ in range(20):  # holding still draws nothing new
        arm.step(0.008)
    assert abs(arm.true_position("shoulder") - steady) < 1e-3
