"""No code names a plan parameter (issue 10, requirement 2).

A copy of the domain theory gets one more parameter, `toy_spread` (mm added to the half
opening the collision tests see, in 0..3), declared in its `parameters.pl` and called from
one rule of its `domain.pl`, nothing else.  A learning run on that KB plans it, tunes it,
persists it in `learned.pl`, lists it in the JSON's `params` and draws its quality function
in the rerun recording, with no change to any code.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.viz.readback import recording_rows

REPO = Path(__file__).resolve().parents[2]

TOY = """
parameter(toy_spread, continuous, chosen_toy_spread(_G, T), T).
parameter_unit(toy_spread, mm).
parameter_field(toy_spread, chosen_toy_spread(_, T), toy_spread_mm, T).
parameter_bounds(toy_spread, chosen_toy_spread(_, _), 0, ctx(toy_max)).
context_quantity(toy_spread, chosen_toy_spread(_, _), toy_max, 3.0, []).
"""


def _toy_kb(folder: Path) -> Path:
    domain = (REPO / "kb" / "domain.pl").read_text()
    old = """       object_extents(O, X0, Y0, A, B, Su, Sv, S, Off, Near, Far),
       half(W, H),"""
    assert old in domain, "the rule the toy hooks into changed; update the test"
    domain = domain.replace(old, """       object_extents(O, X0, Y0, A, B, Su, Sv, S, Off, Near, Far),
       half(W, H0), chosen_toy_spread(G, Toy), sum(H0, Toy, H),""")
    (folder / "domain.pl").write_text(domain)
    (folder / "parameters.pl").write_text((REPO / "kb" / "parameters.pl").read_text() + TOY)
    return folder


@pytest.fixture(scope="module")
def toy_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:  # type: ignore[type-arg]
    kb = _toy_kb(tmp_path_factory.mktemp("toy-kb"))
    outputs = tmp_path_factory.mktemp("toy-out")
    out = outputs / "run.json"
    env = dict(os.environ, PYTHONPATH=str(REPO))
    subprocess.run([sys.executable, "-m", "grasper.cli", "trials", "--kb", str(kb), "--fresh", "--trials", "6",
                    "--seed", "3", "--json", str(out), "--rerun", str(outputs / "run.rrd"), "--no-progress"],
                   check=True, cwd=REPO, env=env, timeout=600)
    return kb, json.loads(out.read_text()) | {"rrd": str(outputs / "run.rrd")}


def test_the_toy_parameter_is_planned_and_reported(toy_run) -> None:  # type: ignore[no-untyped-def]
    _, doc = toy_run
    planned = [t for t in doc["trials"] if t["params"]]
    assert planned, "no trial was planned"
    assert all("toy_spread_mm" in t["params"] for t in planned)
    assert planned[0]["params"]["toy_spread_mm"] == 0  # the initial rule: its lower bound


def test_the_toy_parameter_is_tuned_and_persisted(toy_run) -> None:  # type: ignore[no-untyped-def]
    kb, doc = toy_run
    tuned = [tu for t in doc["trials"] for tu in t["tuned"] if tu["parameter"] == "toy_spread"]
    assert tuned and tuned[0]["direction"] == "increase"  # a stub on the piece asks for more spread
    learned = (kb / "learned.pl").read_text()
    assert "learned_preference(toy_spread," in learned
    later = [t["params"]["toy_spread_mm"] for t in doc["trials"] if t["params"]]
    assert max(later) > 0  # the regenerated rule chose more spread


def test_the_toy_parameter_is_drawn(toy_run) -> None:  # type: ignore[no-untyped-def]
    _, doc = toy_run
    rows = recording_rows(Path(doc["rrd"]))
    assert any("toy_spread" in entity for entity in rows), sorted(rows)[:20]
