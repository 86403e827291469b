"""CyberGlove I/II serial protocol: a sans-I/O parser and the encoders of both ends.

The wire format follows public drivers (docs: "Serial protocols"). Where they leave a detail open this
module fixes it, and the emulator follows:

- Timestamp (5 bytes, enabled by ``D``): a flag byte, then a 32-bit tick
  count, most significant byte first. Bit ``j`` of the flag marks the ``j``-th
  following byte as really zero (it is sent as 1). Bit 7 of the flag is always
  set, so the flag itself is never NUL.
- Status byte (enabled by ``U``): bit 0 glove plugged in, bit 1 wrist switch,
  bit 2 light. A record always has bit 0 set, since an unplugged glove answers
  ``eg`` instead of sending a record, so the byte is never NUL.
- ``D`` and ``U`` take one argument byte, 1 for on and 0 for off, and are
  echoed as ``D\\0`` / ``U\\0``.
- ``T`` takes two 16-bit words, high byte first; the period is w1 * w2 / 115200 s.
- An error reply is the echo of the command, ``e``, the code, ``\\0``
  (``Geg\\0`` for a ``G`` while the glove is unplugged). A bare ``e`` + code +
  ``\\0`` is accepted too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._framing import RecordParser, StreamExtras, _Step, parse_all

#: Line speed; 8N1, no flow control.
BAUDRATE = 115200
#: Host command: send one record (led by ``G``).
SAMPLE = b"G"
#: Host command: stream records (led by ``S``) until :data:`STOP_STREAMING`.
STREAM = b"S"
#: Host command: stop streaming (^C).
STOP_STREAMING = b"\x03"

#: Glove error codes (the byte after ``e``) and what they mean.
ERROR_MEANINGS = {
    "?": "unknown command",
    "g": "glove not plugged in",
    "s": "sampling rate too fast",
    "n": "too many numbers",
    "y": "sync rate too fast",
}
#: Argument bytes each host command carries after its letter.
COMMAND_ARGUMENT_LENGTHS = {"G": 0, "S": 0, "?": 1, "T": 4, "D": 1, "U": 1}
#: Queries whose reply value has a fixed length (it may be a NUL byte), and that length.
FIXED_LENGTH_QUERIES = {"S": 1, "R": 1}
#: Set commands the glove echoes as the letter and NUL.
ECHOED_COMMANDS = ("T", "D", "U")
#: Status byte bits.
STATUS_PLUGGED_IN, STATUS_WRIST_SWITCH, STATUS_LIGHT = 1, 2, 4
TIMESTAMP_LENGTH = 5

_LEADS = (ord("G"), ord("S"))
_QUERY = ord("?")
_ERROR_MARK = ord("e")
_ERROR_CODES = frozenset(map(ord, ERROR_MEANINGS))
_COMMAND_LETTERS = frozenset(range(ord("A"), ord("Z") + 1)) | frozenset(range(ord("a"), ord("z") + 1))
_TIMESTAMP_SHIFTS = np.array([24, 16, 8, 0], dtype=np.uint32)
_TIMESTAMP_ZERO_BITS = np.array([1, 2, 4, 8], dtype=np.uint8)
_TIMESTAMP_FLAG = 0x80
# A segment (the bytes up to the next NUL) longer than this is garbage, not a
# very long reply; the parser gives up on it rather than buffer without end.
_MAX_SEGMENT = 4096


def record_length(n_sensors: int, timestamp: bool = False, status: bool = False) -> int:
    """Bytes in one record: lead, sensors, optional timestamp and status, NUL.

    Examples
    --------
    >>> record_length(18), record_length(22), record_length(22, timestamp=True, status=True)
    (20, 24, 30)
    """
    return 2 + n_sensors + TIMESTAMP_LENGTH * bool(timestamp) + bool(status)


# ------------------------------------------------------------------ events
@dataclass(frozen=True)
class QueryReply:
    """The glove's answer to a ``?`` query.

    Attributes
    ----------
    query : str
        The query letter (``"S"``, ``"R"``, ``"i"``, ``"V"``, ...).
    value : int or str
        An int for the fixed-length queries (``?S`` the sensor count, ``?R``
        1 right-handed / 0 left-handed), else the text.
    """

    query: str
    value: int | str


@dataclass(frozen=True)
class CommandEcho:
    """The glove's echo of a set command (``T``, ``D``, ``U``): it was accepted."""

    command: str


