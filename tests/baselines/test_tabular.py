"""The tabular baseline learns from scored outcomes."""

from __future__ import annotations

from pathlib import Path

import pytest

from grasper.baselines import TabularBaseline

from .scenes import rectangle

SCENE = [rectangle("o1", 330, 0, 40, 20), rectangle("o2", 330, 60, 40, 20)]


def test_moves_away_from_a_cell_after_failures() -> None:
    t = TabularBaseline(seed=0)
    first = t.plan(SCENE, "o1", 10.0)
    t.observe(first, False)
    t.observe(first, False)
    assert t.estimate(first.params["cell"]) == pytest.approx(0.25)
    second = t.plan(SCENE, "o1", 10.0)
    assert second.params["cell"] != first.params["cell"]


def test_keeps_a_cell_that_succeeds(tmp_path: Path) -> None:
    t = TabularBaseline(seed=0)
    first = t.plan(SCENE, "o1", 10.0)
    t.observe(first, True)
    assert all(t.plan(SCENE, "o1", 10.0).params["cell"] == first.params["cell"] for _ in range(5))
    t.save(tmp_path / "table.json")
    u = TabularBaseline(seed=9)
    u.load(tmp_path / "table.json")
    assert u.table == t.table == {first.params["cell"]: (1, 1)}


def test_observe_needs_a_tabular_plan() -> None:
    from grasper.baselines import GuaranteedBaseline

    plan = GuaranteedBaseline().plan(SCENE[:1], "o1", 10.0)
    with pytest.raises(ValueError, match="no tabular cell"):
        TabularBaseline(seed=0).observe(plan, True)
