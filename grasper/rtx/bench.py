"""RTX benchmark: the two lines' round trips, the traffic of one grasp, reply latency.

``run_rtx_bench()`` starts the deterministic emulator on the kinematic stand-in (a 6 mm
piece under the workspace centre, a 30 mm grip), connects with ``spacing_s=0``, homes,
then measures (1) a burst of status commands over the pty and over the in-process line
and (2) one grasp sequence: move above the piece, open, descend (stalling on the piece),
close (stalling on it), lift, hold 1 s, release, park.  Then (3) the reply latency of
``grasper emulator`` in its own process, idle and under load, beside that of a trivial
server on a pty (the floor; :func:`grasper.rtx.latency.run_latency_bench`).  Wall times depend on the machine; the
command and byte counts do not.
"""

from __future__ import annotations

import time
from typing import Any

from grasper.rtx.emulator.in_process import InProcessLine
from grasper.rtx.emulator.pty_port import RtxEmulator
from grasper.rtx.emulator.standin import KinematicArm
from grasper.rtx.host.arm import RtxArm
from grasper.rtx.latency import FLOOR_VARIANTS, VARIANTS, run_latency_bench
from grasper.rtx.protocol import Op
from grasper.workcell import (
    PIECE_THICKNESS_MM,
    SAFE_HEIGHT_MM,
    WORKSPACE_CENTER_MM,
    ZED_TOP_TIP_HEIGHT_MM,
)

__all__ = ["run_rtx_bench"]

BURST_COMMANDS = 2000
LATENCY_COMMANDS = 1000  # per condition (grasper.rtx.latency): 8 s each at 8 ms spacing


def _traffic(arm: RtxArm) -> tuple[int, int, int]:
    t = arm.drv.traffic
    return t.commands, t.bytes_out, t.bytes_in


def _burst_ms(arm: RtxArm, burst: int) -> float:
    t0 = time.perf_counter()
    for _ in range(burst):
        arm.drv.send(1, Op.GENERAL_STATUS)
    return 1000.0 * (time.perf_counter() - t0) / burst


def run_rtx_bench(burst: int = BURST_COMMANDS, latency_commands: int = LATENCY_COMMANDS) -> dict[str, Any]:
    """Measure the driver + emulator over both lines, and the reply latency; a dict of figures."""
    backend = KinematicArm(floor_zed_mm=PIECE_THICKNESS_MM - ZED_TOP_TIP_HEIGHT_MM)
    out: dict[str, Any] = {}
    with RtxEmulator(backend) as emu, RtxArm.open(emu.port, spacing_s=0.0, clock="commands") as arm:
        t0, c0 = time.perf_counter(), _traffic(arm)
        arm.home()
        c1 = _traffic(arm)
        out["home_commands"] = c1[0] - c0[0]
        out["home_wall_s"] = time.perf_counter() - t0
        out["round_trip_ms"] = _burst_ms(arm, burst)
        out["commands_per_s"] = 1000.0 / out["round_trip_ms"]
        x, y = WORKSPACE_CENTER_MM
        t0, c0 = time.perf_counter(), _traffic(arm)
        arm.move_to(x, y, SAFE_HEIGHT_MM, 0.0)
        arm.open_to(60.0)
        d = arm.descend(0.0, max_force=60)
        arm.lift(SAFE_HEIGHT_MM)
        backend.grip_width_mm = 30.0
        arm.descend(10.0, max_force=60)
        g = arm.close(max_force=60)
        arm.lift(60.0)
        arm.hold(1.0)
        arm.release()
        backend.grip_width_mm = None
        arm.park()
        c1 = _traffic(arm)
        out.update(
            grasp_wall_s=time.perf_counter() - t0,
            grasp_commands=c1[0] - c0[0],
            grasp_bytes_out=c1[1] - c0[1],
            grasp_bytes_in=c1[2] - c0[2],
            grasp_controller_s=(c1[0] - c0[0]) * 0.008,
            descent_stalled=d.stalled,
            close_stalled=g.stalled,
            emulator_frames=emu.stats.frames,
        )
    line = InProcessLine(KinematicArm())
    with RtxArm.open(line, spacing_s=0.0, clock="commands") as arm:
        out["in_process_round_trip_ms"] = _burst_ms(arm, burst)
    if latency_commands:
        out["latency"] = run_latency_bench(latency_commands, variants=VARIANTS + FLOOR_VARIANTS)
    return out


if __name__ == "__main__":  # pragma: no cover
    for k, v in run_rtx_bench().items():
        print(f"{k:20s} {v}")