@dataclass(frozen=True)
class GloveErrorReply:
    """An error reply, ``e`` and a code, from the glove.

    Attributes
    ----------
    command : str or None
        The command it answers (``"G"``, ``"?S"``, ``"T"``, ...), None for a bare reply.
    code : str
        ``"?"``, ``"g"``, ``"s"``, ``"n"`` or ``"y"``; see :attr:`meaning`.
    """

    command: str | None
    code: str

    @property
    def meaning(self) -> str:
        """What the code means, e.g. ``"glove not plugged in"``."""
        return ERROR_MEANINGS[self.code]


# ------------------------------------------------------------ glove side
def encode_timestamps(ticks) -> np.ndarray:
    """Encode 32-bit tick counts as the 5-byte timestamp field, one row each.

    Ticks are taken modulo 2**32, as the glove's counter wraps.

    Examples
    --------
    >>> encode_timestamps([0x01020300]).tolist()
    [[136, 1, 2, 3, 1]]
    """
    ticks = np.asarray(ticks, dtype=np.uint64).reshape(-1) & np.uint64(0xFFFFFFFF)
    raw = ((ticks[:, None] >> _TIMESTAMP_SHIFTS.astype(np.uint64)) & np.uint64(0xFF)).astype(np.uint8)
    zero = raw == 0
    flag = (_TIMESTAMP_FLAG | (zero * _TIMESTAMP_ZERO_BITS).sum(axis=1)).astype(np.uint8)
    raw[zero] = 1
    return np.column_stack([flag, raw])


def decode_timestamps(field: np.ndarray) -> np.ndarray:
    """Decode rows of the 5-byte timestamp field into ``uint32`` tick counts.

    Examples
    --------
    >>> decode_timestamps(encode_timestamps([0, 1, 2**32 - 1, 0x00FF0000])).tolist()
    [0, 1, 4294967295, 16711680]
    """
    field = np.asarray(field, dtype=np.uint8)
    raw = field[:, 1:].astype(np.uint32)
    really_zero = (field[:, :1] & _TIMESTAMP_ZERO_BITS) != 0
    raw[really_zero] = 0
    return np.bitwise_or.reduce(raw << _TIMESTAMP_SHIFTS, axis=1).astype(np.uint32)


def status_byte(plugged_in: bool = True, wrist_switch: bool = False, light: bool = False) -> int:
    """The status byte for the given state bits.

    Examples
    --------
    >>> status_byte(), status_byte(wrist_switch=True, light=True)
    (1, 7)
    """
    return STATUS_PLUGGED_IN * plugged_in | STATUS_WRIST_SWITCH * wrist_switch | STATUS_LIGHT * light


