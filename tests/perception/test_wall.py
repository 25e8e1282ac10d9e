"""The planner side never imports the simulator (design.md, "the wall")."""

from __future__ import annotations

import ast
from pathlib import Path

import grasper
from grasper.perception.bench import run_perception_bench

ROOT = Path(grasper.__file__).parent
PLANNER_FILES = sorted((ROOT / "perception").glob("*.py")) + [ROOT / "calibration.py"]


def _imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "import_module":
            names.update(a.value for a in node.args if isinstance(a, ast.Constant))
    return names


def test_perception_and_calibration_do_not_import_the_simulator() -> None:
    assert len(PLANNER_FILES) >= 8
    for path in PLANNER_FILES:
        sim = {n for n in _imports(path) if n == "grasper.sim" or n.startswith("grasper.sim.")}
        assert not sim, f"{path.name} imports {sorted(sim)}"


def test_bench_runs_and_reports_timings() -> None:
    report = run_perception_bench(pieces=(2,), scenes=1, repeats=1)
    assert set(report) == {"2_pieces"}
    assert report["2_pieces"]["calls"] == 1.0 and report["2_pieces"]["median_ms"] > 0.0
