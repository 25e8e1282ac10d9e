"""`grasper fleet`: two workcells learning into one KB through one owner, on a local Ray (issue 14).

Nothing learned is lost (every preference a workcell's refinement posted is in the shared
KB's learned file, read back here), and every plan is made with everything the fleet had
learned when it was made (the owner's log of plans and refinements, in the order it ran
them), including what the other workcell learned.  With an address the fleets run on that
Ray (a 2-CPU one started by another process here, as `ray start` would), one after another
from fresh KBs; the figures over several fleets are checked on made-up curves.
"""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from grasper.fleet import run_fleet, run_fleets
from grasper.fleet_figures import ERROR, UNEXPLAINED, curve_summary, fleet_figures, format_fleet
from grasper.kb import KnowledgeBase


@pytest.mark.slow
def test_two_workcells_share_one_kb_and_lose_nothing(tmp_path: Path) -> None:
    kb_dir = tmp_path / "shared"
    kb_dir.mkdir()
    doc = run_fleet(seeds=(1, 2), trials=4, kb_dir=kb_dir, clutter="low")

    records = doc["trials"]
    assert doc["failed_workcells"] == []
    assert sorted((r["workcell"], r["index"]) for r in records) == [(w, i) for w in (1, 2) for i in range(4)]
    assert not any(r["error"] for r in records)
    posted = {f"w{r['workcell']}-t{r['index']}" for r in records if r["preferences_posted"]}
    assert posted, "no workcell learned anything: sharing was not exercised"

    # nothing lost: the learned file on disk holds every posted preference, and only those
    on_disk = KnowledgeBase(kb_dir).preferences()
    assert [str(p) for p in on_disk] == doc["preferences"]
    assert {p.trial for p in on_disk} == posted

    # every plan sees all that was learned before it, by either workcell
    known, shared = 0, False
    learned_by: set[str] = set()
    for e in doc["events"]:
        if e["event"] == "refine":
            known += e["posted"]
            assert e["preferences"] == known
            if e["posted"]:
                learned_by.add(e["trial"].split("-")[0])
        else:
            assert e["preferences"] == known, e
            shared |= bool(learned_by - {e["trial"].split("-")[0]})
    assert shared, "no plan came after the other workcell had learned: pick-up was not exercised"

    # each workcell's hand-eye looks (after its grasps that held) in the shared KB, under its own name
    kb = KnowledgeBase(kb_dir)
    looked = 0
    for w in (1, 2):
        looks = [r["hand_eye"] for r in records if r["workcell"] == w and r["hand_eye"] and r["hand_eye"]["look_mm"]]
        assert len(kb.hand_eye_looks(f"simulated workcell {w}")) == len(looks)
        looked += len(looks)
    assert looked, "no workcell looked again after a grasp: the hand-eye path was not exercised"

    assert doc["alone_workcell"] == 1
    fleet, alone = doc["summary"]["fleet"], doc["summary"]["alone"]
    assert fleet["trials"] == 8 and alone["trials"] == 4
    assert sum(fleet["failures_by_mode"].values()) == sum(bool(r["violation"] or not r["success"]) for r in records)


_CLUSTER = """
import sys, ray
ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
print(ray.get_runtime_context().gcs_address, flush=True)
sys.stdin.read()  # until the test closes our stdin
"""


@pytest.fixture
def ray_cluster() -> Iterator[str]:
    """A 2-CPU Ray owned by another process; its address."""
    proc = subprocess.Popen([sys.executable, "-c", _CLUSTER], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            text=True)
    try:
        address = proc.stdout.readline().strip() if proc.stdout else ""
        assert address, "the Ray of the other process did not start"
        yield address
    finally:
        if proc.stdin:
            proc.stdin.close()
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.mark.slow
def test_fleets_run_on_an_existing_ray_at_an_address(tmp_path: Path, ray_cluster: str) -> None:
    import ray

    kb_dir = tmp_path / "shared"
    kb_dir.mkdir()
    doc = run_fleets(seed=3, workcells=1, trials=2, repeats=2, kb_dir=kb_dir, alone=False, address=ray_cluster)
    assert not ray.is_initialized(), "the driver stays connected to a Ray it did not start"
    first, second = doc["fleets"]
    # that Ray's 2 CPUs, not the 3 (1 workcell + the owner + the cell alone) of a Ray started here
    assert first["ray_cpus"] == second["ray_cpus"] == 2
    assert (first["seeds"], second["seeds"]) == ([3], [4])
    assert all(not f["failed_workcells"] and len(f["trials"]) == 2 for f in doc["fleets"])
    assert first["learned_file"] == str(kb_dir.resolve() / "learned.pl") and second["learned_file"] is None
    assert doc["figures"]["fleets"] == 2 and doc["figures"]["fleet"]["trials"] == 4 and "alone" not in doc["figures"]


def _trials(outcomes: str) -> list[dict]:
    """Made-up records: ``.`` a success, ``f`` a force failure, ``o`` an opening one."""
    mode = {"f": "force(zed) < 30", "o": "|opening - 18.49| =< 4.0"}
    return [{"success": c == ".", "error": "boom" if c == "e" else None,
             "violation": {"expectation": mode[c]} if c in mode else None} for c in outcomes]


def test_fleet_figures_over_three_fleets() -> None:
    runs = [("f" + "." * 19, "f" + "." * 9), ("fo" + "." * 18, "ff" + "." * 8), ("." * 20, "o" + "." * 9)]
    assert curve_summary(_trials(".ex"))["failures_by_mode"] == {ERROR: 1, UNEXPLAINED: 1}
    fleets = [{"seeds": [2 * r + 1, 2 * r + 2], "alone_workcell": 2 * r + 1, "trials_per_workcell": 10,
               "learned_file": None, "preferences": [], "failed_workcells": [],
               "summary": {"fleet": curve_summary(_trials(f)), "alone": curve_summary(_trials(a))}}
              for r, (f, a) in enumerate(runs)]
    fig = fleet_figures(fleets)
    fleet, alone = fig["fleet"], fig["alone"]
    assert (fleet["successes"], fleet["trials"], alone["successes"], alone["trials"]) == (57, 60, 26, 30)
    assert fleet["success_low"] < 57 / 60 < fleet["success_high"]
    assert fleet["trials_to_rolling_90"]["per_run"] == [10, 11, 10] and fleet["trials_to_rolling_90"]["reached"] == 3
    assert alone["trials_to_rolling_90"]["per_run"] == [10, None, 10] and alone["trials_to_rolling_90"]["reached"] == 2
    assert math.isclose(alone["trials_to_rolling_90"]["mean"], 10.0)
    assert alone["failures_by_mode"] == {"force(zed) < #": 3, "|opening - #| =< #": 1}
    force = fleet["failures_per_100_trials"]["force(zed) < #"]
    assert math.isclose(force["mean"], 100 * 2 / 60) and force["low"] < force["mean"] < force["high"]
    diff = fig["success_difference_points"]  # per fleet: 95 - 90, 90 - 80, 100 - 90
    assert math.isclose(diff["mean"], 25 / 3) and diff["n"] == 3 and diff["low"] < 25 / 3 < diff["high"]
    text = format_fleet({"fleets": fleets, "figures": fig})
    assert "over 3 fleets" in text and "(2 of 3 runs reached it)" in text and "fleet - alone, success: +8.3" in text
