"""The arm's calibrated errors alone make the naive plan stub and leave a tolerant plan working."""

from __future__ import annotations

from grasper.sim.uncertainty import REALISTIC

from .helpers import CENTRE, cell, grasp, rect

X, Y = CENTRE
SEEDS = range(6)


def test_naive_opening_equal_to_span_stubs_often() -> None:
    stalls = 0
    for seed in SEEDS:
        wc = cell([(rect(), X, Y, 0.0, 0.6)], uncertainty=REALISTIC, seed=seed)
        trace, _ = grasp(wc, X, Y, 90.0, 30.0, stop_after_descent=True)  # opening = true 30 mm span
        stalls += trace.descend_effort > 0.45
    assert stalls >= len(SEEDS) // 2


def test_tolerant_opening_succeeds_in_every_workcell() -> None:
    for seed in SEEDS:
        wc = cell([(rect(), X, Y, 0.0, 0.6)], uncertainty=REALISTIC, seed=seed)
        trace, _ = grasp(wc, X, Y, 90.0, 40.0, hold_s=0.5)
        assert trace.descend_effort < 0.3, seed
        assert wc.score().success, (seed, wc.score().reason)
