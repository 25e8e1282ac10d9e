"""`grasper fleet`: two workcells learning into one KB through one owner, on a local Ray (issue 14).

Nothing learned is lost (every preference a workcell's refinement posted is in the shared
KB's learned file, read back here), and every plan is made with everything the fleet had
learned when it was made (the owner's log of plans and refinements, in the order it ran
them), including what the other workcell learned.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from grasper.fleet import run_fleet
from grasper.kb import KnowledgeBase

pytestmark = pytest.mark.slow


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

    fleet, alone = doc["summary"]["fleet"], doc["summary"]["alone (workcell 1)"]
    assert fleet["trials"] == 8 and alone["trials"] == 4
    assert sum(fleet["failures_by_mode"].values()) == sum(r["violation"] is not None for r in records)
