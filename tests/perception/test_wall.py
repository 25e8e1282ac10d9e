"""The planner side never imports the simulator (design.md, "the wall").

"Nothing in grasper/perception, the planner, the executor or prolog/ may import or query
grasper/sim."  The planner side is listed explicitly below; the tests check that

* no planner-side module imports ``grasper.sim``, directly or through any chain of
  ``grasper.*`` imports (an AST walk that follows every import statement, wherever it
  is, ``importlib.import_module``/``__import__`` with a literal name, and the parent
  packages a submodule import runs);
* the planner side is closed under imports: every ``grasper.*`` module a planner module
  imports is itself listed as planner side (so a new dependency is looked at, not
  silently trusted);
* every Python module Prolog calls (``py_call('grasper.x':...)`` and the other janus
  entry points in ``prolog/*.pl`` and ``kb/*.pl``) is planner side, and no Prolog file
  names ``grasper.sim`` outside its comments;
* every module under ``grasper/`` is classified as planner side or runner/sim side, so a
  new planner module cannot be skipped by not being listed.

The split of ``grasper/rtx`` shows in its layout: ``grasper.rtx.host`` (the host's end of
the serial line, what the executor drives on a real arm) is planner side: ``arm``
(table-frame API) over ``driver`` over ``link`` (framing on the host, spacing, resync),
with ``homing``, ``kinematics`` (nominal IK/FK) and ``trace``; so are the facts both ends
share, ``grasper.rtx.protocol`` (pure codec), ``grasper.rtx.joints`` (motor table, limits,
conversions) and ``grasper.rtx.errors``.  ``grasper.rtx.emulator`` stands in for the
controller box and the mechanism behind the serial line, so the whole package is sim
side (its ``cli.make_backend`` builds the MuJoCo workcell of ``grasper.sim``), and so is
``grasper.rtx.bench`` (runs both ends).

Runner/sim side besides ``grasper.sim``: the trial loop and its rig (``experiment``,
``rig``), the commands, benches and their statistics (``cli``, ``commands``, ``bench``,
``compare``, ``stats``, ``bench_explanation``), the recordings (``grasper.viz``) and the baselines (``grasper.baselines``,
which are *given* the simulator's noise model by design, so they are not planner side).
"""

from __future__ import annotations

import ast
import re
from collections import deque
from pathlib import Path

import grasper
from grasper.perception.bench import run_perception_bench

ROOT = Path(grasper.__file__).parent
REPO = ROOT.parent
SIM = "grasper.sim"

# The planner side: perception (every module of the package, by design), the planner's
# Python half (the janus bridge, its foreign predicates and KB file writes), the
# executor and what it records, shared geometry and errors, and the RTX driver side.
PLANNER_MODULES = frozenset({
    "grasper",                  # package root, run by every grasper import
    "grasper.atomic",           # kb_io.pl: atomic KB writes
    "grasper.calibration",
    "grasper.errors",
    "grasper.executor",
    "grasper.explain",          # `grasper explain`'s report of a picture (the runner takes it)
    "grasper.geometry",         # scene.pl, domain.pl: foreign predicates
    "grasper.geometry_kernels", # geometry's compiled kernels (pad band, face pairs)
    "grasper.hand_eye",         # the camera-to-arm offset learned from put-back looks
    "grasper.kb",
    "grasper.kb_guard",         # kb_io.pl: checks a learned file before it is read
    "grasper.kb_lock",          # kb.py: the KB folder's learner lock
    "grasper.planning_bench",   # planning time vs n and object count (perception + kb)
    "grasper.records",
    "grasper.rig",              # the rig, the rest state, a real arm (the simulated one: grasper.sim.rig)
    "grasper.workcell",
    "grasper.rtx",
    "grasper.rtx.errors",
    "grasper.rtx.joints",
    "grasper.rtx.protocol",
})
PLANNER_PACKAGES = ("grasper.perception", "grasper.rtx.host")   # whole packages, planner side

# Runner/sim side.  Entries need not exist yet (grasper.compare is being written).
RUNNER_MODULES = {
    "grasper.bench",
    "grasper.cli",
    "grasper.cli_types",        # argparse types of the command line
    "grasper.commands",
    "grasper.compare",
    "grasper.experiment",
    "grasper.fleet",            # `grasper fleet`: workcells and the KB's owner on Ray
    "grasper.fleet_figures",    # the fleet against one workcell alone, over several fleets
    "grasper.bench_explanation",  # GRASPER vs Monte-Carlo explanation time, planning drift
    "grasper.paths",            # up-front checks of a run's output paths and KB folder
    "grasper.rtx.bench",
    "grasper.rtx.latency",      # starts `grasper emulator`, a client of it
    "grasper.stats",            # statistics of paired evaluations (bench, compare)
    "grasper.sweep",            # `grasper sweep`: the grid as Ray tasks
}
RUNNER_PACKAGES = (SIM, "grasper.baselines", "grasper.viz", "grasper.rtx.emulator")