def encode_records(counts, lead: bytes = STREAM, timestamps=None, status=None) -> bytes:
    """Encode rows of sensor counts as back-to-back CyberGlove records.

    Parameters
    ----------
    counts : array-like of shape (n_records, n_sensors) or (n_sensors,)
        Counts in 1..254 (0 would end the record).
    lead : {b"S", b"G"}
        ``S`` for a streamed record, ``G`` for the reply to a ``G`` command.
    timestamps : array-like of int, optional
        Glove ticks per record; adds the timestamp field.
    status : int or array-like of int, optional
        Status byte(s) in 1..255 (see :func:`status_byte`); adds the status field.

    Returns
    -------
    bytes

    Examples
    --------
    >>> encode_records([[1, 2, 3]], lead=b"G")
    b'G\\x01\\x02\\x03\\x00'
    >>> len(encode_records(np.full((2, 22), 100), timestamps=[10, 20], status=1))
    60
    """
    counts = np.asarray(counts)
    counts = counts.reshape(1, -1) if counts.ndim == 1 else counts
    if lead not in (SAMPLE, STREAM):
        raise ValueError(f"a CyberGlove record is led by b'G' or b'S', not {lead!r}")
    if counts.size and (not np.issubdtype(counts.dtype, np.integer) and not np.all(counts == np.round(counts))
                        or counts.min() < 1 or counts.max() > 254):
        raise ValueError(f"CyberGlove counts must be integers in 1..254 (0 ends a record); "
                         f"got values from {counts.min()} to {counts.max()}")
    n_records = len(counts)
    parts = [np.full((n_records, 1), lead[0], np.uint8), counts.astype(np.uint8)]
    if timestamps is not None:
        parts.append(encode_timestamps(timestamps))
    if status is not None:
        status = np.broadcast_to(np.asarray(status), (n_records,))
        if n_records and (status.min() < 1 or status.max() > 255):
            raise ValueError("a status byte must be in 1..255: bit 0 (plugged in) is set in every record")
        parts.append(status.astype(np.uint8).reshape(-1, 1))
    parts.append(np.zeros((n_records, 1), np.uint8))
    return np.hstack(parts).tobytes()


def encode_query_reply(query: str, value: int | str) -> bytes:
    """The glove's reply to ``?`` + ``query``.

    Examples
    --------
    >>> encode_query_reply("R", 0)
    b'?R\\x00\\x00'
    >>> encode_query_reply("i", "CyberGlove II")
    b'?iCyberGlove II\\x00'
    """
    if query in FIXED_LENGTH_QUERIES:
        body = int(value).to_bytes(FIXED_LENGTH_QUERIES[query], "big")
    else:
        body = str(value).encode("latin-1")
        if b"\0" in body:
            raise ValueError("a text reply cannot hold a NUL byte: NUL ends the reply")
    return b"?" + query.encode("ascii") + body + b"\0"


def encode_echo(command: str) -> bytes:
    """The glove's echo of an accepted set command, e.g. ``b"T\\0"``."""
    return command.encode("ascii") + b"\0"


def encode_error(command: str | None, code: str) -> bytes:
    """An error reply: the command echoed, ``e``, the code, NUL.

    Examples
    --------
    >>> encode_error("G", "g")
    b'Geg\\x00'
    """
    if code not in ERROR_MEANINGS:
        raise ValueError(f"unknown CyberGlove error code {code!r}; known: {', '.join(ERROR_MEANINGS)}")
    return (command or "").encode("ascii") + b"e" + code.encode("ascii") + b"\0"


def record_survives(record: bytes, faulted: bytes) -> bool:
    """Whether a framing fault left ``record`` recoverable by the parser.

    Only one fault does: a NUL doubled at the end (a duplicated terminator,
    or a NUL inserted just before it). The record's bytes and its alignment
    are then untouched and the extra NUL is a stray byte between records.
    Every other insertion, drop or duplication changes the record's length
    and loses it.

    Examples
    --------
    >>> record = encode_records([[5] * 18])
    >>> record_survives(record, record + b"\\0"), record_survives(record, record[:1] + record)
    (True, False)
    """
    return faulted == record + b"\0"


# ------------------------------------------------------------- host side
def query_command(query: str) -> bytes:
    """The host's ``?`` query, e.g. ``query_command("S") == b"?S"``."""
    if len(query) != 1:
        raise ValueError(f"a query is one letter, got {query!r}")
    return b"?" + query.encode("ascii")


