"""``perceive`` gives the n-gons it gave before the per-image speed-up (issue 11), on
seeded high-clutter scenes and the bench's pictures (``perceive_reference.py``)."""

from __future__ import annotations

import pytest

from grasper.calibration import CameraCalibration
from grasper.perception import perceive

from .perceive_reference import bench_pictures, describe, digest, load, sim_pictures

REF = load()
CAL = CameraCalibration.nominal()


def _check(pictures) -> int:  # type: ignore[no-untyped-def]
    checked = 0
    for label, image in pictures:
        ref = REF[label]
        if digest(image) != ref["image"]:  # the renderer changed, not perception
            continue
        assert describe(perceive(image, CAL)) == ref["result"], label
        checked += 1
    return checked


def test_reference_covers_high_clutter_and_every_outcome() -> None:
    assert sum(label.split("/")[1] == "high" for label in REF) >= 50
    results = [entry["result"] for entry in REF.values()]
    assert sum(len(r["objects"]) >= 6 for r in results) >= 10
    assert any(r["merged"] for r in results) and any(r["at_edge"] for r in results)
    assert any(r["specks"] for r in results)


def test_simulated_high_clutter_scenes_give_the_recorded_ngons() -> None:
    checked = _check(sim_pictures())
    if checked == 0:
        pytest.skip("every simulated picture differs from the recorded one: re-record the reference")
    assert checked >= 30


def test_bench_pictures_give_the_recorded_ngons() -> None:
    assert _check(bench_pictures()) == sum(label.split("/")[0] in ("bench", "octopus", "outcomes") for label in REF)
