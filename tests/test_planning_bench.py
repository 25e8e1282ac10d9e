"""The pieces of the issue 11 benches: octopus targets, the Monte-Carlo plateau."""

from __future__ import annotations

import pytest

from grasper.bench_explanation import plateau_samples
from grasper.calibration import CameraCalibration
from grasper.perception import perceive
from grasper.perception.bench import bench_image
from grasper.planning_bench import octopus_outline
from grasper.workcell import WORKSPACE_CENTER_MM


def test_octopus_targets_span_n_from_about_10_to_32() -> None:
    cx, cy = WORKSPACE_CENTER_MM
    ns = []
    for arms in (1, 3, 5, 8):
        seen = perceive(bench_image([octopus_outline(cx, cy, arms)], 0), CameraCalibration.nominal())
        assert seen.outcome == "ok" and len(seen.objects) == 1
        ns.append(seen.objects[0].n)
    assert ns == sorted(ns) and len(set(ns)) == 4 and ns[0] <= 12 and ns[3] >= 30


def test_plateau_is_the_smallest_count_within_one_trial_of_the_best() -> None:
    sweep = [{"samples": float(s), "success_rate": r, "trials": 20.0}
             for s, r in ((2, 0.50), (8, 0.85), (32, 0.90), (128, 0.90))]
    assert plateau_samples(sweep)["samples"] == 8.0  # 0.85 >= 0.90 - 1/20
    sweep[1]["success_rate"] = 0.80
    assert plateau_samples(sweep)["samples"] == 32.0
    with pytest.raises(ValueError, match="empty"):
        plateau_samples([])