def period_words(rate_hz: float) -> tuple[int, int]:
    """The two 16-bit words of ``T`` for a sample rate; the period is w1 * w2 / 115200 s.

    Examples
    --------
    >>> period_words(100), period_words(480), period_words(1)
    ((1152, 1), (240, 1), (57600, 2))
    """
    ticks = round(BAUDRATE / rate_hz) if rate_hz > 0 else 0
    if ticks < 1:
        raise ValueError(f"sample rate must be positive and at most {BAUDRATE} Hz, got {rate_hz}")
    second = math.ceil(ticks / 0xFFFF)
    return round(ticks / second), second


def period_seconds(first: int, second: int) -> float:
    """The sample period ``T`` sets: w1 * w2 / 115200 s."""
    return first * second / BAUDRATE


def period_command(rate_hz: float) -> bytes:
    """The host's ``T`` command for a sample rate.

    Examples
    --------
    >>> period_command(100)
    b'T\\x04\\x80\\x00\\x01'
    """
    first, second = period_words(rate_hz)
    return b"T" + first.to_bytes(2, "big") + second.to_bytes(2, "big")


def timestamp_command(on: bool) -> bytes:
    """The host's ``D`` command: switch the timestamp field on or off."""
    return b"D" + bytes([bool(on)])


def status_command(on: bool) -> bytes:
    """The host's ``U`` command: switch the status byte on or off."""
    return b"U" + bytes([bool(on)])


@dataclass(frozen=True)
class HostCommand:
    """One command the host sent to a CyberGlove I/II, as the glove reads it.

    Attributes
    ----------
    letter : str
        The command letter (``"G"``, ``"S"``, ``"?"``, ``"T"``, ``"D"``,
        ``"U"``), the stop byte ``"\\x03"``, or the byte that starts no command.
    arguments : bytes
        The argument bytes (:data:`COMMAND_ARGUMENT_LENGTHS`).
    known : bool
        False for a byte that starts no command (the glove answers ``e?``).
    """

    letter: str
    arguments: bytes = b""
    known: bool = True


def decode_host_commands(data: bytes) -> tuple[list[HostCommand], bytes]:
    """Split bytes from the host into the commands a CyberGlove I/II reads, and the incomplete rest.

    The glove side of :func:`query_command`, :func:`period_command` and the
    other host encoders; keep the rest and pass it in again with the next bytes.

    Examples
    --------
    >>> commands, rest = decode_host_commands(b"\\x03?S" + period_command(100)[:3])
    >>> [(c.letter, c.arguments) for c in commands], rest
    ([('\\x03', b''), ('?', b'S')], b'T\\x04\\x80')
    """
    commands = []
    pos = 0
    while pos < len(data):
        letter = chr(data[pos])
        if data[pos] == STOP_STREAMING[0]:
            commands.append(HostCommand(letter))
            pos += 1
            continue
        n_arguments = COMMAND_ARGUMENT_LENGTHS.get(letter)
        if n_arguments is None:
            commands.append(HostCommand(letter, known=False))
            pos += 1
            continue
        if len(data) - pos < 1 + n_arguments:
            break
        commands.append(HostCommand(letter, bytes(data[pos + 1:pos + 1 + n_arguments])))
        pos += 1 + n_arguments
    return commands, bytes(data[pos:])


