"""`make bench` evaluates the complex pieces in high clutter with KBs learned on the training
pieces: learned KB vs initial KB and every baseline, paired on the same scenes (issue 16)."""

from __future__ import annotations

import pytest

from grasper.bench import bench_configs
from grasper.compare import BASELINES, LEARNING, TRANSFER_INITIAL, TRANSFER_LEARNED, cells_for


@pytest.mark.parametrize("quick", [False, True])
def test_bench_learns_on_the_training_pieces_and_evaluates_on_the_complex_ones(quick: bool) -> None:
    cfg = bench_configs(quick=quick, seeds=(1, 2, 3))["high clutter"]
    assert cfg.clutter == ("high",) and cfg.pieces == ("train",) and cfg.transfer == "complex"
    assert cfg.baselines == (() if quick else BASELINES)
    cells = cells_for(cfg)
    group = "high clutter, complex pieces"
    for seed in cfg.seeds:
        runs = [(c, r) for c in cells if c.seed == seed for r in c.runs if r.group == group]
        rows = {r.row for _, r in runs}
        assert rows == {TRANSFER_LEARNED, TRANSFER_INITIAL, *cfg.baselines}
        for cell, run in runs:
            assert run.pieces == "complex" and run.clutter == "high" and run.trials == cfg.n_transfer
            if run.row == TRANSFER_LEARNED:  # the KB this cell's learning run left, on train pieces
                first = cell.runs[0]
                assert first.row == LEARNING and first.pieces == "train" and first.kb == "fresh"
                assert run.kb == "own" and not run.learn
            if run.row == TRANSFER_INITIAL:  # the initial KB: the cell's fixed run never learned
                assert not any(r.learn for r in cell.runs)
