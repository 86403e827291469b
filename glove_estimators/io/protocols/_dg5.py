"""5DT Data Glove 16 serial protocol: a sans-I/O parser and the encoders.

The wire format (docs: "Serial protocols"): 19200 baud 8N1, the glove streams
unasked. Where it leaves a detail open this module fixes it, and the emulator
follows:

- Data packet, 36 bytes: ``<D``, 16 big-endian 12-bit values (0..4095), a
  checksum byte, ``>``. The checksum is ``0x80 | (sum of the 32 value bytes
  mod 128)``: a 7-bit sum with bit 7 set.
- Info packet, 7 bytes: ``<I``, then five bytes: version major, version minor,
  a flags byte (bit 0 set for a right hand), a checksum byte of the same kind
  over those three, ``>``. The three payload bytes are below 128. "Byte 2" of
  the five (counted from 0) is the flags byte.

Why bit 7 of the checksum is set: a value's high byte is at most 15, so no
two neighbouring bytes inside a packet are both 16 or more, while a header
(``<D``) and a trailer (checksum, ``>``) are. A window shifted by a framing
fault therefore cannot end in a genuine trailer or contain a header, which
makes the framing safe under the one-fault-per-packet model even when the
checksum happens to match (see :class:`DG5Parser`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._framing import RecordParser, StreamExtras, _Step, parse_all

#: Line speed; 8N1.
BAUDRATE = 19200
N_VALUES = 16
PACKET_LENGTH = 36
INFO_LENGTH = 7
MAX_COUNT = 4095

_START, _DATA, _INFO, _END = b"<", ord("D"), ord("I"), ord(">")
_HIGH_BYTES = slice(2, 34, 2)
_LOW_BYTES = slice(3, 34, 2)
_VALUE_BYTES = slice(2, 34)


def _checksums(payload: np.ndarray) -> np.ndarray:
    """Checksum byte per row of payload bytes: bit 7 set, the sum mod 128 below it."""
    return (0x80 | (payload.sum(axis=1, dtype=np.uint32) & 0x7F)).astype(np.uint8)


@dataclass(frozen=True)
class Info:
    """A 5DT info packet.

    Attributes
    ----------
    right_handed : bool
    version : tuple of int
        (major, minor).
    flags : int
        The whole flags byte; bit 0 is the hand.
    """

    right_handed: bool
    version: tuple[int, int]
    flags: int

    @property
    def handedness(self) -> str:
        """``"right"`` or ``"left"``."""
        return "right" if self.right_handed else "left"


def encode_packets(counts) -> bytes:
    """Encode rows of 16 counts (0..4095) as back-to-back data packets.

    Examples
    --------
    >>> packet = encode_packets([list(range(16))])
    >>> len(packet), packet[:4], packet[-2:]
    (36, b'<D\\x00\\x00', b'\\xf8>')
    """
    counts = np.asarray(counts)
    counts = counts.reshape(1, -1) if counts.ndim == 1 else counts
    if counts.shape[1] != N_VALUES:
        raise ValueError(f"a 5DT Data Glove 16 packet holds {N_VALUES} values, got {counts.shape[1]}")
    if counts.size and (counts.min() < 0 or counts.max() > MAX_COUNT):
        raise ValueError(f"5DT counts must be in 0..{MAX_COUNT}; got values from {counts.min()} to {counts.max()}")
    values = counts.astype(">u2").view(np.uint8).reshape(len(counts), 2 * N_VALUES)
    n_packets = len(counts)
    packets = np.hstack([np.tile(np.frombuffer(b"<D", np.uint8), (n_packets, 1)), values,
                         _checksums(values)[:, None], np.full((n_packets, 1), _END, np.uint8)])
    return packets.tobytes()


def encode_info(right_handed: bool = True, version: tuple[int, int] = (1, 0), flags: int = 0) -> bytes:
    """Encode an info packet; bit 0 of ``flags`` is replaced by the hand.

    Examples
    --------
    >>> encode_info(right_handed=False)
    b'<I\\x01\\x00\\x00\\x81>'
    """
    payload = np.array([[version[0], version[1], (flags & 0x7E) | bool(right_handed)]], np.uint8)
    if payload.max() > 127:
        raise ValueError("info packet version bytes must be below 128")
    return b"<I" + payload.tobytes() + bytes([_checksums(payload)[0]]) + b">"


def record_survives(record: bytes, faulted: bytes) -> bool:
    """Whether a framing fault left the packet ``record`` recoverable by the parser.

    A copy of its first byte before it (a duplicated or inserted ``<``) or of
    its last byte after it (``>``) leaves all 36 bytes in place, and the parser
    finds the packet beside the stray byte. Every other fault loses it.

    Examples
    --------
    >>> packet = encode_packets([[100] * 16])
    >>> record_survives(packet, b"<" + packet), record_survives(packet, packet[:-1])
    (True, False)
    """
    return faulted in (record[:1] + record, record + record[-1:])


class DG5Parser(RecordParser):
    """Sans-I/O parser of the bytes a 5DT Data Glove 16 sends.

    Feed it bytes with :meth:`receive_data`; take :class:`Frames` and
    :class:`Info` events from :meth:`next_event` or :meth:`events`.

    Attributes
    ----------
    record_length : int
        36, the data packet length.
    counters : ParserCounters
        Byte and record accounting, as for :class:`CyberGloveParser`.

    See Also
    --------
    parse_dg5_stream : The batch form.
    CyberGloveParser : The same for the CyberGlove.

    Notes
    -----
    A data packet is accepted where ``<D`` is followed by 16 values whose high
    bytes are at most 15, the checksum byte and ``>``. Anything else is
    dropped one byte at a time up to the next ``<``.

    Under at most one framing fault per packet, an accepted packet is always
    one that was sent. Headers and trailers are pairs of neighbouring bytes
    that are both 16 or more, which no valid window can hold between its
    header and its trailer. A window's trailer is then either the genuine
    trailer of the packet it starts in, or made by that packet's one fault at
    its end; in both cases a shifted window starts on a byte that is not
    ``<``. The checksum is verified too and catches most changed values, but a
    7-bit sum cannot catch them all.

    Examples
    --------
    >>> import numpy as np
    >>> from glove_estimators.io import encode_packets, encode_info
    >>> parser = DG5Parser()
    >>> parser.receive_data(encode_packets(np.full((2, 16), 300)) + encode_info(right_handed=False))
    >>> [type(event).__name__ for event in parser.events()]
    ['Frames', 'Info']
    """

    @property
    def record_length(self) -> int:
        return PACKET_LENGTH

    def _valid_rows(self, rows: np.ndarray) -> np.ndarray:
        return ((rows[:, 0] == _START[0]) & (rows[:, 1] == _DATA) & (rows[:, -1] == _END)
                & (rows[:, _HIGH_BYTES] <= MAX_COUNT >> 8).all(axis=1)
                & (rows[:, 34] == _checksums(rows[:, _VALUE_BYTES])))

    def _decode_rows(self, rows: np.ndarray) -> dict:
        counts = rows[:, _HIGH_BYTES].astype(np.uint16) << 8 | rows[:, _LOW_BYTES]
        return {"counts": counts}

    def _step(self, buffer: bytes, pos: int, eof: bool) -> _Step | None:
        end = len(buffer)
        if buffer[pos] != _START[0]:
            start = buffer.find(_START, pos)
            return _Step(dropped=(end if start < 0 else start) - pos)
        if end - pos < 2:
            return _Step(dropped=1) if eof else None
        kind = buffer[pos + 1]
        if kind == _DATA:
            if end - pos < PACKET_LENGTH:
                return _Step(dropped=1) if eof else None
            row = np.frombuffer(buffer, np.uint8, PACKET_LENGTH, pos)[None]
            if self._valid_rows(row)[0]:
                return _Step(consumed=PACKET_LENGTH, frame_at=pos)
        elif kind == _INFO:
            if end - pos < INFO_LENGTH:
                return _Step(dropped=1) if eof else None
            packet = np.frombuffer(buffer, np.uint8, INFO_LENGTH, pos)
            payload = packet[2:5]
            if packet[-1] == _END and payload.max() < 128 and packet[5] == _checksums(payload[None])[0]:
                info = Info(right_handed=bool(payload[2] & 1), version=(int(payload[0]), int(payload[1])),
                            flags=int(payload[2]))
                return _Step(consumed=INFO_LENGTH, event=info)
        return _Step(dropped=1)


def parse_dg5_stream(data: bytes) -> tuple[np.ndarray, StreamExtras]:
    """Parse a whole 5DT Data Glove 16 byte log into an array of frames.

    Returns
    -------
    counts : ndarray of shape (n_frames, 16), dtype uint16
    extras : StreamExtras
        Sample index, the info packets (in ``events``) and the counters;
        ``timestamp`` and ``status`` are None.

    Examples
    --------
    >>> import numpy as np
    >>> from glove_estimators.io import encode_packets
    >>> log = encode_packets(np.tile(np.arange(16) * 256, (100, 1)))
    >>> counts, extras = parse_dg5_stream(log[:700] + b"\\xff" + log[700:])
    >>> counts.shape, int(counts[0, 15]), extras.counters.bytes_dropped
    ((99, 16), 3840, 37)
    """
    return parse_all(DG5Parser(), data)


__all__ = [
    "BAUDRATE", "INFO_LENGTH", "MAX_COUNT", "N_VALUES", "PACKET_LENGTH",
    "DG5Parser", "Info", "encode_info", "encode_packets", "parse_dg5_stream", "record_survives",
]