# ----------------------------------------------------------------- parser
class CyberGloveParser(RecordParser):
    """Sans-I/O parser of the bytes a CyberGlove sends.

    Feed it bytes with :meth:`receive_data`; take :class:`Frames`,
    :class:`QueryReply`, :class:`CommandEcho` and :class:`GloveErrorReply`
    events from :meth:`next_event` or :meth:`events`. It never touches a port,
    a thread or a clock, so it serves a serial line, a socket or a log file.

    Parameters
    ----------
    n_sensors : int, default=22
        Sensor bytes per record (18 or 22 on the CyberGlove I/II).
    timestamp : bool, default=False
        Whether records carry the 5-byte timestamp (``D`` on).
    status : bool, default=False
        Whether records carry the status byte (``U`` on).
    synced : bool, default=True
        Whether the first byte fed starts a record or reply, as it does after
        the port's input was flushed and a command sent. With False the bytes
        up to the first NUL are dropped.

    Attributes
    ----------
    record_length : int
        Bytes per data record.
    counters : ParserCounters
        Byte and record accounting; also as the properties ``bytes_in``,
        ``bytes_consumed``, ``bytes_dropped``, ``bytes_pending``,
        ``records_ok``, ``records_dropped`` and ``glove_errors``.

    See Also
    --------
    parse_cyberglove_stream : The batch form, bytes to arrays.
    DG5Parser : The same for the 5DT Data Glove 16.

    Notes
    -----
    The record has no checksum: a sensor byte changed into another non-zero
    value cannot be detected, and is handed out as sent. Only framing faults
    (an inserted, dropped or duplicated byte; see :doc:`/protocols`) can be
    detected, and only from the record's length and its NUL. The parser
    therefore accepts a data record only where

    1. it starts right after a NUL (or at the start of a synced stream);
    2. it is led by ``G`` or ``S``;
    3. exactly ``record_length - 2`` bytes follow, none of them NUL, the
       sensor bytes in 1..254, and then a NUL.

    The bytes between two NULs are one *segment*. A segment that is not a
    record, reply or echo is dropped whole, and the next segment is tried. One
    exception recovers the record after a lost terminator: a segment led by
    ``G``/``S`` whose length is a multiple of ``record_length - 1`` is
    records run together, and its last ``record_length - 1`` bytes are
    accepted if they pass the test above.

    Why this is safe under the fault model (at most one framing fault per
    record):

    - A segment that starts after a genuine terminator is exactly the next
      record when that record is intact. One insertion, drop or duplication
      inside it changes the segment's length by one (or, for an inserted NUL,
      splits it into two shorter segments), so it fails rule 3.
    - A segment that starts after an inserted NUL ends at its own record's
      terminator, and is too short.
    - In a run-together segment, every record before the last lost its
      terminator and nothing else, so the segment's length is a multiple of
      ``record_length - 1`` only when the last record is intact.

    Only segment boundaries are trusted, never a position found by searching
    for a lead byte: a record with an inserted byte is one byte too long, and
    its last ``record_length - 1`` bytes, which start with the record's first
    sensor byte, form a shifted but plausible record whenever that byte
    happens to equal ``G`` or ``S``. The one fault that leaves a record
    recoverable is a doubled NUL at its end (:func:`record_survives`). A
    record is handed out as soon as its NUL arrives: no look-ahead is needed,
    so the rule adds no latency.

    Loss outside the fault model can defeat length framing: a UART overrun
    that drops a run of bytes whose length is a whole number of records joins
    the head of one record to the tail of another in a well-formed record.

    Examples
    --------
    >>> import numpy as np
    >>> from glove_estimators.io import encode_records, encode_query_reply
    >>> parser = CyberGloveParser(n_sensors=18)
    >>> clean = encode_records(np.arange(1, 55).reshape(3, 18))
    >>> parser.receive_data(encode_query_reply("S", 18) + clean[:30])
    >>> parser.next_event()
    QueryReply(query='S', value=18)
    >>> parser.receive_data(b"junk" + clean[30:])
    >>> [len(event) for event in parser.events()]
    [1, 1]
    >>> parser.counters.records_ok, parser.counters.bytes_dropped, parser.counters.records_dropped
    (2, 24, 1)
    """

    def __init__(self, n_sensors: int = 22, *, timestamp: bool = False, status: bool = False,
                 synced: bool = True):
        super().__init__()
        self._synced = bool(synced)
        self.configure(n_sensors=n_sensors, timestamp=timestamp, status=status)

    def configure(self, *, n_sensors: int | None = None, timestamp: bool | None = None,
                  status: bool | None = None) -> None:
        """Change the record layout, e.g. once the glove has echoed ``D`` or ``U``.

        Bytes still pending are read with the new layout.
        """
        self.n_sensors = int(self.n_sensors if n_sensors is None else n_sensors)
        self.timestamp = bool(self.timestamp if timestamp is None else timestamp)
        self.status = bool(self.status if status is None else status)
        if self.n_sensors < 1:
            raise ValueError(f"n_sensors must be positive, got {self.n_sensors}")
        self._record_length = record_length(self.n_sensors, self.timestamp, self.status)

    @property
    def record_length(self) -> int:
        return self._record_length

    def _at_record_boundary(self) -> bool:
        return self._synced

    def _forget_alignment(self) -> None:
        self._synced = False

    def _valid_rows(self, rows: np.ndarray) -> np.ndarray:
        sensors = rows[:, 1:1 + self.n_sensors]
        valid = ((rows[:, 0] == _LEADS[0]) | (rows[:, 0] == _LEADS[1])) & (rows[:, -1] == 0)
        # 0 ends a record and 255 is not a count; uint8 wrap-around checks both in one pass.
        valid &= ((sensors - np.uint8(1)) < 254).all(axis=1)
        if self.timestamp or self.status:
            valid &= (rows[:, 1 + self.n_sensors:-1] != 0).all(axis=1)
        return valid

    def _decode_rows(self, rows: np.ndarray) -> dict:
        end = 1 + self.n_sensors
        fields = {"counts": rows[:, 1:end].copy()}
        if self.timestamp:
            fields["timestamp"] = decode_timestamps(rows[:, end:end + TIMESTAMP_LENGTH])
            end += TIMESTAMP_LENGTH
        if self.status:
            fields["status"] = rows[:, end].copy()
        return fields

    def _step(self, buffer: bytes, pos: int, eof: bool) -> _Step | None:
        end = len(buffer)
        if not self._synced:
            nul = buffer.find(0, pos)
            if nul < 0:
                return _Step(dropped=end - pos)
            self._synced = True
            return _Step(dropped=nul + 1 - pos)
        lead = buffer[pos]
        if lead == _QUERY:
            return self._query_step(buffer, pos, eof)
        nul = self._segment_end(buffer, pos, pos, eof)
        if nul is None or nul < 0:
            return None if nul is None else _Step(dropped=end - pos)
        size = nul - pos
        body = self.record_length - 1
        if lead in _LEADS:
            if size >= body and size % body == 0:
                start = nul - body
                row = np.frombuffer(buffer, np.uint8, self.record_length, start)[None]
                if self._valid_rows(row)[0]:
                    return _Step(dropped=start - pos, consumed=self.record_length, frame_at=start)
            if size == 3 and buffer[pos + 1] == _ERROR_MARK and buffer[pos + 2] in _ERROR_CODES:
                return self._error(chr(lead), buffer[pos + 2], 4)
        elif size == 2 and lead == _ERROR_MARK and buffer[pos + 1] in _ERROR_CODES:
            return self._error(None, buffer[pos + 1], 3)
        elif size == 3 and lead in _COMMAND_LETTERS and buffer[pos + 1] == _ERROR_MARK \
                and buffer[pos + 2] in _ERROR_CODES:
            return self._error(chr(lead), buffer[pos + 2], 4)
        elif size == 1 and chr(lead) in ECHOED_COMMANDS:
            return _Step(consumed=2, event=CommandEcho(chr(lead)))
        return _Step(dropped=size + 1)

    def _segment_end(self, buffer: bytes, pos: int, search_from: int, eof: bool) -> int | None:
        """Position of the NUL that ends the segment at ``pos``; None to wait, -1 to give up."""
        nul = buffer.find(0, search_from)
        if nul >= 0:
            return nul
        if eof:
            return -1
        if len(buffer) - pos > _MAX_SEGMENT:
            self._synced = False
            return -1
        return None

    def _query_step(self, buffer: bytes, pos: int, eof: bool) -> _Step | None:
        available = len(buffer) - pos
        if available < 2:
            return _Step(dropped=available) if eof else None
        letter = buffer[pos + 1]
        if letter not in _COMMAND_LETTERS:
            nul = self._segment_end(buffer, pos, pos, eof)
        elif chr(letter) in FIXED_LENGTH_QUERIES:
            # Read by length: the value byte may itself be NUL (``?R`` of a left glove).
            size = FIXED_LENGTH_QUERIES[chr(letter)]
            if available < size + 3:
                return _Step(dropped=available) if eof else None
            if buffer[pos + size + 2] == 0:
                value = int.from_bytes(buffer[pos + 2:pos + 2 + size], "big")
                return _Step(consumed=size + 3, event=QueryReply(chr(letter), value))
            if buffer[pos + 2] == _ERROR_MARK and buffer[pos + 3] in _ERROR_CODES:
                if available < 5:
                    return _Step(dropped=available) if eof else None
                if buffer[pos + 4] == 0:
                    return self._error("?" + chr(letter), buffer[pos + 3], 5)
            nul = self._segment_end(buffer, pos, pos + 2, eof)
        else:
            nul = self._segment_end(buffer, pos, pos + 2, eof)
            if nul is not None and nul >= 0:
                text = buffer[pos + 2:nul]
                if len(text) == 2 and text[0] == _ERROR_MARK and text[1] in _ERROR_CODES:
                    return self._error("?" + chr(letter), text[1], nul + 1 - pos)
                return _Step(consumed=nul + 1 - pos, event=QueryReply(chr(letter), text.decode("latin-1")))
        if nul is None:
            return None
        return _Step(dropped=(len(buffer) if nul < 0 else nul + 1) - pos)

    @staticmethod
    def _error(command: str | None, code: int, size: int) -> _Step:
        return _Step(consumed=size, event=GloveErrorReply(command, chr(code)), glove_error=True)


