"""kill -9 during learning: the KB always loads and keeps every tuning reported saved.

A learner refines again and again (each refinement rewrites learned.pl), printing the
number of tunings after each save; it is killed with SIGKILL at a seeded random moment,
and the next learner goes on from the same KB.  After every kill the KB loads and holds
at least the tunings the killed learner had reported saved; the next save removes the
temp files of killed writers.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from grasper.kb import KnowledgeBase
from tests.faults.conftest import REPO, learn

KILLS = 12

_LEARNER = """
import math
import sys
from pathlib import Path
from grasper.kb import KnowledgeBase
from tests.faults.conftest import Obj, ellipse

# A neighbour 35 mm from the grasp point: the first stubs there tune the opening (wider from
# the minimum, narrower from the widest).  A narrow triangle: its two long faces, 30 to 54
# deg apart (within the angle error bound of the 60 deg limit), are its only grasp pair, so
# every squeeze-out there tunes the face angle, whatever was learned before.
neighbour = Obj("o2", ((310.0, 35.0), (350.0, 35.0), (350.0, 55.0), (310.0, 55.0)))

def triangle(apex_deg):
    b = 40.0 * math.tan(math.radians(apex_deg / 2))
    return Obj("o1", ((330.0 - b, -20.0), (330.0 + b, -20.0), (330.0, 20.0)))

kb = KnowledgeBase(Path(sys.argv[1]))
print("ready", flush=True)
k = 0
while True:
    k += 1
    # alternate a stub (widen or narrow) and a squeeze-out (faces toward parallel), with
    # varying readings
    if k % 2:
        kb.assert_scene([ellipse(), neighbour], "o1", 10.0)
        plan = kb.plan("o1")
        kb.refine(plan, 2, {"force(zed)": 40.0 + k % 20, "position(zed)": 6.0}, trial_id=f"k{k}")
    else:
        kb.assert_scene([triangle(30 + (7 * k) % 25)], "o1", 10.0)
        plan = kb.plan("o1")
        kb.refine(plan, 3, {"opening": 1.0 + (k % 7) / 10}, trial_id=f"k{k}")
    print("saved", (Path(sys.argv[1]) / "learned.pl").read_text().count("learned_tuning("), flush=True)
"""


def _tunings(folder: Path) -> int:
    path = folder / "learned.pl"
    return path.read_text().count("learned_tuning(") if path.exists() else 0


def test_kill_9_at_random_moments_never_loses_or_corrupts_what_was_learned(tmp_path: Path) -> None:
    rng = random.Random(41)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    reported = 0
    for _ in range(KILLS):
        child = subprocess.Popen([sys.executable, "-c", textwrap.dedent(_LEARNER), str(tmp_path)], env=env,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert child.stdout is not None
        assert child.stdout.readline().strip() == "ready", child.stderr.read() if child.stderr else ""
        first = child.stdout.readline()  # the first refinement warms up (about 0.4 s); then ~15 ms each
        assert first.startswith("saved "), child.stderr.read() if child.stderr else ""
        time.sleep(rng.uniform(0.0, 0.15))
        os.kill(child.pid, signal.SIGKILL)
        out, _ = child.communicate()
        assert child.returncode == -signal.SIGKILL
        saved = [int(line.split()[1]) for line in (first + out).splitlines() if line.startswith("saved ")]
        if saved:
            reported = max(reported, saved[-1])
        kb = KnowledgeBase(tmp_path)  # loads: never a torn or half-written file
        assert kb.set_aside == ()
        assert _tunings(tmp_path) >= reported  # every save reported before the kill is there
    assert reported > KILLS  # the learners really learned between the kills
    learn(KnowledgeBase(tmp_path), trial="after")  # the next save removes the killed writers' temps
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []
