"""The paired evaluation's bookkeeping (grasper/compare.py) on synthetic runs: rows pool
their seeds, pairs are per seed on the same scenes, and the table says what it holds."""

from __future__ import annotations

import pytest

from grasper.compare import (
    FIXED,
    LEARNING,
    LEARNING_NO_HAND_EYE,
    CompareConfig,
    cells_for,
    format_table,
    paired_rows,
    summarize_rows,
    timing_summary,
)
from grasper.stats import wilson_interval


def _run(seed: int, row: str, outcomes: str, *, pieces: str = "abcdefghij") -> dict:
    trials = [{"index": i, "piece": pieces[i % len(pieces)], "success": c == "1",
               "outcome": "held" if c == "1" else "not held",
               "violation": None if c == "1" else "force(zed) < 30",
               "tuned": [{"parameter": "p", "direction": "increase"}] if (c == "0" and row == LEARNING) else [],
               "unexplained": False, "refused": None, "error": None, "params": {}, "plan_ms": 5.0}
              for i, c in enumerate(outcomes)]
    return {"seed": seed, "row": row, "group": "g", "method": "grasper", "trials": trials,
            "summary": {"preferences_learned": sum(len(t["tuned"]) for t in trials)}}


def test_rows_pool_seeds_and_pairs_are_per_seed() -> None:
    runs = [_run(1, LEARNING, "0111111111"), _run(2, LEARNING, "0011111111"),
            _run(1, FIXED, "0101010101"), _run(2, FIXED, "0000011111")]
    rows = {r["row"]: r for r in summarize_rows(runs)}
    learn = rows[LEARNING]
    assert (learn["trials"], learn["successes"]) == (20, 17)
    assert learn["wilson95"] == list(wilson_interval(17, 20))
    assert learn["max_violations_of_one_expectation_per_run"] == {"force(zed) < #": 2}
    assert learn["tunings"] == [1, 2] and learn["preferences_learned"] == [1, 2]
    assert rows[FIXED]["trials_to_rolling_90"] == [None, None]
    (pair,) = paired_rows(runs)
    assert pair["per_seed_difference"] == pytest.approx([0.4, 0.3])
    assert pair["fewer_violations_per_seed"] == [4, 3]
    text = format_table({"config": {"seeds": [1, 2], "trials": 10, "transfer": None, "transfer_trials": None},
                         "rows": list(rows.values()), "paired": [pair], "failed_cells": []})
    assert "85% [" in text and "learning - fixed: +35.0 points" in text


def test_a_pair_on_different_scenes_is_refused() -> None:
    runs = [_run(1, LEARNING, "1111"), _run(1, FIXED, "1111", pieces="zyxw")]
    with pytest.raises(RuntimeError, match="same scenes"):
        paired_rows(runs)


def test_the_grid_pairs_every_method_on_every_seed() -> None:
    cfg = CompareConfig(seeds=(3, 4), trials=5, transfer="heldout", transfer_trials=2, baselines=("tabular",))
    cells = cells_for(cfg)
    assert len(cells) == 2 * 3
    for seed in (3, 4):
        rows = [run.row for c in cells if c.seed == seed for run in c.runs]
        assert rows.count(LEARNING) == 1 and rows.count("tabular") == 2
    learn = next(c for c in cells if c.runs[0].row == LEARNING)
    assert [r.kb for r in learn.runs] == ["fresh", "own"], "the transfer run uses the KB its learning run left"
    assert [r.learn for r in learn.runs] == [True, False]


def test_the_hand_eye_ablation_is_its_own_row_and_pair() -> None:
    cfg = CompareConfig(seeds=(3, 4), trials=5, transfer=None, hand_eye_ablation=True)
    ablation = [c for c in cells_for(cfg) if c.runs[0].row == LEARNING_NO_HAND_EYE]
    assert [c.seed for c in ablation] == [3, 4]
    assert all(not r.hand_eye and r.learn and r.kb == "fresh" for c in ablation for r in c.runs)
    assert all(r.hand_eye for c in cells_for(cfg) if c.runs[0].row != LEARNING_NO_HAND_EYE for r in c.runs)
    runs = [_run(1, LEARNING, "0111"), _run(1, FIXED, "0101"), _run(1, LEARNING_NO_HAND_EYE, "0011")]
    pairs = {p["comparison"]: p for p in paired_rows(runs)}
    assert pairs["learning - learning without the hand-eye offset"]["per_seed_difference"] == [0.25]
    assert pairs["learning - fixed"]["per_seed_difference"] == [0.25]


def test_bad_configurations_are_refused() -> None:
    for bad in ({"seeds": ()}, {"seeds": (1, 1)}, {"trials": 0}, {"clutter": ("dense",)},
                {"baselines": ("oracle",)}, {"workers": -1}):
        with pytest.raises(ValueError):
            CompareConfig(**bad)  # type: ignore[arg-type]


def test_compare_exits_non_zero_when_a_cell_failed(tmp_path, monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    import grasper.compare as compare
    from grasper.cli import main

    runs = [_run(1, LEARNING, "0111"), _run(1, FIXED, "0101")]
    failed = [{"seed": 2, "rows": [LEARNING], "attempts": 3, "error": "worker process died"}]

    def fake(cfg):  # type: ignore[no-untyped-def]
        return {"config": {"seeds": [1, 2], "trials": 4, "transfer": None, "transfer_trials": None},
                "rows": summarize_rows(runs), "paired": paired_rows(runs), "runs": runs, "failed_cells": failed}

    monkeypatch.setattr(compare, "run_compare", fake)
    code = main(["compare", "--seeds", "1,2", "--trials", "4", "--transfer", "none", "--no-progress",
                 "--json", str(tmp_path / "c.json")])
    out = capsys.readouterr()
    assert code == 1
    assert "FAILED CELL" in out.out and "not in the rows" in out.err


def test_timing_summary_reports_refused_scenes_apart() -> None:
    run = _run(1, LEARNING, "1111")
    for k, t in enumerate(run["trials"]):
        t["timings_ms"] = {"perception": 2.0, "explanation": 3.0 + k, "planning": 5.0 + k}
    run["trials"][3]["refused"] = "No grasp exists for o1 in the current scene"
    table = timing_summary({"runs": [run]}, LEARNING)
    assert table["planning"] == {"median": 7.0, "p95": 8.0, "n": 4}
    assert table["refused_planning"] == {"median": 8.0, "p95": 8.0, "n": 1}
    assert "refused_planning" not in timing_summary({"runs": [_run(1, LEARNING, "11")]}, LEARNING)


def test_every_row_of_a_plot_gets_its_own_colour(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import matplotlib.axes

    from grasper.compare import plot_curves

    colours: list[str] = []
    plot = matplotlib.axes.Axes.plot

    def spy(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        colours.append(kwargs["color"])
        return plot(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "plot", spy)
    rows = [LEARNING, LEARNING_NO_HAND_EYE, FIXED, "a row never seen", "another one"]
    runs = [_run(s, row, "0111011101") for row in rows for s in (1, 2)]
    plot_curves({"runs": runs}, tmp_path / "curves.png")
    assert len(colours) == len(rows) and len(set(colours)) == len(rows)
    assert (tmp_path / "curves.png").exists()
