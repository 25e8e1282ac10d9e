"""The RTX serial protocol as data: opcodes, frame layouts, replies, checksums, codes.

Pure functions only (no I/O); rtx-protocol.md sections 1-5.  A command is a
:class:`Command` value; :func:`encode_command` and :func:`decode_command` convert it to and
from its 1- or 3-byte frame using the table :data:`OP_SPECS`.  Replies likewise go through
:func:`encode_reply` / :func:`decode_reply`; :func:`reply_length` gives a reply's total
length from its first byte (the high nibble is the reply type).

Both documented forms of frame 1 of a deferred read/write are representable: the bare
UvA form (``0x60``/``0x70``, third byte 0) and the Shearer/iLab form (``0x60+ctl``, third
byte ``0xCC``); the low bits go into ``Command.index`` and the third byte into ``filler``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum, IntEnum

__all__ = [
    "Op", "Layout", "OpSpec", "OP_SPECS", "Command", "encode_command", "decode_command",
    "command_length", "ReplyKind", "Reply", "encode_reply", "decode_reply", "reply_length",
    "checksum", "Code", "Param", "READ_ONLY_PARAMS", "Status", "Drive", "manual_word",
    "interpolation_increments", "to_signed16", "FRAME_S",
]

FRAME_S = 0.008  # the controller's 8 ms frame (command spacing, servo tick)


class Layout(Enum):
    """How the bytes after the first carry data."""

    NONE = "none"  # 1-byte command
    MODE = "mode"  # [cmd, ctl, filler]
    SELECT = "select"  # [cmd, parameter code, filler]
    SIGNED = "signed"  # [cmd, lo, hi], two's complement
    WORD = "word"  # [cmd, lo, hi], unsigned 16-bit word


class Op(Enum):
    """Command families (rtx-protocol.md section 2.5); members hash by identity (speed)."""

    __hash__ = object.__hash__  # an Enum member is its own singleton: identity is equality

    GO = "GO"
    IDENTIFY = "IDENTIFY"
    INIT = "INIT"
    START_SOAK = "START_SOAK"
    INIT_SOAK = "INIT_SOAK"
    STOP_SOAK = "STOP_SOAK"
    MOTOR_STATUS = "MOTOR_STATUS"
    GENERAL_STATUS = "GENERAL_STATUS"
    MODE_POSITION = "MODE_POSITION"
    MODE_FORCE = "MODE_FORCE"
    MODE_ABSOLUTE = "MODE_ABSOLUTE"
    MODE_RELATIVE = "MODE_RELATIVE"
    USER_IO_INPUT = "USER_IO_INPUT"
    USER_IO_OUTPUT = "USER_IO_OUTPUT"
    IP_RESET = "IP_RESET"
    DEFINE_HOME = "DEFINE_HOME"
    IP_DEFAULT = "IP_DEFAULT"
    DEAD_STOP = "DEAD_STOP"
    RAMP_STOP = "RAMP_STOP"
    FREE_STOP = "FREE_STOP"
    FREE_OFF = "FREE_OFF"
    TOGGLE_OFF = "TOGGLE_OFF"
    TOGGLE_ONCE = "TOGGLE_ONCE"
    TOGGLE_ON = "TOGGLE_ON"
    VERSION = "VERSION"
    READ_ERROR = "READ_ERROR"
    READ_POSITION = "READ_POSITION"
    WRITE_POSITION = "WRITE_POSITION"
    READ_SELECT = "READ_SELECT"
    READ_FETCH = "READ_FETCH"
    WRITE_SELECT = "WRITE_SELECT"
    WRITE_VALUE = "WRITE_VALUE"
    MANUAL_GO = "MANUAL_GO"
    NUMERIC_GO = "NUMERIC_GO"
    INTERPOLATE = "INTERPOLATE"


@dataclass(frozen=True, slots=True)
class OpSpec:
    """One opcode family: first byte = base + index (index < slots)."""

    op: Op
    base: int
    slots: int
    layout: Layout

    @property
    def length(self) -> int:
        return 1 if self.layout is Layout.NONE else 3


def _s(op: Op, base: int, slots: int = 1, layout: Layout = Layout.NONE) -> OpSpec:
    return OpSpec(op, base, slots, layout)


# Indexed families span all 8 low-bit slots so that a bad controller index (5..7) still
# decodes, to be answered with SELECT_OOR; valid controllers are 0..4.
OP_SPECS: tuple[OpSpec, ...] = (
    _s(Op.GO, 0x00), _s(Op.IDENTIFY, 0x01), _s(Op.INIT, 0x08), _s(Op.START_SOAK, 0x09),
    _s(Op.INIT_SOAK, 0x0A), _s(Op.STOP_SOAK, 0x0B), _s(Op.MOTOR_STATUS, 0x10, 7),
    _s(Op.GENERAL_STATUS, 0x17),
    _s(Op.MODE_POSITION, 0x18, 1, Layout.MODE), _s(Op.MODE_FORCE, 0x19, 1, Layout.MODE),
    _s(Op.MODE_ABSOLUTE, 0x1A, 1, Layout.MODE), _s(Op.MODE_RELATIVE, 0x1B, 1, Layout.MODE),
    _s(Op.USER_IO_INPUT, 0x1C, 1, Layout.MODE), _s(Op.USER_IO_OUTPUT, 0x1D, 1, Layout.MODE),
    _s(Op.IP_RESET, 0x20), _s(Op.DEFINE_HOME, 0x21), _s(Op.IP_DEFAULT, 0x22),
    _s(Op.DEAD_STOP, 0x24), _s(Op.RAMP_STOP, 0x25), _s(Op.FREE_STOP, 0x26),
    _s(Op.FREE_OFF, 0x27), _s(Op.TOGGLE_OFF, 0x28), _s(Op.TOGGLE_ONCE, 0x29),
    _s(Op.TOGGLE_ON, 0x2A), _s(Op.VERSION, 0x38),
    _s(Op.READ_ERROR, 0x40, 8), _s(Op.READ_POSITION, 0x48, 8),
    _s(Op.WRITE_POSITION, 0x58, 8, Layout.SIGNED),
    _s(Op.READ_SELECT, 0x60, 8, Layout.SELECT), _s(Op.READ_FETCH, 0x68, 8),
    _s(Op.WRITE_SELECT, 0x70, 8, Layout.SELECT), _s(Op.WRITE_VALUE, 0x78, 8, Layout.SIGNED),
    _s(Op.MANUAL_GO, 0x80, 1, Layout.WORD), _s(Op.NUMERIC_GO, 0xA0, 32),
    _s(Op.INTERPOLATE, 0xC0, 64, Layout.WORD),
)
SPEC: dict[Op, OpSpec] = {s.op: s for s in OP_SPECS}
_BY_BYTE: list[OpSpec | None] = [None] * 256
for _spec in OP_SPECS:
    for _i in range(_spec.slots):
        _BY_BYTE[_spec.base + _i] = _spec


def to_signed16(value: int) -> int:
    """Sign-extend a 16-bit value.

    >>> to_signed16(0xFFFF), to_signed16(0x7FFF)
    (-1, 32767)
    """
    value &= 0xFFFF
    return value - 0x10000 if value & 0x8000 else value


@dataclass(frozen=True, slots=True)
class Command:
    """One host -> IP command.

    ``index`` is the low bits of the first byte (controller, go mask, or the interpolation
    low bits) or, for the mode commands, the controller in byte 1; ``value`` is the 16-bit
    payload (signed for SIGNED layouts) or the parameter code of a select frame; ``filler``
    is the third byte of mode and select frames.
    """

    op: Op
    index: int = 0
    value: int = 0
    filler: int = 0

    def __post_init__(self) -> None:
        spec = SPEC[self.op]
        if spec.layout is Layout.MODE:
            ok_index, ok_value = 0 <= self.index <= 0xFF, self.value == 0
        else:
            ok_index = 0 <= self.index < spec.slots
            ok_value = {
                Layout.NONE: self.value == 0,
                Layout.SELECT: 0 <= self.value <= 0xFF,
                Layout.SIGNED: -0x8000 <= self.value <= 0x7FFF,
                Layout.WORD: 0 <= self.value <= 0xFFFF,
                Layout.MODE: True,
            }[spec.layout]
        ok_filler = 0 <= self.filler <= 0xFF and (
            spec.layout in (Layout.MODE, Layout.SELECT) or self.filler == 0
        )
        if not (ok_index and ok_value and ok_filler):
            raise ValueError(f"invalid {self.op.name} command: {self!r}")

    @property
    def name(self) -> str:
        return self.op.name


def command_length(first_byte: int) -> int:
    """Frame length (1 or 3) for a first byte; unknown opcodes count as 1 byte."""
    spec = _BY_BYTE[first_byte & 0xFF]
    return 1 if spec is None else spec.length


def encode_command(cmd: Command) -> bytes:
    """The frame of `cmd`.

    >>> encode_command(Command(Op.WRITE_VALUE, 4, 150)).hex()
    '7c9600'
    """
    spec = SPEC[cmd.op]
    if spec.layout is Layout.NONE:
        return bytes([spec.base + cmd.index])
    if spec.layout is Layout.MODE:
        return bytes([spec.base, cmd.index, cmd.filler])
    if spec.layout is Layout.SELECT:
        return bytes([spec.base + cmd.index, cmd.value, cmd.filler])
    word = cmd.value & 0xFFFF
    return bytes([spec.base + cmd.index, word & 0xFF, word >> 8])


def decode_command(frame: bytes) -> Command | None:
    """The command in a complete frame, or None for an unknown opcode or a wrong length."""
    if not frame:
        return None
    spec = _BY_BYTE[frame[0]]
    if spec is None or len(frame) != spec.length:
        return None
    index = frame[0] - spec.base
    if spec.layout is Layout.NONE:
        return Command(spec.op, index)
    if spec.layout is Layout.MODE:
        return Command(spec.op, frame[1], 0, frame[2])
    if spec.layout is Layout.SELECT:
        return Command(spec.op, index, frame[1], frame[2])
    word = frame[1] | frame[2] << 8
    value = to_signed16(word) if spec.layout is Layout.SIGNED else word
    return Command(spec.op, index, value)


# -- replies ------------------------------------------------------------------------------


class Code(IntEnum):
    """Simple (1-byte) reply codes."""

    ACK = 0x00
    PROGRESS = 0x01
    STORED = 0x02
    AXIS_BUSY = 0x03
    IP_BUSY = 0x04
    PARAM_OOR = 0x05
    READ_ONLY = 0x06
    READ_ONLY_7 = 0x07
    SELECT_OOR = 0x08
    CMD_OOR = 0x09
    CMD_NOT_SUP = 0x0A
    FRAME_TIMEOUT = 0x0B
    FRAME_OVERRUN = 0x0C
    PARITY = 0x0D
    IP_RESTART_E = 0x0E
    IP_RESTART = 0x0F


class ReplyKind(Enum):
    __hash__ = object.__hash__  # (as Op)

    SIMPLE = "simple"  # 0x0_, 1 byte
    STATUS = "status"  # 0x1_, 3 bytes [echo, status, byte2]
    IDENT = "ident"  # 0x2_, 1 byte
    VERSION = "version"  # 0x2_, 3 bytes [ident, minor, major]
    IMM_READ = "imm_read"  # 0x8_|ck, 3 bytes
    IMM_WRITE = "imm_write"  # 0xA_|ck, 1 byte
    READ_SELECTED = "read_selected"  # exactly 0xC0
    DEF_READ = "def_read"  # 0xD_|ck, 3 bytes
    WRITE_SELECTED = "write_selected"  # exactly 0xE0
    DEF_WRITE = "def_write"  # 0xF_|ck, 1 byte


_KIND_BY_NIBBLE: dict[int, ReplyKind] = {
    0x0: ReplyKind.SIMPLE, 0x1: ReplyKind.STATUS, 0x2: ReplyKind.IDENT,
    0x8: ReplyKind.IMM_READ, 0xA: ReplyKind.IMM_WRITE, 0xC: ReplyKind.READ_SELECTED,
    0xD: ReplyKind.DEF_READ, 0xE: ReplyKind.WRITE_SELECTED, 0xF: ReplyKind.DEF_WRITE,
}
_THREE_BYTES = frozenset({ReplyKind.STATUS, ReplyKind.VERSION, ReplyKind.IMM_READ, ReplyKind.DEF_READ})
_CHECKED = frozenset({ReplyKind.IMM_READ, ReplyKind.IMM_WRITE, ReplyKind.DEF_READ, ReplyKind.DEF_WRITE})


def checksum(value: int) -> int:
    """XOR of the four nibbles of a 16-bit value (low byte first on the wire).

    >>> hex(checksum(150))
    '0xf'
    """
    v = value & 0xFFFF
    return (v ^ v >> 4 ^ v >> 8 ^ v >> 12) & 0xF


@dataclass(frozen=True, slots=True)
class Reply:
    """One IP -> host reply.

    ``code`` is the first byte's low nibble for typed replies (controller for STATUS echo,
    IP number for IDENT/VERSION, the checksum for checked kinds, the code for SIMPLE);
    ``value`` the 16-bit payload (signed for reads; the status byte for STATUS; minor for
    VERSION), ``extra`` the third byte for STATUS/VERSION.
    """

    kind: ReplyKind
    code: int = 0
    value: int = 0
    extra: int = 0

    def checksum_ok(self, sent_value: int | None = None) -> bool:
        """For checked kinds: does the checksum match the data (or the sent data)?"""
        if self.kind not in _CHECKED:
            return True
        return self.code == checksum(self.value if sent_value is None else sent_value)


def reply_length(first_byte: int, version: bool = False) -> int:
    """Total reply length from its first byte (`version`: the command was VERSION)."""
    kind = _KIND_BY_NIBBLE.get(first_byte >> 4)
    if kind is ReplyKind.IDENT:
        return 3 if version else 1
    return 3 if kind in _THREE_BYTES else 1


def encode_reply(reply: Reply) -> bytes:
    """The bytes of `reply`."""
    k = reply.kind
    if k is ReplyKind.SIMPLE:
        return bytes([reply.code & 0x0F])
    if k is ReplyKind.IDENT:
        return bytes([0x20 | reply.code & 0x0F])
    if k is ReplyKind.VERSION:
        return bytes([0x20 | reply.code & 0x0F, reply.value & 0xFF, reply.extra & 0xFF])
    if k is ReplyKind.STATUS:
        return bytes([0x10 | reply.code & 0x0F, reply.value & 0xFF, reply.extra & 0xFF])
    if k is ReplyKind.READ_SELECTED:
        return b"\xc0"
    if k is ReplyKind.WRITE_SELECTED:
        return b"\xe0"
    high = {ReplyKind.IMM_READ: 0x80, ReplyKind.IMM_WRITE: 0xA0,
            ReplyKind.DEF_READ: 0xD0, ReplyKind.DEF_WRITE: 0xF0}[k]
    first = high | reply.code & 0x0F
    if k in _THREE_BYTES:
        word = reply.value & 0xFFFF
        return bytes([first, word & 0xFF, word >> 8])
    return bytes([first])


def decode_reply(data: bytes, version: bool = False) -> Reply | None:
    """Decode a complete reply, or None if its type is unknown or its length is wrong.

    For 1-byte checked replies (IMM_WRITE, DEF_WRITE) ``value`` is 0: the checksum there
    covers the data that was *sent*; use :meth:`Reply.checksum_ok` with it.
    """
    if not data:
        return None
    first = data[0]
    kind = _KIND_BY_NIBBLE.get(first >> 4)
    if kind is None or len(data) != reply_length(first, version):
        return None
    if kind is ReplyKind.IDENT and version:
        return Reply(ReplyKind.VERSION, first & 0x0F, data[1], data[2])
    if kind in (ReplyKind.READ_SELECTED, ReplyKind.WRITE_SELECTED) and first & 0x0F:
        return None
    if kind is ReplyKind.STATUS:
        return Reply(kind, first & 0x0F, data[1], data[2])
    if kind in (ReplyKind.IMM_READ, ReplyKind.DEF_READ):
        return Reply(kind, first & 0x0F, to_signed16(data[1] | data[2] << 8))
    return Reply(kind, first & 0x0F)


# -- parameters, status bits, manual drive ------------------------------------------------


class Param(IntEnum):
    """Parameter codes (section 4)."""

    CP_ERROR = 0
    CURRENT_POSITION = 1
    ERROR_LIMIT = 2
    NEW_POSITION = 3
    SPEED = 4
    KP = 5
    KI = 6
    KD = 7
    DEAD_BAND = 8
    OFFSET = 9
    MAX_FORCE = 10
    CURRENT_FORCE = 11
    ACCELERATION_TIME = 12
    USER_RAM = 13
    USER_IO = 14
    ACTUAL_POSITION = 15


READ_ONLY_PARAMS = frozenset({Param.CP_ERROR, Param.CURRENT_FORCE, Param.ACTUAL_POSITION})


class Status(IntEnum):
    """Status bits: general (0x17) uses the low six, motor (0x10+ctl) the low seven."""

    TASK_IN_PROGRESS = 0x01
    STOPPED = 0x02
    ERROR_LIMIT = 0x04
    RESET = 0x08
    USER_IO_CHANGED = 0x10  # general; motor: RELATIVE mode
    USER_IO_INPUT = 0x20  # general; motor: FORCE mode
    ENGAGED = 0x40  # motor only


MOTOR_RELATIVE = 0x10
MOTOR_FORCE = 0x20


class Drive(IntEnum):
    """Manual-go 2-bit drive codes."""

    STOP = 0b00
    FORWARD = 0b01
    REVERSE = 0b10
    OFF = 0b11


def manual_word(drives: dict[int, Drive]) -> int:
    """The manual-go word for controller -> drive (bits 2*ctl, 2*ctl+1).

    >>> hex(manual_word({2: Drive.FORWARD}))
    '0x10'
    """
    word = 0
    for ctl, drive in drives.items():
        if not 0 <= ctl <= 7:
            raise ValueError(f"controller index out of range: {ctl}")
        word |= int(drive) << (2 * ctl)
    return word


def interpolation_increments(cmd: Command) -> tuple[int, int, int, int, int]:
    """Signed 4-bit increments for controllers 0..4 of an INTERPOLATE command.

    Both opcode forms (0xE0|n UvA, 0xC0|n iLab) put controller 4 in the low nibble of the
    first byte.
    """

    def nib(v: int) -> int:
        v &= 0xF
        return v - 16 if v & 0x8 else v

    w = cmd.value
    return (nib(w), nib(w >> 4), nib(w >> 8), nib(w >> 12), nib(cmd.index))
