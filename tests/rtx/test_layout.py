"""The wall between the host and the emulated controller shows in grasper/rtx's layout.

``grasper.rtx.host`` (the host's end of the line) and ``grasper.rtx.emulator`` (the
controller box and the mechanism) never import each other, directly or through other
grasper modules; both may use only what the arm's two ends share: ``grasper.rtx.protocol``,
``grasper.rtx.joints``, ``grasper.rtx.errors`` (and the nominal ``grasper.workcell``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import grasper

ROOT = Path(grasper.__file__).parent
RTX = ROOT / "rtx"
SHARED = {"grasper.rtx", "grasper.rtx.protocol", "grasper.rtx.joints", "grasper.rtx.errors"}


def _name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    return ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)


def _file(name: str) -> Path | None:
    parts = name.split(".")[1:]
    for cand in (ROOT.joinpath(*parts, "__init__.py"), ROOT.joinpath(*parts[:-1], f"{parts[-1]}.py")):
        if parts and cand.is_file():
            return cand
    return None


def _grasper_imports(path: Path) -> set[str]:
    """grasper modules imported anywhere in `path` (lazy imports included), with parents."""
    package = _name(path) if path.name == "__init__.py" else _name(path).rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            found.add(module)
            found |= {f"{module}.{a.name}" for a in node.names if _file(f"{module}.{a.name}")}
    found = {m for m in found if m.startswith("grasper.") and _file(m)}
    return found | {".".join(m.split(".")[:k]) for m in found for k in range(2, m.count(".") + 1)}


def _closure(start: str) -> set[str]:
    seen, todo = {start}, [start]
    while todo:
        path = _file(todo.pop())
        for dep in _grasper_imports(path) if path else ():
            if dep not in seen and not dep.startswith("grasper.sim"):
                seen.add(dep)
                todo.append(dep)
    return seen - {start}


def _side(side: str) -> list[str]:
    return sorted(_name(p) for p in (RTX / side).rglob("*.py"))


@pytest.mark.parametrize(("side", "other"), [("host", "emulator"), ("emulator", "host")])
def test_neither_end_of_the_line_imports_the_other(side: str, other: str) -> None:
    modules = _side(side)
    assert len(modules) >= 6
    bad = {m: sorted(d for d in _closure(m) if d.startswith(f"grasper.rtx.{other}")) for m in modules}
    assert not {m: d for m, d in bad.items() if d}, f"grasper.rtx.{side} imports grasper.rtx.{other}: {bad}"


def test_the_shared_modules_belong_to_neither_end() -> None:
    for module in sorted(SHARED):
        deps = {d for d in _closure(module) if d.startswith("grasper.rtx")}
        assert deps <= SHARED, f"{module} imports {sorted(deps - SHARED)}"
    top = {_name(p) for p in RTX.glob("*.py")}
    assert top == SHARED | {"grasper.rtx.bench", "grasper.rtx.latency"}  # a new one is looked at


def test_the_check_sees_an_import_across_the_wall() -> None:
    assert "grasper.rtx.host.driver" in _closure("grasper.rtx.host.arm")
    assert "grasper.rtx.emulator.controller" in _closure("grasper.rtx.bench")
    assert "grasper.rtx.host.arm" in _closure("grasper.rtx.bench")
