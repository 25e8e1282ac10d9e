"""Every command and reply round-trips through the table-driven encoder and decoder."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grasper.rtx.protocol import (
    OP_SPECS,
    Code,
    Command,
    Drive,
    Layout,
    Op,
    Reply,
    ReplyKind,
    checksum,
    command_length,
    decode_command,
    decode_reply,
    encode_command,
    encode_reply,
    interpolation_increments,
    manual_word,
    reply_length,
)


@st.composite
def commands(draw: st.DrawFn) -> Command:
    spec = draw(st.sampled_from(OP_SPECS))
    if spec.layout is Layout.MODE:
        return Command(spec.op, draw(st.integers(0, 255)), 0, draw(st.integers(0, 255)))
    index = draw(st.integers(0, spec.slots - 1))
    if spec.layout is Layout.NONE:
        return Command(spec.op, index)
    if spec.layout is Layout.SELECT:
        return Command(spec.op, index, draw(st.integers(0, 255)), draw(st.integers(0, 255)))
    if spec.layout is Layout.SIGNED:
        return Command(spec.op, index, draw(st.integers(-0x8000, 0x7FFF)))
    return Command(spec.op, index, draw(st.integers(0, 0xFFFF)))


@settings(deadline=None)  # a loaded machine may take longer than hypothesis' 200 ms
@given(commands())
def test_command_round_trip(cmd: Command) -> None:
    frame = encode_command(cmd)
    assert len(frame) == command_length(frame[0])
    assert decode_command(frame) == cmd


@settings(deadline=None)
@given(st.binary(min_size=1, max_size=3))
def test_decode_command_never_crashes_and_reencodes(frame: bytes) -> None:
    cmd = decode_command(frame)
    if cmd is not None:
        assert encode_command(cmd) == frame


@st.composite
def replies(draw: st.DrawFn) -> tuple[Reply, bool]:
    kind = draw(st.sampled_from(list(ReplyKind)))
    v16 = draw(st.integers(-0x8000, 0x7FFF))
    if kind is ReplyKind.SIMPLE:
        return Reply(kind, draw(st.integers(0, 15))), False
    if kind is ReplyKind.IDENT:
        return Reply(kind, draw(st.integers(0, 15))), False
    if kind in (ReplyKind.STATUS, ReplyKind.VERSION):
        r = Reply(kind, draw(st.integers(0, 15)), draw(st.integers(0, 255)), draw(st.integers(0, 255)))
        return r, kind is ReplyKind.VERSION
    if kind in (ReplyKind.READ_SELECTED, ReplyKind.WRITE_SELECTED):
        return Reply(kind), False
    if kind in (ReplyKind.IMM_READ, ReplyKind.DEF_READ):
        return Reply(kind, checksum(v16), v16), False
    return Reply(kind, draw(st.integers(0, 15))), False


@settings(deadline=None)
@given(replies())
def test_reply_round_trip(rv: tuple[Reply, bool]) -> None:
    reply, version = rv
    data = encode_reply(reply)
    assert len(data) == reply_length(data[0], version)
    assert decode_reply(data, version) == reply
    assert reply.checksum_ok() or reply.kind in (ReplyKind.IMM_WRITE, ReplyKind.DEF_WRITE)


@pytest.mark.parametrize(
    ("frame", "length"),
    [(b"\x00", 1), (b"\x17", 1), (b"\x18", 3), (b"\x58", 3), (b"\x60", 3), (b"\x68", 1),
     (b"\x70", 3), (b"\x7c", 3), (b"\x80", 3), (b"\xbf", 1), (b"\xc0", 3), (b"\xe5", 3)],
)
def test_frame_lengths_match_section_2_5(frame: bytes, length: int) -> None:
    assert command_length(frame[0]) == length


def test_documented_examples() -> None:
    assert checksum(150) == 0xF  # rtx-protocol.md 2.2 worked example: reply 0xFF
    assert encode_reply(Reply(ReplyKind.DEF_WRITE, checksum(150))) == b"\xff"
    assert encode_command(Command(Op.MANUAL_GO, 0, manual_word({2: Drive.FORWARD}))) == bytes.fromhex("801000")
    assert encode_command(Command(Op.MANUAL_GO, 0, manual_word({4: Drive.REVERSE}))) == bytes.fromhex("800002")
    assert encode_command(Command(Op.NUMERIC_GO, 0x1F)) == b"\xbf"
    # both deferred frame-1 forms decode to the same parameter code
    assert decode_command(bytes([0x70, 10, 0])).value == decode_command(bytes([0x74, 10, 0xCC])).value == 10
    inc = interpolation_increments(decode_command(bytes([0xE7, 0x21, 0xF3])))
    assert inc == (1, 2, 3, -1, 7)
    assert decode_reply(b"\x0f") == Reply(ReplyKind.SIMPLE, Code.IP_RESTART)


def test_invalid_commands_are_refused() -> None:
    with pytest.raises(ValueError, match="invalid READ_POSITION"):
        Command(Op.READ_POSITION, 8)
    with pytest.raises(ValueError, match="invalid WRITE_VALUE"):
        Command(Op.WRITE_VALUE, 0, 0x8000)
