"""Fuzzed bytes into every reader of outside data: each gives its own clear error or loads.

* learned files: a real learned.pl with seeded byte flips, insertions, deletions and
  truncations; each loads or is a TheoryError naming the file and line, kept aside;
* the host driver: seeded random replies from the "controller"; each command ends in an
  ArmError (timeout, protocol error) or a decoded reply, never another exception or a hang;
* piece files: random bytes as PNG and as JSON; each is a piece or a PieceRejectedError.

``FUZZED_BYTES`` (printed by ``pytest -s``) is what the README reports.
"""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest

import grasper.rtx.host.link as link_module
from grasper.errors import ArmError, TheoryError
from grasper.kb import KnowledgeBase
from grasper.rtx.host.driver import RtxDriver
from grasper.rtx.host.link import LinkConfig, RtxLink
from grasper.rtx.protocol import Op, Param
from grasper.sim import PieceRejectedError, piece_from_json, piece_from_png
from tests.faults.conftest import SQUEEZED, STUB, assert_nothing_lost, learn, wedge

LEARNED_FILES = 150  # mutated learned files
DRIVER_SESSIONS = 300  # driver sessions of random replies
PIECE_FILES = 200  # random PNG and JSON files each
FUZZED_BYTES: dict[str, int] = {}


def _mutate(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    for _ in range(rng.randint(1, 6)):
        what = rng.random()
        k = rng.randrange(len(b)) if b else 0
        if what < 0.4 and b:
            b[k] ^= 1 << rng.randrange(8)
        elif what < 0.6:
            b[k:k] = bytes(rng.choice(b"()[]{}'\".,:-|\\%0aZ_ \n") for _ in range(rng.randint(1, 8)))
        elif what < 0.8 and b:
            del b[k:k + rng.randint(1, 40)]
        else:
            del b[k:]
    return bytes(b)


def test_fuzzed_learned_files_load_or_are_clear_errors(tmp_path: Path) -> None:
    seed_dir = tmp_path / "seed"
    seed_dir.mkdir()
    kb = KnowledgeBase(seed_dir, fresh=True)
    learn(kb, 2, STUB, "t1")
    learn(kb, 3, SQUEEZED, "t2", wedge())
    good = (seed_dir / "learned.pl").read_bytes()
    rng = random.Random(2013)
    loaded = refused = total = 0
    for i in range(LEARNED_FILES):
        folder = tmp_path / f"kb{i}"
        folder.mkdir()
        data = _mutate(good, rng)
        total += len(data)
        (folder / "learned.pl").write_bytes(data)
        try:
            KnowledgeBase(folder)
            loaded += 1
        except TheoryError as err:
            refused += 1
            assert f"{folder / 'learned.pl'}:" in str(err) and "was kept as" in str(err), str(err)[:300]
        assert_nothing_lost({"learned.pl": data}, folder)
    FUZZED_BYTES["learned files"] = total
    assert refused > LEARNED_FILES // 2 and loaded + refused == LEARNED_FILES


class RandomController:
    """A serial port that answers each command with seeded random bytes (or nothing)."""

    def __init__(self, rng: random.Random) -> None:
        self.rng, self.pending, self.sent = rng, b"", 0

    @property
    def in_waiting(self) -> int:
        return len(self.pending)

    def write(self, data: bytes) -> int:
        n = self.rng.choice([0, 1, 1, 2, 3, 3, 4])
        self.pending += bytes(self.rng.randrange(256) for _ in range(n))
        self.sent += n
        return len(data)

    def read(self, size: int = 1) -> bytes:
        data, self.pending = self.pending[:size], self.pending[size:]
        return data

    def close(self) -> None:
        pass


def test_random_replies_never_crash_or_hang_the_driver(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(link_module.time, "sleep", lambda _s: None)  # the fake port needs no waiting
    rng = random.Random(484)
    outcomes: dict[str, int] = {}
    total = 0
    cfg = LinkConfig(spacing_s=0.0, reply_timeout_s=0.001, resync_quiet_s=0.0, resync_drain_max_s=0.0)
    commands = [lambda d: d.link.handshake(), lambda d: d.motor_status("zed"), lambda d: d.position("shoulder"),
                lambda d: d.force("zed"), lambda d: d.send(0, Op.IDENTIFY), lambda d: d.general_status(1),
                lambda d: d.write_param("zed", Param.SPEED, 40)]
    for _ in range(DRIVER_SESSIONS):
        port = RandomController(rng)
        drv = RtxDriver(RtxLink(port, cfg))
        for _ in range(20):
            try:
                rng.choice(commands)(drv)
                outcomes["answered"] = outcomes.get("answered", 0) + 1
            except ArmError as err:  # the only way a command may fail
                outcomes[type(err).__name__] = outcomes.get(type(err).__name__, 0) + 1
        total += port.sent
    FUZZED_BYTES["driver replies"] = total
    assert sum(outcomes.values()) == 20 * DRIVER_SESSIONS and len(outcomes) >= 2, outcomes


def test_random_piece_files_are_pieces_or_rejected_by_name(tmp_path: Path) -> None:
    rng = random.Random(5)
    total = 0
    kinds: dict[str, int] = {}
    for i in range(PIECE_FILES):
        png = tmp_path / f"p{i}.png"
        data = (b"\x89PNG\r\n\x1a\n" if i % 2 else b"") + bytes(rng.randrange(256) for _ in range(rng.randint(0, 600)))
        png.write_bytes(data)
        js = tmp_path / f"j{i}.json"
        doc = _random_json(rng, 4)
        text = json.dumps(doc) if i % 3 else json.dumps(doc)[: rng.randint(0, 40)]
        js.write_text(text)
        total += len(data) + len(text.encode())
        for load, f in ((piece_from_png, png), (piece_from_json, js)):
            try:
                load(f)
                kinds["piece"] = kinds.get("piece", 0) + 1
            except PieceRejectedError as err:
                assert str(err).startswith("piece "), str(err)
                kinds["rejected"] = kinds.get("rejected", 0) + 1
    FUZZED_BYTES["piece files"] = total
    assert sum(kinds.values()) == 2 * PIECE_FILES


def _random_json(rng: random.Random, depth: int) -> object:
    r = rng.random()
    if depth == 0 or r < 0.3:
        return rng.choice([0, -1, 1e300, 2.5, "x", None, True, [0, 0], [1, 2]])
    if r < 0.6:
        return [_random_json(rng, depth - 1) for _ in range(rng.randint(0, 5))]
    keys = ["outline", "name", "vertices", "polygon", "z"]
    return {rng.choice(keys): _random_json(rng, depth - 1) for _ in range(rng.randint(0, 3))}


@pytest.fixture(scope="module", autouse=True)
def _report() -> object:
    yield None
    if FUZZED_BYTES:
        print(f"\nfuzzed bytes: {FUZZED_BYTES} = {sum(FUZZED_BYTES.values())}")
