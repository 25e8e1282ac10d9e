"""The serial link to the two IPs: framing, 8 ms spacing, IP selection, resync.

:class:`RtxLink` owns a pyserial port (9600 8N1, optional RTS/CTS) and sends one command
at a time to a chosen IP, with the checks of rtx-protocol.md sections 1-3:

* command spacing: a command starts at least ``spacing_s`` after the previous one;
* the reply length comes from its first byte; checksums and reply types are verified;
* IP selection through TOGGLE_ONCE (non-toggle mode, Shearer/Wilson) or, in toggle mode
  (UvA), by parity tracking with a dummy IDENTIFY when the next command would reach the
  wrong IP;
* an IP in the restarted state (0x0E/0x0F) is sent GO and the command is repeated;
* on a timeout or a bad reply: a bounded resync (wait, drain the input, redo the
  identification handshake) and a retry; after ``max_resyncs`` the arm is sent DEAD_STOP
  on both IPs and :class:`SerialTimeoutError` / :class:`ProtocolError` is raised.

Every command and reply is logged at debug level.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal, Protocol

from grasper.rtx.errors import ArmError, LineLostError, ProtocolError, SerialTimeoutError
from grasper.rtx.protocol import (
    FRAME_S,
    Code,
    Command,
    Op,
    Reply,
    ReplyKind,
    decode_reply,
    encode_command,
    reply_length,
)

__all__ = ["LinkConfig", "Traffic", "RtxLink", "AxisBusyError", "SerialPort", "open_serial"]

logger = logging.getLogger(__name__)

RESTART_CODES = frozenset({Code.IP_RESTART, Code.IP_RESTART_E})
_ACK_OPS = frozenset({
    Op.INIT, Op.START_SOAK, Op.INIT_SOAK, Op.STOP_SOAK, Op.MODE_POSITION, Op.MODE_FORCE,
    Op.MODE_ABSOLUTE, Op.MODE_RELATIVE, Op.USER_IO_INPUT, Op.USER_IO_OUTPUT, Op.DEFINE_HOME,
    Op.IP_DEFAULT, Op.DEAD_STOP, Op.RAMP_STOP, Op.FREE_STOP, Op.FREE_OFF, Op.TOGGLE_OFF,
    Op.TOGGLE_ONCE, Op.TOGGLE_ON, Op.MANUAL_GO, Op.NUMERIC_GO, Op.INTERPOLATE,
})
STOP_OPS = {"dead": Op.DEAD_STOP, "ramp": Op.RAMP_STOP, "free": Op.FREE_STOP}
_REPLY_KIND = {  # the reply each data command must get (its checksum checked too)
    Op.VERSION: ReplyKind.VERSION, Op.READ_ERROR: ReplyKind.IMM_READ,
    Op.READ_POSITION: ReplyKind.IMM_READ, Op.WRITE_POSITION: ReplyKind.IMM_WRITE,
    Op.READ_SELECT: ReplyKind.READ_SELECTED, Op.READ_FETCH: ReplyKind.DEF_READ,
    Op.WRITE_SELECT: ReplyKind.WRITE_SELECTED, Op.WRITE_VALUE: ReplyKind.DEF_WRITE,
}
_frame = lru_cache(maxsize=8192)(encode_command)  # a trial sends a few hundred distinct frames


class AxisBusyError(ArmError):
    """The IP answered AXIS_BUSY (0x03) to a go: a selected axis is still moving."""


class SerialPort(Protocol):
    """The part of ``serial.Serial`` the link uses (tests pass fakes)."""

    @property
    def in_waiting(self) -> int: ...
    def read(self, size: int = 1) -> bytes: ...
    def write(self, data: bytes) -> int | None: ...
    def close(self) -> None: ...


@dataclass(frozen=True, slots=True)
class LinkConfig:
    """Port and protocol options (times in seconds)."""

    baudrate: int = 9600
    rtscts: bool = False
    spacing_s: float = FRAME_S
    reply_timeout_s: float = 0.1
    write_timeout_s: float = 1.0
    max_resyncs: int = 2
    handshake_retries: int = 3  # a handshake that fails is drained and tried again this often
    toggle_mode: bool = False
    resync_quiet_s: float = 0.02
    resync_drain_max_s: float = 0.5
    clock: Literal["auto", "commands", "wall"] = "auto"

    def __post_init__(self) -> None:
        if self.spacing_s < 0 or self.reply_timeout_s <= 0 or self.max_resyncs < 0 or self.handshake_retries < 0:
            raise ValueError(f"invalid link timing: {self}")
        if self.clock not in ("auto", "commands", "wall"):
            raise ValueError(f"clock must be auto, commands or wall, got {self.clock!r}")


@dataclass(slots=True)
class Traffic:
    """Serial traffic counters."""

    commands: int = 0
    bytes_out: int = 0
    bytes_in: int = 0
    timeouts: int = 0
    bad_replies: int = 0
    resyncs: int = 0
    handshake_retries: int = 0
    restarts: int = 0


def open_serial(url: str, config: LinkConfig) -> SerialPort:
    """Open a device path or any pyserial URL at 9600 8N1, no XON/XOFF."""
    import serial  # pyserial

    try:
        port = serial.serial_for_url(
            url, baudrate=config.baudrate, bytesize=serial.EIGHTBITS, parity=serial.PARITY_NONE,
            stopbits=serial.STOPBITS_ONE, xonxoff=False, rtscts=config.rtscts,
            timeout=config.reply_timeout_s, write_timeout=config.write_timeout_s,
        )
    except (serial.SerialException, ValueError) as err:
        raise ArmError(f"cannot open RTX serial port {url!r}: {err}") from err
    return port  # type: ignore[no-any-return]


class RtxLink:
    """One command at a time to a chosen IP over a serial port."""

    def __init__(self, port: SerialPort, config: LinkConfig | None = None) -> None:
        self.port = port
        self.config = config or LinkConfig()
        self.traffic = Traffic()
        self.selected: int | None = None
        self._toggle = [False, False]
        self._last_start = 0.0
        self._t0 = time.monotonic()

    def close(self) -> None:
        self.port.close()

    # -- time -------------------------------------------------------------------------------
    def elapsed_s(self) -> float:
        """Controller time as the host knows it: commands x 8 ms, wall time, or the max."""
        by_commands = self.traffic.commands * FRAME_S
        wall = time.monotonic() - self._t0
        return {"commands": by_commands, "wall": wall}.get(self.config.clock, max(by_commands, wall))

    # -- raw exchange -------------------------------------------------------------------------
    def exchange(self, cmd: Command) -> Reply:
        """Send one frame to whichever IP is selected and read its reply (no retries).

        Raises:
            LineLostError: the port itself failed (it ends the run: no retry can help).
        """
        try:
            return self._exchange(cmd)
        except OSError as err:  # pyserial's SerialException is an OSError
            raise LineLostError(f"the serial line failed during {cmd.name}: {err}") from err

    def _exchange(self, cmd: Command) -> Reply:
        frame = _frame(cmd)
        port, traffic = self.port, self.traffic
        spacing = self.config.spacing_s
        if spacing > 0:
            wait = self._last_start + spacing - time.monotonic()
            if wait > 0:
                time.sleep(wait)
        stale = port.in_waiting
        if stale:
            junk = port.read(stale)
            traffic.bytes_in += len(junk)
            logger.debug("discarded %d stale bytes %s", len(junk), junk.hex())
        self._last_start = time.monotonic()
        port.write(frame)
        traffic.commands += 1
        traffic.bytes_out += len(frame)
        version = cmd.op is Op.VERSION
        data = port.read(1)
        n = reply_length(data[0], version) if data else 1
        if n > 1:
            data += port.read(n - 1)
        traffic.bytes_in += len(data)
        if logger.isEnabledFor(logging.DEBUG):
            logger.debug("-> %s %s <- %s", cmd.name, frame.hex(), data.hex() or "(nothing)")
        if len(data) < n or not data:
            traffic.timeouts += 1
            raise SerialTimeoutError(f"no complete reply to {cmd.name} ({frame.hex()}) "
                                     f"within {self.config.reply_timeout_s:.3f} s: got {data.hex() or 'nothing'}")
        reply = decode_reply(data, version=version)
        if reply is None:
            traffic.bad_replies += 1
            raise ProtocolError(f"undecodable reply {data.hex()} to {cmd.name}")
        return reply

    # -- checked command with restart handling -----------------------------------------------
    def _run(self, cmd: Command, ip: int | None) -> Reply:
        reply = self.exchange(cmd)
        if reply.kind is ReplyKind.SIMPLE and reply.code in RESTART_CODES and cmd.op is not Op.GO:
            self.traffic.restarts += 1
            logger.info("IP%s is in the restarted state (power-up or reset): sending GO", "" if ip is None else ip)
            self._check(Command(Op.GO), self.exchange(Command(Op.GO)), None)
            if ip is not None:
                self._toggle[ip] = False
            reply = self.exchange(cmd)
        self._check(cmd, reply, ip)
        answered = reply.code if reply.kind is ReplyKind.IDENT else ip
        if answered is not None:
            self._after(answered, cmd)
        return reply

    def _check(self, cmd: Command, reply: Reply, ip: int | None) -> None:
        op, k = cmd.op, reply.kind
        if k is ReplyKind.SIMPLE and reply.code == Code.AXIS_BUSY and op is Op.NUMERIC_GO:
            raise AxisBusyError(f"AXIS_BUSY from IP{ip} for {cmd.name}")
        if op in _ACK_OPS:
            ok = k is ReplyKind.SIMPLE and reply.code == Code.ACK
        elif op is Op.IDENTIFY:
            ok = k is ReplyKind.IDENT and reply.code in (0, 1) and (ip is None or reply.code == ip)
        elif op is Op.GO:
            ok = (k is ReplyKind.SIMPLE and reply.code == Code.ACK) or k is ReplyKind.IDENT
        elif op is Op.MOTOR_STATUS:
            ok = k is ReplyKind.STATUS and reply.code == cmd.index
        elif op is Op.GENERAL_STATUS:
            ok = k is ReplyKind.STATUS and reply.code == 7
        else:
            expected = _REPLY_KIND.get(op)
            ok = op is Op.IP_RESET or (k is expected and reply.checksum_ok(
                cmd.value if k in (ReplyKind.IMM_WRITE, ReplyKind.DEF_WRITE) else None))
        if not ok:
            self.traffic.bad_replies += 1
            raise ProtocolError(f"unexpected reply {reply} to {cmd.name} on IP{ip}")

    def _after(self, ip: int, cmd: Command) -> None:
        """Track the selection as the IPs do (section 10 model)."""
        if cmd.op is Op.TOGGLE_ON:
            self._toggle[ip] = True
        elif cmd.op in (Op.TOGGLE_OFF, Op.IP_RESET):
            self._toggle[ip] = False
        if cmd.op is Op.TOGGLE_ONCE or self._toggle[ip]:
            self.selected = 1 - ip
        else:
            self.selected = ip

    def _select(self, ip: int) -> None:
        if self.selected is None:
            self.handshake()
        if self.selected == ip:
            return
        current = self.selected
        assert current is not None
        if self._toggle[current]:
            self._run(Command(Op.IDENTIFY), current)  # dummy: its own toggle moves us on
        else:
            self._run(Command(Op.TOGGLE_ONCE), current)
        if self.selected != ip:
            raise ProtocolError(f"could not select IP{ip}")

    # -- public ---------------------------------------------------------------------------------
    def handshake(self) -> tuple[int, int]:
        """UvA link initialisation: identify both IPs (GO to restarted ones), set toggling.

        A step that fails (no reply, a bad one) is not the end: the input is drained and
        the whole handshake, which starts from whichever IP is selected, is tried again,
        up to ``handshake_retries`` times.
        """
        for attempt in range(self.config.handshake_retries + 1):
            try:
                return self._handshake_once()
            except (SerialTimeoutError, ProtocolError) as err:
                if attempt == self.config.handshake_retries:
                    raise
                logger.warning("RTX handshake failed (attempt %d): %s; trying again", attempt + 1, err)
                self.traffic.handshake_retries += 1
                self._drain()
        raise AssertionError("unreachable")

    def _handshake_once(self) -> tuple[int, int]:
        self._toggle = [False, False]
        self.selected = None
        first = self._identify_current()
        self._run(Command(Op.TOGGLE_ONCE), first)
        second = self._identify_current()
        if second == first:
            raise ProtocolError(f"both IPs identified as IP{first}")
        if self.config.toggle_mode:
            self._run(Command(Op.TOGGLE_ON), second)
            self._run(Command(Op.TOGGLE_ON), first)
        logger.info("RTX link: IP%d then IP%d, toggle mode %s", first, second, self.config.toggle_mode)
        return first, second

    def _identify_current(self) -> int:
        self._run(Command(Op.TOGGLE_OFF), None)
        reply = self._run(Command(Op.IDENTIFY), None)
        return reply.code

    def command(self, ip: int, cmd: Command) -> Reply:
        """Send `cmd` to IP `ip` with selection, restart handling and bounded resyncs."""
        last: ArmError | None = None
        for attempt in range(self.config.max_resyncs + 1):
            try:
                if attempt:
                    self.resync()
                self._select(ip)
                return self._run(cmd, ip)
            except AxisBusyError:
                raise
            except (SerialTimeoutError, ProtocolError) as err:
                last = err
                logger.warning("%s to IP%d failed (attempt %d): %s", cmd.name, ip, attempt + 1, err)
                self.selected = None
        assert last is not None
        self.emergency_stop()
        raise type(last)(
            f"RTX: {cmd.name} to IP{ip} failed after {self.config.max_resyncs} resyncs "
            f"({last}); DEAD_STOP was sent to both IPs"
        ) from last

    def resync(self) -> None:
        """Wait, drain whatever is still arriving, forget the selection (re-identified next)."""
        self.traffic.resyncs += 1
        self._drain()
        self.selected = None
        self.handshake()

    def _drain(self) -> None:
        """Wait a frame, then read and drop whatever is still arriving (bounded)."""
        time.sleep(max(self.config.spacing_s, FRAME_S))
        t_end = time.monotonic() + self.config.resync_drain_max_s
        while time.monotonic() < t_end:
            n = self.port.in_waiting
            if n:
                self.traffic.bytes_in += len(self.port.read(n))
                continue
            if self.config.resync_quiet_s <= 0:
                break
            time.sleep(self.config.resync_quiet_s)
            if not self.port.in_waiting:
                break

    def emergency_stop(self, mode: str = "dead") -> None:
        """Stop both IPs without trusting the link: stop, stop, TOGGLE_ONCE, stop, stop.

        In non-toggle mode the pairs reach the selected IP and then the other; in toggle
        mode each stop alternates, so both IPs get one whatever was selected.
        """
        op = STOP_OPS[mode]
        seq = [op, op, Op.TOGGLE_ONCE, op, op]
        logger.error("emergency stop (%s) on both IPs", op.name)
        for o in seq:
            try:
                self.exchange(Command(o))
            except ArmError:
                pass
        self.selected = None
