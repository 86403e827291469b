"""A glove emulator on a real pseudo-terminal (or ``socket://``): CyberGlove II and 5DT DG16.

It answers the CyberGlove commands, streams at a configurable rate, paces its
bytes at the simulated baud rate, overruns like a UART when the reader leaves
too much unread, and injects faults while logging which records they hit. It
is public API: users test their own setups against it without a glove.
"""

from __future__ import annotations

import errno
import functools
import multiprocessing
import os
import select
import socket
import struct
import threading
import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from ..hand._layouts import GloveLayout, get_layout
from .protocols import _cyberglove as cyberglove
from .protocols import _dg5 as dg5

#: Bits per byte on an 8N1 line: start bit, 8 data bits, stop bit.
BITS_PER_BYTE = 10
FRAMING_FAULTS = ("insert", "drop", "duplicate")
# Pacing tick, and the most wire time a late tick may catch up in one burst:
# a longer catch-up would hand the reader a burst no real line produces.
_TICK = 0.001
_MAX_CATCH_UP = 0.010
_IDLE_WAIT = 0.05


def apply_framing_fault(record: bytes, kind: str, index: int, byte: int = 0) -> bytes:
    """The bytes of ``record`` after one framing fault (the fault model of :doc:`/protocols`).

    Parameters
    ----------
    record : bytes
    kind : {"insert", "drop", "duplicate"}
        ``insert`` puts ``byte`` in before ``record[index]``, inside the record
        (``index`` in 1..len-1); ``drop`` loses ``record[index]``;
        ``duplicate`` sends ``record[index]`` twice.
    index : int
    byte : int, default=0
        The inserted byte.

    Examples
    --------
    >>> apply_framing_fault(b"G12\\0", "insert", 3, ord("x"))
    b'G12x\\x00'
    >>> apply_framing_fault(b"G12\\0", "drop", 0), apply_framing_fault(b"G12\\0", "duplicate", 3)
    (b'12\\x00', b'G12\\x00\\x00')
    """
    if kind == "insert":
        if not 1 <= index < len(record):
            raise ValueError(f"an inserted byte lands inside the record: index 1..{len(record) - 1}, got {index}")
        return record[:index] + bytes([byte]) + record[index:]
    if not 0 <= index < len(record):
        raise ValueError(f"index must be in 0..{len(record) - 1}, got {index}")
    if kind == "drop":
        return record[:index] + record[index + 1:]
    if kind == "duplicate":
        return record[:index + 1] + record[index:]
    raise ValueError(f"kind must be one of {', '.join(FRAMING_FAULTS)}, got {kind!r}")


@dataclass(frozen=True)
class FaultConfig:
    """Random faults the emulator injects, as probabilities per record.

    At most one fault hits a record, the fault model of :doc:`/protocols`.

    Parameters
    ----------
    insert_rate, drop_rate, duplicate_rate : float, default=0
        Probability that a record gets a garbage byte inserted, loses a byte,
        or has a byte sent twice (see :func:`apply_framing_fault`).
    error_rate : float, default=0
        Probability that a record is replaced by an error reply (CyberGlove only).
    error_code : str, default="?"
        The code of those error replies.

    Examples
    --------
    >>> FaultConfig(insert_rate=0.01, drop_rate=0.01).total_rate
    0.02
    """

    insert_rate: float = 0.0
    drop_rate: float = 0.0
    duplicate_rate: float = 0.0
    error_rate: float = 0.0
    error_code: str = "?"

    def __post_init__(self):
        rates = (self.insert_rate, self.drop_rate, self.duplicate_rate, self.error_rate)
        if min(rates) < 0 or sum(rates) > 1:
            raise ValueError(f"fault rates must be >= 0 and add up to at most 1, got {rates}")
        if self.error_code not in cyberglove.ERROR_MEANINGS:
            raise ValueError(f"unknown error code {self.error_code!r}; known: {', '.join(cyberglove.ERROR_MEANINGS)}")

    @property
    def total_rate(self) -> float:
        """Probability that a record is hit by any fault."""
        return self.insert_rate + self.drop_rate + self.duplicate_rate + self.error_rate


