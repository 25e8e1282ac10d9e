"""Planning time against the target's vertex count n and the object count (not a test).

Planning is what the trial loop times as ``planning``: perception of a picture (n-gon
fits included, the camera render not) and the explanation (the scene asserted in Prolog,
the plan chosen by the stored generalized plan).  Targets with n from about 10 to 32
are *octopus* silhouettes, a mantle with 1 to 8 narrow arms (about three vertices an
arm); the object count runs over the perception bench's scenes of 1 to 6 pieces.
Wall-clock and thread CPU times are both reported (the CPU time does not count time the
thread waited for a core, so it is the steadier figure on a loaded machine).  Pictures
are drawn on the planner side (:func:`grasper.perception.bench.bench_image`),
so this module never touches the simulator.  Run it in a process of its own: it opens a
throw-away knowledge base.  ``python -m grasper.planning_bench`` prints the figures.
"""

from __future__ import annotations

import json
import logging
import tempfile
import time
from pathlib import Path

import numpy as np
import numpy.typing as npt
import shapely
from shapely import affinity

from grasper.calibration import CameraCalibration
from grasper.errors import PlanningError
from grasper.kb import KnowledgeBase
from grasper.perception import perceive
from grasper.perception.bench import bench_image, bench_outlines
from grasper.workcell import WORKSPACE_CENTER_MM

__all__ = ["octopus_outline", "run_planning_bench"]

logger = logging.getLogger(__name__)

_MANTLE_MM = (13.0, 16.0)  # mm: semi-axes (across, along) of an octopus's mantle
_MANTLE_OFFSET_MM = 10.0  # mm: the mantle's centre above the arms' root
_ARM_MM = 34.0  # mm: length of an arm from the root
_ARM_WIDTH_MM = 4.0  # mm: width of an arm
_ARM_FAN_DEG = 110.0  # deg: the arms fan out over this angle, pointing away from the mantle
_OPENING_MM = 10.0  # mm: the gripper's opening at rest, as the rig leaves it


def octopus_outline(cx: float, cy: float, arms: int, turn_deg: float = 0.0) -> npt.NDArray[np.float64]:
    """An octopus silhouette about 60 mm long: an elliptic mantle (26 mm across) with
    ``arms`` arms 34 mm long and 4 mm wide fanned out below it, turned by ``turn_deg``
    and centred at (cx, cy); (M,2) mm, CCW.  Each arm adds about three vertices to its
    n-gon; the mantle stays graspable across.

    >>> octopus_outline(0.0, 0.0, 2).shape[1]
    2
    """
    if arms < 1:
        raise ValueError(f"arms must be >= 1, got {arms}")
    mantle = affinity.scale(shapely.Point(0.0, 0.0).buffer(1.0, 32), *_MANTLE_MM)
    shape = affinity.translate(mantle, 0.0, _MANTLE_OFFSET_MM)
    for j in range(arms):
        angle = -90.0 + (_ARM_FAN_DEG * (j / (arms - 1) - 0.5) if arms > 1 else 0.0)
        arm = shapely.box(0.0, -_ARM_WIDTH_MM / 2.0, _ARM_MM, _ARM_WIDTH_MM / 2.0)
        shape = shape.union(affinity.rotate(arm, angle, origin=(0.0, 0.0)))
    shape = affinity.rotate(shape, turn_deg, origin=(0.0, 0.0))
    pts = np.asarray(shape.exterior.coords)[:-1]
    return pts + np.array([cx, cy])


def _planned(kb: KnowledgeBase, image: npt.NDArray[np.uint8], cal: CameraCalibration) -> dict[str, float]:
    """Perceive the picture and plan its target as the trial loop does; times in ms."""
    t0, c0 = time.perf_counter(), time.thread_time()
    seen = perceive(image, cal)
    t1, c1 = time.perf_counter(), time.thread_time()
    if seen.outcome != "ok" or seen.target is None:
        raise ValueError(f"bench picture not usable: {seen.outcome}")
    kb.assert_scene(seen.objects, seen.target, _OPENING_MM)
    try:
        kb.plan(seen.target)
        refused = 0.0
    except PlanningError:
        refused = 1.0
    t2, c2 = time.perf_counter(), time.thread_time()
    target = next(o for o in seen.objects if o.name == seen.target)
    return {"perception_ms": 1e3 * (t1 - t0), "explanation_ms": 1e3 * (t2 - t1),
            "planning_ms": 1e3 * (t2 - t0), "perception_cpu_ms": 1e3 * (c1 - c0),
            "explanation_cpu_ms": 1e3 * (c2 - c1), "planning_cpu_ms": 1e3 * (c2 - c0),
            "n": float(target.n), "objects": float(len(seen.objects)), "refused": refused}


def _summary(runs: list[dict[str, float]]) -> dict[str, float]:
    keys = ("perception_ms", "explanation_ms", "planning_ms", "perception_cpu_ms", "explanation_cpu_ms",
            "planning_cpu_ms")
    out = {k: float(np.median([r[k] for r in runs])) for k in keys}
    out["planning_p95_ms"] = float(np.percentile([r["planning_ms"] for r in runs], 95))
    out["n"] = float(np.median([r["n"] for r in runs]))
    out["objects"] = float(np.median([r["objects"] for r in runs]))
    out["refused"] = float(sum(r["refused"] for r in runs))
    out["calls"] = float(len(runs))
    return out


def run_planning_bench(
    arms: tuple[int, ...] = (1, 3, 5, 8),
    objects: tuple[int, ...] = (1, 2, 3, 4, 5, 6),
    scenes: int = 5,
    repeats: int = 3,
) -> dict[str, list[dict[str, float]]]:
    """Median planning ms (perception, explanation, both) against n and the object count.

    Args:
        arms: Arm counts of the lone octopus targets (n is about 7 + 3 per arm).
        objects: Piece counts of the perception bench's scenes.
        scenes: Pictures (turns, layouts and noise seeds) per setting.
        repeats: Timed plannings per picture (each a new scene generation, so nothing
            is cached from the one before).

    Returns:
        ``vs_n`` and ``vs_objects``: one summary per setting (``n``, ``objects``,
        ``perception_ms``, ``explanation_ms``, ``planning_ms`` medians and their
        ``*_cpu_ms`` thread CPU times, ``planning_p95_ms``, ``refused``, ``calls``).
    """
    cal = CameraCalibration.nominal()
    cx, cy = WORKSPACE_CENTER_MM
    with tempfile.TemporaryDirectory() as tmp:
        kb = KnowledgeBase(Path(tmp), fresh=True)
        settings: dict[str, list[list[npt.NDArray[np.uint8]]]] = {
            "vs_n": [[bench_image([octopus_outline(cx, cy, a, 13.0 * k)], k) for k in range(scenes)] for a in arms],
            "vs_objects": [[bench_image(bench_outlines(m, k), k) for k in range(scenes)] for m in objects],
        }
        out: dict[str, list[dict[str, float]]] = {}
        for name, pictures in settings.items():
            out[name] = []
            for images in pictures:
                _planned(kb, images[0], cal)  # warm-up: the first of a kind may store a plan
                runs = [_planned(kb, img, cal) for img in images for _ in range(repeats)]
                out[name].append(_summary(runs))
                logger.info("planning bench %s: %s", name, out[name][-1])
        return out


if __name__ == "__main__":  # pragma: no cover - entry script
    logging.basicConfig(level=logging.INFO)
    print(json.dumps(run_planning_bench(), indent=2))  # noqa: T201 - entry script output
