"""What ``perceive`` returned on seeded cluttered scenes, recorded once and compared by
``test_perceive_reference``.

The scenes are simulated pictures in high clutter of the training, held-out and complex
pieces (workcell seeds 1 and 2, the first trials of each), and the perception bench's
six-piece pictures and octopus targets (drawn planner side).  Each scene is stored with
a digest of its picture and, for every object, what the planner is handed: its name,
n-gon vertices, Hausdorff error and a digest of its sensed contour; and the scene's
merged / at-edge names, specks and refused objects.  They were recorded from the
pipeline as it was before the per-image speed-up of issue 11 (commit 20c44ec), so the
test holds the faster path to the same n-gons, bit for bit.  Re-record only on purpose:
``python -m tests.perception.perceive_reference`` (it overwrites
``data/perceive_reference.json``).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

DATA = Path(__file__).parent / "data" / "perceive_reference.json"
SIM_SCENES = (("train", 1, 14), ("train", 2, 14), ("heldout", 1, 10), ("complex", 1, 14), ("complex", 2, 8))


def digest(array: npt.NDArray[Any]) -> str:
    """A short digest of an array's dtype, shape and bytes."""
    a = np.ascontiguousarray(array)
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())
    return h.hexdigest()[:24]


def describe(result: Any) -> dict[str, Any]:
    """A PerceptionResult as plain data (floats kept exact: JSON round-trips them)."""
    return {
        "objects": [{"name": o.name, "n": o.n, "vertices": [list(v) for v in o.vertices_mm],
                     "hausdorff_mm": o.hausdorff_mm, "contour": digest(o.contour_mm)} for o in result.objects],
        "merged": list(result.merged),
        "at_edge": list(result.at_edge),
        "specks": result.specks,
        "refused": [{"name": r.name, "reason": r.reason, "contour": digest(r.contour_mm)} for r in result.refused],
    }


def sim_pictures() -> Iterator[tuple[str, npt.NDArray[np.uint8]]]:
    """(label, picture) of the simulated high-clutter scenes."""
    from grasper.sim import Workcell
    from grasper.sim.camera import OverheadCamera

    for pieces, seed, trials in SIM_SCENES:
        world, camera = Workcell(seed, pieces=pieces, clutter="high", trial=0), OverheadCamera(seed)
        for trial in range(trials):
            if trial:
                world.reset(trial)
            image, _ = camera.capture(world.piece_outlines_mm(), frame=trial)
            yield f"{pieces}/high/{seed}/{trial}", image


def bench_pictures() -> Iterator[tuple[str, npt.NDArray[np.uint8]]]:
    """(label, picture) of the perception bench's six-piece scenes and octopus targets."""
    from grasper.perception.bench import bench_image, bench_outlines
    from grasper.planning_bench import octopus_outline
    from grasper.workcell import WORKSPACE_CENTER_MM

    for variant in range(6):
        yield f"bench/6/{variant}", bench_image(bench_outlines(6, variant), variant)
    cx, cy = WORKSPACE_CENTER_MM
    for arms in (1, 3, 5, 8):
        for k in range(2):
            yield f"octopus/{arms}/{k}", bench_image([octopus_outline(cx, cy, arms, 13.0 * k)], k)
    # the other outcomes: two pieces touching, one cut by the image border, a speck
    square = np.array([[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]])
    for k in range(3):
        outlines = bench_outlines(4, k)
        outlines[1] = outlines[0] + [40.0 + 2.0 * k, 5.0]  # overlaps its neighbour
        outlines[3] = outlines[3] + [45.0, -40.0]  # partly out of view
        yield f"outcomes/{k}", bench_image([*outlines, square + [cx - 20.0, cy + 5.0 * k]], 10 + k)


def load() -> dict[str, dict[str, Any]]:
    """label -> {"image": digest, "result": described result}."""
    return json.loads(DATA.read_text())


def record() -> None:
    """Perceive every scene with the current pipeline and write the reference file."""
    from grasper.calibration import CameraCalibration
    from grasper.perception import perceive

    cal = CameraCalibration.nominal()
    out = {}
    for source in (sim_pictures(), bench_pictures()):
        for label, image in source:
            out[label] = {"image": digest(image), "result": describe(perceive(image, cal))}
    DATA.parent.mkdir(exist_ok=True)
    lines = [f"{json.dumps(label)}: {json.dumps(entry, separators=(',', ':'))}" for label, entry in out.items()]
    DATA.write_text("{\n" + ",\n".join(lines) + "\n}\n")
    objects = sum(len(v["result"]["objects"]) for v in out.values())
    print(f"{len(out)} scenes, {objects} objects -> {DATA}")  # noqa: T201 - script output


if __name__ == "__main__":  # pragma: no cover - recording script
    record()