@dataclass(frozen=True)
class FaultEvent:
    """One entry of the emulator's fault log.

    Attributes
    ----------
    sequence : int
        The record's sequence number: the emulator numbers every sample it
        takes (streamed or polled) from 0.
    kind : str
        ``"insert"``, ``"drop"``, ``"duplicate"``, ``"error_reply"`` or ``"overrun"``.
    index, byte : int
        Where the framing fault hit and the inserted byte; -1 when not applicable.
    damaged : bool
        Whether the record is lost to a reader. False only for the faults that
        leave it intact beside a stray byte (``record_survives`` of the protocol).
    """

    sequence: int
    kind: str
    index: int = -1
    byte: int = -1
    damaged: bool = True


def numbered_frames(n_frames: int, layout="cyberglove_22") -> np.ndarray:
    """Frames whose counts encode their own number, to identify records after a lossy line.

    The first three sensors hold the number in base (count range size); every
    other sensor holds a value derived from it, so that a record spliced from
    two others does not decode (:func:`frame_numbers` gives -1).

    Examples
    --------
    >>> frames = numbered_frames(1000, "cyberglove_18")
    >>> frames.shape, frame_numbers(frames[[0, 999]], "cyberglove_18").tolist()
    ((1000, 18), [0, 999])
    """
    layout = get_layout(layout)
    low, high = layout.count_range
    base = high - low + 1
    if n_frames > base ** 3:
        raise ValueError(f"at most {base ** 3} numbered frames fit in three {layout.name} counts")
    number = np.arange(n_frames, dtype=np.int64)[:, None]
    digits = number // base ** np.arange(2, -1, -1) % base
    columns = np.arange(3, layout.n_sensors)
    check = (number * 7919 + columns * 104729) % base
    return (np.hstack([digits, check]) + low).astype(np.int64)


def frame_numbers(counts, layout="cyberglove_22") -> np.ndarray:
    """Decode the numbers of :func:`numbered_frames` rows; -1 for a row that is not one."""
    layout = get_layout(layout)
    counts = np.asarray(counts, dtype=np.int64)
    low, high = layout.count_range
    base = high - low + 1
    number = ((counts[:, :3] - low) * base ** np.arange(2, -1, -1)).sum(axis=1)
    columns = np.arange(3, layout.n_sensors)
    expected = (number[:, None] * 7919 + columns * 104729) % base + low
    return np.where((counts[:, 3:] == expected).all(axis=1), number, -1)


def _default_frames(layout: GloveLayout, n_frames: int = 256) -> np.ndarray:
    # Every sensor sweeps its range once per loop, each a little out of phase.
    low, high = layout.count_range
    phase = np.linspace(0, 2 * np.pi, n_frames, endpoint=False)[:, None] + np.arange(layout.n_sensors) * 0.4
    return np.rint((low + high) / 2 + 0.35 * (high - low) * np.sin(phase)).astype(np.int64)


# -------------------------------------------------------------- transports
def _bytes_unread(fd: int) -> int:
    import fcntl  # POSIX only, like the pty transport that asks; the package imports without it
    import termios

    return struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD, b"\0\0\0\0"))[0]