PROLOG_SOURCES = sorted((REPO / "prolog").glob("*.pl")) + sorted((REPO / "kb").glob("*.pl"))
# janus entry points whose first argument names a Python module: `py_call(M:F ...)`,
# `py_iter(M:F ...)`, `py_import(M, ...)`, with M quoted or a plain atom.
PY_CALL = re.compile(r"\bpy_(?:call|iter|import)\s*\(\s*(?:'((?:[^'\\]|\\.)*)'|([a-z]\w*))\s*[:,]")
SIM_NAME = re.compile(r"^grasper\.sim(?:\.|$)")


def _in(name: str, packages: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


def _is_sim(name: str) -> bool:
    return _in(name, (SIM,))


def _module_file(name: str) -> Path | None:
    """The source file of a grasper module (None for a name that is not one)."""
    if name == "grasper":
        return ROOT / "__init__.py"
    if not name.startswith("grasper."):
        return None
    parts = name.split(".")[1:]
    package = ROOT.joinpath(*parts, "__init__.py")
    module = ROOT.joinpath(*parts[:-1], parts[-1] + ".py")
    return package if package.is_file() else module if module.is_file() else None


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def _all_modules() -> set[str]:
    return {_module_name(p) for p in ROOT.rglob("*.py") if "__pycache__" not in p.parts}


def _parents(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:k]) for k in range(1, len(parts))]


def _imports(name: str) -> set[str]:
    """Every module `name` imports, anywhere in its source, with the parent packages."""
    path = _module_file(name)
    assert path is not None, name
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    return _imports_in(path.read_text(), package)


def _imports_in(source: str, package: str) -> set[str]:
    found: set[str] = set()
    tree = ast.parse(source)
    docstrings = {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Expr)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.add(module)
            for alias in node.names:  # `from grasper import workcell` imports a submodule
                if _module_file(f"{module}.{alias.name}") is not None:
                    found.add(f"{module}.{alias.name}")
        elif isinstance(node, ast.Call):
            func = node.func
            fname = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if fname in ("import_module", "__import__") and node.args:
                arg = node.args[0]
                if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                    found.add(arg.value)
        elif (isinstance(node, ast.Constant) and isinstance(node.value, str)
              and id(node) not in docstrings and SIM_NAME.match(node.value)):
            found.add(node.value)  # a simulator module named in code, e.g. for a lazy import
    for module in list(found):
        found.update(_parents(module))
    return found


def _closure(start: str) -> dict[str, str | None]:
    """Every grasper module `start` imports, transitively: module -> who imported it.

    The walk does not go on into grasper.sim: the first simulator module reached is
    what is reported."""
    seen: dict[str, str | None] = {start: None}
    todo = deque([start])
    while todo:
        name = todo.popleft()
        if _module_file(name) is None or _is_sim(name):
            continue  # not a module (e.g. a class), or the wall is reached: stop there
        for dep in sorted(_imports(name)):
            if (dep == "grasper" or dep.startswith("grasper.")) and dep not in seen:
                seen[dep] = name
                todo.append(dep)
    return seen


def _chain(seen: dict[str, str | None], name: str) -> str:
    chain = [name]
    while (up := seen[chain[-1]]) is not None:
        chain.append(up)
    return " <- ".join(chain)


def _planner_modules() -> set[str]:
    return set(PLANNER_MODULES) | {m for m in _all_modules() if _in(m, PLANNER_PACKAGES)}


def _prolog_python_modules() -> dict[str, set[str]]:
    """Python module -> the Prolog files that call into it."""
    called: dict[str, set[str]] = {}
    for path in PROLOG_SOURCES:
        for quoted, plain in PY_CALL.findall(_strip_prolog_comments(path.read_text())):
            called.setdefault(quoted or plain, set()).add(f"{path.parent.name}/{path.name}")
    return called


def _strip_prolog_comments(text: str) -> str:
    """`text` without %-comments and /* */ blocks (quoted text and 0'c literals kept)."""
    out: list[str] = []
    i, n, quote = 0, len(text), ""
    while i < n:
        c = text[i]
        if quote:  # inside '...', "..." or `...`
            if c == "\\":
                out.append(text[i : i + 2])
                i += 2
                continue
            if c == quote:
                quote = ""
        elif c == "'" and i > 0 and text[i - 1] == "0" and not text[i - 2 : i - 1].isalnum():
            width = 3 if text[i + 1 : i + 2] == "\\" else 2  # 0'c or 0'\c: a character code
            out.append(text[i : i + width])
            i += width
            continue
        elif c in "'\"`" and not (c == "'" and text[i - 1 : i].isdigit()):  # not radix 16'ff
            quote = c
        elif c == "%":
            while i < n and text[i] != "\n":
                i += 1
            continue
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            i = n if end < 0 else end + 2
            continue
        out.append(c)
        i += 1
    return "".join(out)


