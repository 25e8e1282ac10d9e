"""The fault catalogue's fixtures: a KB with real learned knowledge, and "nothing lost".

Every case of the catalogue starts from a knowledge-base folder holding what a real
refinement learned (``learned_kb``) and ends with :func:`assert_nothing_lost`: every
learned file that was there is still there byte for byte, under its own name or moved
aside (``learned.pl.corrupt-<time>``, ``learned.pl.bak-<time>``), never deleted.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

from grasper.kb import KnowledgeBase

REPO = Path(__file__).resolve().parents[2]
STUB = {"force(zed)": 60.0, "position(zed)": 6.0}  # a descent stopped on the piece: widen
SQUEEZED = {"opening": 2.0}  # a close that ended far narrower than the faces: faces toward parallel
# (on the wedge: its face angle, 35 deg, is within the angle error bound of the 60 deg limit)


@dataclass(frozen=True)
class Obj:
    name: str
    vertices_mm: tuple[tuple[float, float], ...]


def ellipse(name: str = "o1", cx: float = 330.0, cy: float = 0.0, rx: float = 20.0,
            ry: float = 14.0, n: int = 12) -> Obj:
    pts = tuple((cx + rx * math.cos(2 * math.pi * k / n + math.pi / n),
                 cy + ry * math.sin(2 * math.pi * k / n + math.pi / n)) for k in range(n))
    return Obj(name, pts)


def wedge(name: str = "o1") -> Obj:
    """A trapezoid whose first face pair is 35 deg apart (a slip there is blamed on the face
    angle, within its error bound of the limit); its other sides are parallel."""
    return Obj(name, ((310.0, -15.0), (350.0, -15.0), (350.0, 45.0), (310.0, 17.0)))


def learn(kb: KnowledgeBase, step: int = 2, readings: dict[str, float] | None = None,
          trial: str = "t1", piece: Obj | None = None) -> None:
    """Plan the canonical scene (or ``piece`` alone) and refine one violation (persisted by
    the KB)."""
    kb.assert_scene([ellipse() if piece is None else piece], "o1", 10.0)
    kb.refine(kb.plan("o1"), step, STUB if readings is None else readings, trial_id=trial)


@pytest.fixture()
def learned_kb(tmp_path: Path) -> Path:
    """A KB folder whose learned.pl holds two tunings (opening width, face angle)."""
    folder = tmp_path / "kb"
    folder.mkdir()
    kb = KnowledgeBase(folder, fresh=True)
    learn(kb, 2, STUB, "t1")
    learn(kb, 3, SQUEEZED, "t2", wedge())
    assert len(kb.preferences()) == 2
    return folder


def learned_bytes(folder: Path) -> dict[str, bytes]:
    """Every learned file in a KB folder (learned.pl and what was moved aside), by name."""
    return {p.name: p.read_bytes() for p in folder.iterdir()
            if p.name.startswith("learned.pl") and p.is_file() and not p.is_symlink()}


def assert_nothing_lost(before: dict[str, bytes], folder: Path) -> None:
    """Every learned file of ``before`` is in ``folder`` byte for byte (maybe moved aside)."""
    now = learned_bytes(folder)
    contents = list(now.values())
    for name, data in before.items():
        assert data in contents, f"{name} ({len(data)} bytes) was lost: now {sorted(now)}"


def run_python(code: str, *args: str, timeout: float = 120.0,
               **kwargs: object) -> subprocess.CompletedProcess[str]:
    """Run Python code in a child process with the repository importable."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code), *args], env=env,
                          capture_output=True, text=True, timeout=timeout, **kwargs)