class _PtyLink:
    """The master side of a pseudo-terminal; the reader opens the slave path.

    The emulator keeps its own descriptor of the slave open, raw, to ask the
    kernel how many bytes the reader has left unread (FIONREAD on the slave
    counts the line discipline's buffer, the same whichever descriptor asks).
    """

    def __init__(self):
        import tty  # POSIX only: the socket transport works without it

        self.master, self._slave = os.openpty()
        # Raw at once: a cooked slave would echo our own output back as commands.
        tty.setraw(self._slave)
        os.set_blocking(self.master, False)
        self.url = os.ttyname(self._slave)

    def wait_fds(self):
        return [self.master]

    def read(self) -> bytes:
        try:
            return os.read(self.master, 4096)
        except BlockingIOError:
            return b""
        except OSError as exc:
            if exc.errno == errno.EIO:  # no reader has the slave open
                return b""
            raise

    def write(self, data) -> int:
        try:
            return os.write(self.master, data)
        except BlockingIOError:
            return 0

    def unread(self) -> int | None:
        return _bytes_unread(self._slave)

    def close(self) -> None:
        for fd in (self.master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass


class _SocketLink:
    """A TCP server on loopback; one reader at a time, ``socket://host:port``.

    A TCP peer cannot see how much its reader left unread (loopback
    acknowledges at once), so over a socket the emulator paces but does not
    overrun; unsent bytes wait in the socket's buffers instead.
    """

    def __init__(self, host: str, port: int):
        self._listener = socket.create_server((host, port))
        self._listener.setblocking(False)
        host, port = self._listener.getsockname()[:2]
        self.url = f"socket://{host}:{port}"
        self._connection: socket.socket | None = None

    def wait_fds(self):
        return [self._listener] + ([self._connection] if self._connection else [])

    def read(self) -> bytes:
        if self._connection is None:
            try:
                self._connection, _ = self._listener.accept()
                self._connection.setblocking(False)
                self._connection.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            except BlockingIOError:
                return b""
        try:
            data = self._connection.recv(4096)
        except BlockingIOError:
            return b""
        except OSError:
            data = b""
        if not data:
            self._drop_connection()
        return data

    def write(self, data) -> int:
        if self._connection is None:
            return len(data)  # nothing attached to the line: the bytes go nowhere
        try:
            return self._connection.send(data)
        except BlockingIOError:
            return 0
        except OSError:
            self._drop_connection()
            return len(data)

    def unread(self) -> int | None:
        return None

    def _drop_connection(self):
        if self._connection is not None:
            self._connection.close()
            self._connection = None

    def close(self) -> None:
        self._drop_connection()
        self._listener.close()


# ------------------------------------------------------------- glove models
_SAMPLE_NOW = object()


def _is_letter(character: str) -> bool:
    return character.isascii() and character.isalpha()


class _CyberGloveModel:
    """What a CyberGlove II does with commands, and how it encodes a sample."""

    baudrate = cyberglove.BAUDRATE

    def __init__(self, layout: GloveLayout, rate_hz: float, info_text: str):
        self.n_sensors = layout.n_sensors
        self.right_handed = layout.handedness == "right"
        self.info_text = info_text
        self.timestamp = self.status = False
        self.streaming = False
        self.plugged_in = True
        self.wrist_switch = self.light = False
        self.period = 1.0 / rate_hz
        if self.period < self._wire_time():
            raise ValueError(f"{rate_hz} Hz is faster than {self.baudrate} baud carries "
                             f"{cyberglove.record_length(self.n_sensors)}-byte records")
        self._pending = b""

    def _wire_time(self, timestamp=None, status=None) -> float:
        length = cyberglove.record_length(self.n_sensors, self.timestamp if timestamp is None else timestamp,
                                          self.status if status is None else status)
        return length * BITS_PER_BYTE / self.baudrate

    def feed(self, data: bytes) -> list:
        """Commands in; replies (bytes) and requests for a polled sample out."""
        self._pending += data
        out = []
        while self._pending:
            letter = chr(self._pending[0])
            if self._pending[0] == cyberglove.STOP_STREAMING[0]:
                self.streaming = False
                self._pending = self._pending[1:]
                continue
            n_arguments = cyberglove.COMMAND_ARGUMENT_LENGTHS.get(letter)
            if n_arguments is None:
                out.append(cyberglove.encode_error(letter if _is_letter(letter) else None, "?"))
                self._pending = self._pending[1:]
                continue
            if len(self._pending) < 1 + n_arguments:
                break
            arguments, self._pending = self._pending[1:1 + n_arguments], self._pending[1 + n_arguments:]
            out.append(self._command(letter, arguments))
        return out

    def _command(self, letter: str, arguments: bytes):
        if letter in ("G", "S") and not self.plugged_in:
            return cyberglove.encode_error(letter, "g")
        if letter == "G":
            return _SAMPLE_NOW
        if letter == "S":
            self.streaming = True
            return b""
        if letter == "?":
            query = chr(arguments[0])
            replies = {"S": self.n_sensors, "R": int(self.right_handed), "i": self.info_text,
                       "V": "glove_estimators emulator 1.0"}
            if query not in replies:
                return cyberglove.encode_error("?" + query if _is_letter(query) else None, "?")
            return cyberglove.encode_query_reply(query, replies[query])
        if letter == "T":
            period = cyberglove.period_seconds(int.from_bytes(arguments[:2], "big"),
                                               int.from_bytes(arguments[2:], "big"))
            if period < self._wire_time():
                return cyberglove.encode_error("T", "s")
            self.period = period
            return cyberglove.encode_echo("T")
        option = {"D": "timestamp", "U": "status"}[letter]
        wanted = {option: bool(arguments[0])}
        if self.period < self._wire_time(**wanted):
            return cyberglove.encode_error(letter, "s")
        setattr(self, option, wanted[option])
        return cyberglove.encode_echo(letter)

    def encode(self, counts: np.ndarray, lead: bytes, ticks: int) -> tuple[bytes, bool]:
        """The bytes sent for one sample, and whether they are a data record."""
        if not self.plugged_in:
            return cyberglove.encode_error(lead.decode(), "g"), False
        status = (cyberglove.status_byte(True, self.wrist_switch, self.light) if self.status else None)
        return cyberglove.encode_records(counts, lead, [ticks] if self.timestamp else None, status), True

    survives = staticmethod(cyberglove.record_survives)

    def info_packet(self) -> bytes | None:
        return None


class _DG5Model:
    """A 5DT Data Glove 16: streams from power-on, with an info packet now and then."""

    baudrate = dg5.BAUDRATE
    streaming = True

    def __init__(self, layout: GloveLayout, rate_hz: float, info_text: str):
        self.right_handed = layout.handedness == "right"
        self.period = 1.0 / rate_hz
        if self.period < dg5.PACKET_LENGTH * BITS_PER_BYTE / self.baudrate:
            raise ValueError(f"{rate_hz} Hz is faster than {self.baudrate} baud carries 36-byte packets")

    def feed(self, data: bytes) -> list:
        return []  # the DG16 takes no commands

    def encode(self, counts: np.ndarray, lead: bytes, ticks: int) -> tuple[bytes, bool]:
        return dg5.encode_packets(counts), True

    survives = staticmethod(dg5.record_survives)

    def info_packet(self) -> bytes | None:
        return dg5.encode_info(self.right_handed)


@dataclass
class _Outgoing:
    data: bytes
    sequence: int | None = None
    sent: int = 0
    deliver: bool | None = None  # decided when its first byte goes out


# ------------------------------------------------------------ child process
def _forwarded(method):
    """Run ``method`` in the child process when the emulator runs in one, else here."""

    @functools.wraps(method)
    def forward(self, *args):
        if self._child is not None:
            return self._call_child(method.__name__, args)
        return method(self, *args)

    return forward


def _serve_in_child(settings: dict, transport: tuple, connection) -> None:
    """The child process of ``start(process=True)``: an emulator that obeys its parent."""
    emulator = GloveEmulator(**settings)
    kind, *where = transport
    connection.send(emulator.start() if kind == "pty" else emulator.start_socket(*where))
    while True:
        try:
            name, args = connection.recv()
        except EOFError:  # the parent is gone
            name, args = "stop", ()
        if name == "stop":
            emulator.stop()
            return
        try:
            found = getattr(emulator, name)
            reply = ("ok", found(*args) if callable(found) else found)
        except Exception as exc:  # the parent re-raises it
            reply = ("error", exc)
        connection.send(reply)


# ----------------------------------------------------------------- emulator
class GloveEmulator:
    """Emulate a CyberGlove II (18 or 22 sensors) or a 5DT Data Glove 16 on a real serial line.

    The emulator runs in a thread on the master side of a pseudo-terminal
    (``os.openpty``); any serial reader, including :class:`CyberGloveSource`,
    opens the slave path :attr:`url`. :meth:`start_socket` serves
    ``socket://`` on loopback instead, for systems without ptys. Either runs
    in a child process with ``process=True``, out of the reader's way. Used as
    a context manager, it starts on a pty on POSIX and on a socket elsewhere.

    Parameters
    ----------
    layout : str or GloveLayout, default="cyberglove_22"
        ``"cyberglove_18"``, ``"cyberglove_22"`` or ``"5dt_16"``; its
        handedness is what the glove reports.
    frames : array-like or DataFrame of shape (n_frames, n_sensors), optional
        Counts to send, looped; e.g. the ``X`` of a simulated session. A
        DataFrame with the layout's column names is reordered by name.
        Counts are rounded to integers. Default: every sensor sweeping its range.
    rate_hz : float, optional
        Streaming rate in simulated Hz (CyberGlove default 100, settable by
        the host's ``T`` command; 5DT default 50).
    time_scale : float, default=1.0
        Simulated seconds per wall-clock second. At 10 the wire carries ten
        times the baud rate's bytes per wall second and samples come ten times
        as fast, so a 60 s session takes 6 s; the overrun logic is unchanged.
    faults : FaultConfig, optional
        Random framing faults and error replies.
    seed : int, optional
        Seed of the fault generator.
    receive_buffer : int, default=4095
        Bytes the reader may leave unread before the "UART" overruns. 4095 is
        the most Linux's pty line discipline holds, and so the most the
        emulator can measure (FIONREAD).
    info_interval : float, default=1.0
        Simulated seconds between 5DT info packets.
    trace : bool, default=False
        Record when the last byte of each record was written
        (:attr:`record_end_times`), for latency measurements.

    Attributes
    ----------
    url : str
        The pty slave path or ``socket://`` URL, once started.
    fault_log : list of FaultEvent
        Every fault, overruns included, with the sequence number of the record it hit.
    sequences_issued : int
        Samples taken so far; a sample's sequence number is its position.
    bytes_written, bytes_overrun : int
        Bytes delivered to the reader, and bytes lost to overruns.
    record_end_times : dict of int to float
        With ``trace=True``, when each record's last byte was written
        (``time.monotonic()``, one clock for all processes on Linux).

    Notes
    -----
    Pacing: the wire carries ``baudrate / 10`` bytes per simulated second
    (8N1), written in ticks of about a millisecond, so records arrive split
    across reads as on a real line.

    Overrun: a pty neither paces nor loses bytes, so the emulator does. Before
    it sends a record it asks the kernel how many bytes the reader has left
    unread; if the record would not fit in ``receive_buffer``, the whole
    record is lost (its wire time still passes) and logged as an
    ``"overrun"`` fault. Whole records lost leave the framing intact, so a
    reader sees them only in the glove's timestamp
    (``CyberGloveSource(..., timestamp=True)`` counts them as
    ``samples_missed``). A real UART loses single bytes: an overrun also
    cuts the records at either end of the lost run (the parser drops and
    counts those), and if the run is a whole number of records long it can
    splice two records into one well-formed record that no length framing
    can catch. The emulator drops whole records so that its log says exactly
    which records were lost. Over ``socket://`` there is no overrun (see the
    transport's note).

    Controls such as :meth:`stall` take wall-clock seconds, like the
    reader's timeouts.

    Examples
    --------
    >>> import serial
    >>> from glove_estimators.io import GloveEmulator
    >>> with GloveEmulator("cyberglove_18", time_scale=10) as emulator:
    ...     with serial.serial_for_url(emulator.url, timeout=1) as port:
    ...         _ = port.write(b"?S")
    ...         port.read(4)
    b'?S\\x12\\x00'
    """

    def __init__(self, layout="cyberglove_22", frames=None, *, rate_hz: float | None = None,
                 time_scale: float = 1.0, faults: FaultConfig | None = None, seed=None,
                 receive_buffer: int = 4095, info_interval: float = 1.0, trace: bool = False):
        self.layout = get_layout(layout)
        is_dg5 = self.layout.name == "5dt_16"
        if time_scale <= 0:
            raise ValueError(f"time_scale must be positive, got {time_scale}")
        self.time_scale = float(time_scale)
        self.faults = faults or FaultConfig()
        if is_dg5 and self.faults.error_rate:
            raise ValueError("the 5DT Data Glove 16 sends no error replies; set error_rate=0")
        self.receive_buffer = int(receive_buffer)
        self.info_interval = float(info_interval)
        info_text = f"glove_estimators emulator: {self.layout.model}, {self.layout.handedness} hand"
        model = _DG5Model if is_dg5 else _CyberGloveModel
        self._model = model(self.layout, rate_hz or (50.0 if is_dg5 else 100.0), info_text)
        self._byte_rate = self._model.baudrate / BITS_PER_BYTE * self.time_scale
        self._rng = np.random.default_rng(seed)
        self._frames = self._check_frames(_default_frames(self.layout) if frames is None else frames)
        self._frame_position = 0
        self._lock = threading.RLock()
        self._link = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._closed = threading.Event()
        self._hang_up_requested = False
        self._stall_until = 0.0
        self._queue: deque[_Outgoing] = deque()
        self._backlog = b""
        self._line_time = 0.0
        self._fault_log: list[FaultEvent] = []
        self._sequences_issued = 0
        self._bytes_written = 0
        self._bytes_overrun = 0
        self.trace = bool(trace)
        self._record_end_times: dict[int, float] = {}
        self.url: str | None = None
        self._child = None
        self._child_lock = threading.Lock()
        self._settings = dict(layout=self.layout, frames=self._frames, rate_hz=rate_hz, time_scale=time_scale,
                              faults=self.faults, seed=seed, receive_buffer=receive_buffer,
                              info_interval=info_interval, trace=trace)

    # ------------------------------------------------------------ setup
    def _check_frames(self, frames) -> np.ndarray:
        if hasattr(frames, "columns"):
            names = list(self.layout.names)
            frames = frames[names] if set(names) <= set(frames.columns) else frames
            frames = frames.to_numpy()
        frames = np.rint(np.asarray(frames, dtype=float))
        if frames.ndim != 2 or frames.shape[1] != self.layout.n_sensors or len(frames) == 0:
            raise ValueError(f"frames must have shape (n_frames, {self.layout.n_sensors}) for "
                             f"{self.layout.name}, got {frames.shape}")
        low, high = self.layout.count_range
        if frames.min() < low or frames.max() > high:
            raise ValueError(f"{self.layout.name} counts must be in {low}..{high}; "
                             f"frames hold {frames.min():g}..{frames.max():g}")
        return frames.astype(np.int64)

    def start(self, process: bool = False) -> str:
        """Open a pseudo-terminal, start emulating on it, and return the slave path.

        With ``process=True`` the emulator runs in a child process instead of a
        thread, so that it does not share the reader's interpreter lock. Its
        controls and logs work the same; it takes a second or so to start.
        """
        return self._start_child(("pty",)) if process else self._start(_PtyLink())

    def start_socket(self, host: str = "127.0.0.1", port: int = 0, process: bool = False) -> str:
        """Serve on a loopback TCP port instead and return the ``socket://`` URL."""
        if process:
            return self._start_child(("socket", host, port))
        return self._start(_SocketLink(host, port))

    def _start_child(self, transport: tuple) -> str:
        self._refuse_second_start()
        # spawn, not fork: a forked copy of a threaded process can inherit held locks
        context = multiprocessing.get_context("spawn")
        self._connection, child_end = context.Pipe()
        self._child = context.Process(target=_serve_in_child, args=(self._settings, transport, child_end),
                                      name="GloveEmulator", daemon=True)
        self._child.start()
        child_end.close()
        self.url = self._connection.recv()
        return self.url

    def _call_child(self, name: str, args: tuple):
        with self._child_lock:
            self._connection.send((name, args))
            outcome, value = self._connection.recv()
        if outcome == "error":
            raise value
        return value

    def _refuse_second_start(self) -> None:
        if self._thread is not None or self._child is not None:
            raise RuntimeError("the emulator is already running")

    def _start(self, link) -> str:
        self._refuse_second_start()
        self._link = link
        self.url = link.url
        now = time.monotonic()
        self._t0 = self._line_time = self._next_sample_at = now
        self._next_info_at = now
        self._thread = threading.Thread(target=self._run, name=f"GloveEmulator({self.url})", daemon=True)
        self._thread.start()
        return self.url

    def stop(self) -> None:
        """Stop emulating and close the line."""
        if self._child is not None:
            try:
                with self._child_lock:
                    self._connection.send(("stop", ()))
            except (BrokenPipeError, OSError):
                pass  # the child has already gone
            self._child.join(timeout=5)
            self._connection.close()
            return
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def __enter__(self) -> GloveEmulator:
        if self._thread is None and self._child is None:
            # ptys are POSIX-only; elsewhere (Windows) the same session runs over a loopback socket.
            self.start() if os.name == "posix" else self.start_socket()
        return self

    def __exit__(self, *exc_info) -> None:
        self.stop()

    # --------------------------------------------------------- controls
    @_forwarded
    def set_frames(self, frames) -> None:
        """Send these frames from now on, from their first row."""
        checked = self._check_frames(frames)
        with self._lock:
            self._frames, self._frame_position = checked, 0

    @_forwarded
    def stall(self, seconds: float) -> None:
        """Freeze the glove for ``seconds`` (wall clock): no samples, no replies."""
        with self._lock:
            self._stall_until = time.monotonic() + seconds

    @_forwarded
    def hang_up(self) -> None:
        """Close the line as a pulled cable would, and wait until it is closed."""
        if self._thread is None:
            raise RuntimeError("the emulator is not running")
        self._hang_up_requested = True
        self._closed.wait(timeout=5)

    @_forwarded
    def unplug(self) -> None:
        """Unplug the sensor glove from its box: ``G`` and ``S`` answer ``eg`` (CyberGlove)."""
        self._set_plugged(False)

    @_forwarded
    def plug_in(self) -> None:
        """Plug the sensor glove back in."""
        self._set_plugged(True)

    def _set_plugged(self, plugged_in: bool) -> None:
        if not isinstance(self._model, _CyberGloveModel):
            raise ValueError("only the CyberGlove reports an unplugged glove")
        with self._lock:
            self._model.plugged_in = plugged_in

    @property
    @_forwarded
    def streaming(self) -> bool:
        """Whether the glove is streaming."""
        return self._model.streaming

    @property
    @_forwarded
    def period(self) -> float:
        """The sample period in simulated seconds."""
        return self._model.period

    @property
    @_forwarded
    def fault_log(self) -> list[FaultEvent]:
        """Every fault, overruns included, with the sequence number of the record it hit."""
        with self._lock:
            return list(self._fault_log)

    @property
    @_forwarded
    def sequences_issued(self) -> int:
        """Samples taken so far; a sample's sequence number is its position."""
        return self._sequences_issued

    @property
    @_forwarded
    def bytes_written(self) -> int:
        """Bytes delivered to the reader."""
        return self._bytes_written

    @property
    @_forwarded
    def bytes_overrun(self) -> int:
        """Bytes lost to overruns."""
        return self._bytes_overrun

    @property
    @_forwarded
    def record_end_times(self) -> dict[int, float]:
        """With ``trace=True``: sequence number to the ``time.monotonic()`` its last byte was written."""
        with self._lock:
            return dict(self._record_end_times)

    @_forwarded
    def damaged_sequences(self) -> set[int]:
        """Sequence numbers of the records that faults or overruns made a reader lose."""
        with self._lock:
            return {event.sequence for event in self._fault_log if event.damaged}

    # ------------------------------------------------------------ engine
    def _run(self) -> None:
        try:
            while not self._stop.is_set() and not self._hang_up_requested:
                with self._lock:
                    wait = self._tick(time.monotonic())
                select.select(self._link.wait_fds(), [], [], wait)
        except OSError:
            pass  # the line went away under us; nothing left to emulate
        finally:
            self._link.close()
            self._closed.set()

    def _tick(self, now: float) -> float:
        if now < self._stall_until:
            self._line_time = now
            self._next_sample_at = max(self._next_sample_at, self._stall_until)
            return min(self._stall_until - now, _IDLE_WAIT)
        model = self._model
        data = self._link.read()
        if data:
            was_streaming = model.streaming
            for reply in model.feed(data):
                if reply is _SAMPLE_NOW:
                    self._take_sample(cyberglove.SAMPLE, now)
                elif reply:
                    self._enqueue(reply, now)
            if model.streaming and not was_streaming:
                self._next_sample_at = now
        if model.streaming:
            period = model.period / self.time_scale
            while self._next_sample_at <= now:
                self._take_sample(cyberglove.STREAM, self._next_sample_at)
                self._next_sample_at += period
            info = model.info_packet()
            if info is not None and self._next_info_at <= now:
                self._enqueue(info, now)
                self._next_info_at = now + self.info_interval / self.time_scale
        self._transmit(now)
        if self._queue or self._backlog:
            return _TICK
        return max(0.0, min(self._next_sample_at - now, _IDLE_WAIT)) if model.streaming else _IDLE_WAIT

    def _take_sample(self, lead: bytes, at: float) -> None:
        sequence = self._sequences_issued
        self._sequences_issued += 1
        counts = self._frames[self._frame_position % len(self._frames)]
        self._frame_position += 1
        ticks = round((at - self._t0) * self.time_scale * 1e6)  # glove clock: simulated microseconds
        record, is_record = self._model.encode(counts, lead, ticks)
        self._enqueue(self._inject_fault(record, lead, sequence) if is_record else record, at, sequence)

    def _inject_fault(self, record: bytes, lead: bytes, sequence: int) -> bytes:
        faults = self.faults
        if faults.total_rate == 0:
            return record
        draw = self._rng.random()
        for kind, rate in zip(FRAMING_FAULTS, (faults.insert_rate, faults.drop_rate, faults.duplicate_rate)):
            if draw < rate:
                index = int(self._rng.integers(1 if kind == "insert" else 0, len(record)))
                byte = int(self._rng.integers(0, 256)) if kind == "insert" else -1
                faulted = apply_framing_fault(record, kind, index, max(byte, 0))
                self._fault_log.append(FaultEvent(sequence, kind, index, byte,
                                                 damaged=not self._model.survives(record, faulted)))
                return faulted
            draw -= rate
        if draw < faults.error_rate:
            self._fault_log.append(FaultEvent(sequence, "error_reply"))
            return cyberglove.encode_error(lead.decode(), faults.error_code)
        return record

    def _enqueue(self, data: bytes, at: float, sequence: int | None = None) -> None:
        if not self._queue and not self._backlog:
            self._line_time = max(self._line_time, at)  # an idle line saves no capacity
        self._queue.append(_Outgoing(data, sequence))

    def _transmit(self, now: float) -> None:
        # Bytes go out on a wire clock: byte i of the queue leaves at
        # _line_time + i / byte_rate. A tick that comes late catches up at
        # most _MAX_CATCH_UP, so that its burst stays one a line could make.
        self._line_time = max(self._line_time, now - _MAX_CATCH_UP)
        budget = int((now - self._line_time) * self._byte_rate)
        if self._backlog:
            # The transport refused bytes last time (a socket reader not reading): they go first.
            written = self._link.write(self._backlog)
            self._backlog = self._backlog[written:]
            self._bytes_written += written
            if self._backlog:
                return
        out = bytearray()
        unread = None
        finished = []
        sent = 0
        while self._queue and sent < budget:
            item = self._queue[0]
            if item.deliver is None:
                if unread is None:
                    unread = self._link.unread()
                item.deliver = unread is None or unread + len(out) + len(item.data) <= self.receive_buffer
                if not item.deliver:
                    self._bytes_overrun += len(item.data)
                    if item.sequence is not None:
                        self._fault_log.append(FaultEvent(item.sequence, "overrun"))
            n_bytes = min(budget - sent, len(item.data) - item.sent)
            if item.deliver:
                out += item.data[item.sent:item.sent + n_bytes]
            item.sent += n_bytes
            sent += n_bytes
            if item.sent == len(item.data):
                self._queue.popleft()
                if item.deliver and item.sequence is not None:
                    finished.append(item.sequence)
        self._line_time += sent / self._byte_rate
        if out:
            written = self._link.write(bytes(out))
            self._backlog = bytes(out[written:])
            self._bytes_written += written
        if self.trace and finished:
            written_at = time.monotonic()
            self._record_end_times.update(dict.fromkeys(finished, written_at))