def test_the_lists_name_real_modules() -> None:
    planner = _planner_modules()
    missing = sorted(m for m in PLANNER_MODULES if _module_file(m) is None)
    assert not missing, f"listed as planner side but not found: {missing}"
    assert {"grasper.perception", "grasper.perception.pipeline"} <= planner
    assert not planner & RUNNER_MODULES and not any(_in(m, RUNNER_PACKAGES) for m in planner)


def test_every_grasper_module_is_classified() -> None:
    planner = _planner_modules()
    unclassified = sorted(m for m in _all_modules()
                          if m not in planner and m not in RUNNER_MODULES and not _in(m, RUNNER_PACKAGES))
    assert not unclassified, (
        f"{unclassified}: add each to PLANNER_MODULES (the wall then applies) or, if it is "
        "runner/sim side, to RUNNER_MODULES")


def test_planner_side_does_not_import_the_simulator() -> None:
    planner = _planner_modules()
    assert len(planner) >= 28
    violations = []
    for module in sorted(planner):
        seen = _closure(module)
        violations += [_chain(seen, dep) for dep in seen if _is_sim(dep)]
    assert not violations, "planner side imports the simulator:\n" + "\n".join(violations)


def test_planner_side_is_closed_under_imports() -> None:
    planner = _planner_modules()
    outside = []
    for module in sorted(planner):
        seen = _closure(module)
        outside += [_chain(seen, dep) for dep in seen  # (the simulator: the test above)
                    if dep not in planner and not _is_sim(dep) and _module_file(dep) is not None]
    assert not outside, "planner side imports modules not listed as planner side:\n" + "\n".join(outside)


def test_prolog_calls_only_planner_side_python() -> None:
    called = _prolog_python_modules()
    assert {"grasper.geometry", "grasper.atomic"} <= set(called)  # the scan does see the calls
    planner = _planner_modules()
    bad = {m: sorted(files) for m, files in called.items()
           if (m == "grasper" or m.startswith("grasper.")) and m not in planner}
    assert not bad, f"Prolog calls Python modules that are not listed as planner side: {bad}"
    assert not [m for m in called if _is_sim(m)]


def test_prolog_never_names_the_simulator() -> None:
    assert len(PROLOG_SOURCES) >= 10
    for path in PROLOG_SOURCES:
        code = _strip_prolog_comments(path.read_text())
        lines = [line.strip() for line in code.splitlines() if re.search(r"grasper[./]sim\b", line)]
        assert not lines, f"{path.name} names grasper.sim: {lines}"


def test_the_checks_would_see_a_simulator_import() -> None:
    # The walk finds imports wherever they are and however they are written,
    source = (
        '"""Docstring naming grasper.sim."""\n'
        "from ..sim import camera\n"
        "from . import pipeline\n"
        "def f():\n"
        "    import importlib\n"
        "    from grasper.sim.scene import x\n"
        "    return importlib.import_module('grasper.sim.world'), __import__('grasper.viz')\n"
        "NAME = 'grasper.sim.backend'\n"
    )
    assert _imports_in(source, "grasper.perception") >= {
        "grasper.sim", "grasper.sim.camera", "grasper.perception.pipeline", "grasper.sim.scene",
        "grasper.sim.world", "grasper.viz", "grasper.sim.backend", "grasper"}
    assert _imports_in('"""A docstring naming grasper.sim."""\n', "grasper.perception") == set()
    assert _imports_in("from grasper import workcell, __version__\n", "grasper") == {
        "grasper", "grasper.workcell"}
    assert _is_sim("grasper.sim.camera") and not _is_sim("grasper.simple")
    # it sees the simulator behind the runner side, through lazy imports too,
    assert any(_is_sim(m) for m in _closure("grasper.rtx.emulator.cli"))  # make_backend, lazily
    chain = _chain(_closure("grasper.experiment"), SIM)
    assert chain.startswith("grasper.sim") and chain.endswith("<- grasper.experiment"), chain
    # and the Prolog scan reads quoted and plain module names but not comments.
    text = "a :- py_call('grasper.sim':f, _), py_call(grasper:v, _).\n% py_call('x':y)\n"
    assert {q or p for q, p in PY_CALL.findall(_strip_prolog_comments(text))} == {"grasper.sim", "grasper"}
    assert _strip_prolog_comments("p(0'%, \"%\"). % c\n/* grasper.sim */q.") == "p(0'%, \"%\"). \nq."


def test_bench_runs_and_reports_timings() -> None:
    report = run_perception_bench(pieces=(2,), scenes=1, repeats=1)
    assert set(report) == {"2_pieces"}
    assert report["2_pieces"]["calls"] == 1.0 and report["2_pieces"]["median_ms"] > 0.0
