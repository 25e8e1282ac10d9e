"""Simulator benchmark: physics steps per second and the wall time of one trial's physics.

``run_sim_bench()`` builds seeded workcells, runs the scripted trial of
``grasper.sim.scripted`` (approach, open, descend, close, lift 30 mm, 1 s hold) through the
ArmBackend in 8 ms ticks, as the emulator does, and reports the best of `repeats` runs
(the machine is shared, so the best run is the least disturbed).  Not a test.
"""

from __future__ import annotations

import time

import mujoco

from grasper.sim.cell import Workcell
from grasper.sim.scripted import grasp_trial

__all__ = ["run_sim_bench"]

_GRASP_STEPS = 2000  # bare mj_step loop length while the pads squeeze a piece


def _trial(seed: int, clutter: str) -> tuple[float, float, int, bool, float]:
    t0 = time.perf_counter()
    wc = Workcell(seed, pieces="train", clutter=clutter)
    build = time.perf_counter() - t0
    pose = wc.piece_pose(wc.target_name)
    setpoints = {j: wc.backend.setpoint(j) for j in ("zed", "shoulder", "elbow", "yaw", "gripper")}
    sim0 = wc.data.time
    t0 = time.perf_counter()
    grasp_trial(wc.backend, setpoints, pose.x_mm, pose.y_mm, pose.yaw_deg + 90.0, 88.0)
    wall = time.perf_counter() - t0
    steps = round((wc.data.time - sim0) / wc.model.opt.timestep)
    return wall, wc.data.time - sim0, steps, wc.score().success, build


def _squeeze_steps_per_s(seed: int) -> float:
    wc = Workcell(seed, pieces="train")
    pose = wc.piece_pose(wc.target_name)
    setpoints = {j: wc.backend.setpoint(j) for j in ("zed", "shoulder", "elbow", "yaw", "gripper")}
    grasp_trial(wc.backend, setpoints, pose.x_mm, pose.y_mm, pose.yaw_deg + 90.0, 88.0, hold_s=0.0)
    m, d = wc.model, wc.data
    t0 = time.perf_counter()
    for _ in range(_GRASP_STEPS):
        mujoco.mj_step(m, d)
    return _GRASP_STEPS / (time.perf_counter() - t0)


def run_sim_bench(seed: int = 0, repeats: int = 3) -> dict[str, float | int | bool]:
    """Benchmark figures (wall times in seconds).

    Returns:
        ``trial_wall_s`` (best wall time of one single-piece trial's physics),
        ``trial_sim_s`` and ``trial_steps`` (its simulated length), ``trial_steps_per_s``,
        ``trial_success``, ``clutter_trial_wall_s`` (same with high clutter),
        ``grasp_steps_per_s`` (bare ``mj_step`` while holding a piece),
        ``workcell_build_s`` (model build + settle).
    """
    runs = [_trial(seed + k, "none") for k in range(repeats)]
    best = min(runs, key=lambda r: r[0] / r[2])
    clutter = min(_trial(seed + k, "high")[0] for k in range(repeats))
    return {
        "trial_wall_s": best[0],
        "trial_sim_s": best[1],
        "trial_steps": best[2],
        "trial_steps_per_s": best[2] / best[0],
        "trial_success": all(r[3] for r in runs),
        "clutter_trial_wall_s": clutter,
        "grasp_steps_per_s": max(_squeeze_steps_per_s(seed + k) for k in range(repeats)),
        "workcell_build_s": min(r[4] for r in runs),
    }