def parse_cyberglove_stream(data: bytes, n_sensors: int = 22, timestamp: bool = False,
                            status: bool = False) -> tuple[np.ndarray, StreamExtras]:
    """Parse a whole CyberGlove byte log into an array of frames.

    The batch form of :class:`CyberGloveParser`, with the same framing rules
    (it runs the parser over the whole log, which scans clean stretches in
    vectorised passes).

    Parameters
    ----------
    data : bytes
        The bytes as received.
    n_sensors : int, default=22
    timestamp, status : bool, default=False
        Whether records carry the timestamp and the status byte.

    Returns
    -------
    counts : ndarray of shape (n_frames, n_sensors), dtype uint8
    extras : StreamExtras
        Sample index, timestamp, status, the other events and the counters.

    Examples
    --------
    >>> import numpy as np
    >>> from glove_estimators.io import encode_records
    >>> log = encode_records(np.full((1000, 22), 9), timestamps=np.arange(1000), status=1)
    >>> counts, extras = parse_cyberglove_stream(log[5:], 22, timestamp=True, status=True)
    >>> counts.shape, extras.timestamp[:3].tolist(), extras.counters.records_dropped
    ((999, 22), [1, 2, 3], 1)
    """
    return parse_all(CyberGloveParser(n_sensors, timestamp=timestamp, status=status), data)


__all__ = [
    "BAUDRATE", "SAMPLE", "STREAM", "STOP_STREAMING", "ERROR_MEANINGS", "COMMAND_ARGUMENT_LENGTHS",
    "FIXED_LENGTH_QUERIES", "ECHOED_COMMANDS", "STATUS_PLUGGED_IN", "STATUS_WRIST_SWITCH", "STATUS_LIGHT",
    "CommandEcho", "CyberGloveParser", "GloveErrorReply", "HostCommand", "QueryReply",
    "decode_host_commands", "decode_timestamps", "encode_echo", "encode_error", "encode_query_reply", "encode_records",
    "encode_timestamps", "parse_cyberglove_stream", "period_command", "period_seconds", "period_words",
    "query_command", "record_length", "record_survives", "status_byte", "status_command",
    "timestamp_command",
]
