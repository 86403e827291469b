"""Serial sources: a real (or emulated) glove on anything pyserial opens, as DataFrames.

The sources are thin shells around the sans-I/O parsers of
:mod:`glove_estimators.io.protocols`: they move bytes from the port into a
parser, turn its events into DataFrames and typed errors, and keep the
port's trouble (timeouts, a vanished device) from surfacing as a traceback
from deep inside pyserial.
"""

from __future__ import annotations

import dataclasses
import io
import os
import select
import time
from collections import deque
from dataclasses import dataclass

import numpy as np
import pandas as pd
import serial

from ..hand._layouts import CYBERGLOVE_18, CYBERGLOVE_22, DG5_16, GloveLayout, get_layout
from .protocols import _cyberglove as cyberglove
from .protocols import _cyberglove3 as cyberglove3
from .protocols import _dg5 as dg5
from .protocols._framing import Frames

#: Index name of the frames a source yields: the host's ``time.monotonic()`` at receipt.
TIME_INDEX = "host_time"
# How long the line must stay silent before the handshake trusts it to be idle.
_QUIET = 0.05
_MAX_DRAIN = 2.0
# Read timeout when the port offers no descriptor to wait on (e.g. loop://, Windows).
_POLL = 0.02
# select() waits on any descriptor only on POSIX (Windows' takes sockets alone); read when a reader is made.
_SELECT_ON_DESCRIPTORS = os.name == "posix"


class GloveError(Exception):
    """Base of the errors a glove source raises."""


class GloveTimeout(GloveError, TimeoutError):
    """The glove did not answer, or stopped sending, within the timeout and its retries."""


class GloveNoisyLine(GloveError):
    """The glove answered, but its replies kept arriving damaged (or as error replies) until the retries ran out.

    Unlike :class:`GloveTimeout`, the glove is powered and connected: the line
    between it and the host corrupts bytes (a loose connector, a long unshielded
    cable, interference).
    """


class GloveNotPluggedIn(GloveError):
    """The interface box reports that the sensor glove is not plugged in (``eg``)."""


class GloveDisconnected(GloveError, ConnectionError):
    """The port could not be opened, or went away (cable pulled, device gone)."""


class GloveCommandError(GloveError):
    """The glove answered a command with an error code, or with a reply that makes no sense."""


@dataclass(frozen=True)
class SourceCounters:
    """What a source has received since its handshake.

    Attributes
    ----------
    frames_received : int
        Records accepted (read out or still buffered).
    bytes_received, bytes_dropped : int
        Bytes fed to the parser, and those it dropped re-synchronising.
    records_dropped : int
        Records lost, estimated by the parser from the dropped bytes.
    glove_errors : int
        Error replies from the glove.
    timeouts : int
        Waits that ran out (each followed by a retry, or by :class:`GloveTimeout`).
    replies_damaged : int
        Polled replies that arrived damaged, or as an error reply, and were
        asked for again at once (each followed by a retry, or by
        :class:`GloveNoisyLine`).
    samples_missed : int
        Samples the glove took that never arrived, counted from the gaps in
        its timestamp (CyberGlove streaming with ``timestamp=True``; else 0).
        Whole records lost on the line, as in an overrun, leave the framing
        intact: only a timestamp (or a sample counter) can show them.
    peak_backlog : int
        The most bytes one read found waiting: how near the reader came to
        overrunning the port's receive buffer (4 KiB on many systems).
    sensor_errors : int
        CyberGlove III frames dropped because a value was 0 or above 4095
        (the glove's sensor-error mark); else 0.
    """

    frames_received: int
    bytes_received: int
    bytes_dropped: int
    records_dropped: int
    glove_errors: int
    timeouts: int
    samples_missed: int = 0
    peak_backlog: int = 0
    replies_damaged: int = 0
    sensor_errors: int = 0


class _PortReader:
    """Read whatever the port has, waiting at most a given time.

    On POSIX, ports with a descriptor (serial, ptys, socket://) are waited on
    with select and read without blocking, all available bytes at once;
    pyserial's ``in_waiting`` of a socket says only 0 or 1. Others (loop://,
    and every port on Windows) fall back to ``read(in_waiting or 1)`` with a
    short timeout.
    """

    def __init__(self, port):
        self._port = port
        self._fd = None
        if _SELECT_ON_DESCRIPTORS:
            try:
                self._fd = port.fileno()
            except (AttributeError, OSError, io.UnsupportedOperation, serial.SerialException):
                pass
        port.timeout = _POLL if self._fd is None else 0

    def read(self, wait: float) -> bytes:
        if self._fd is None:
            return self._port.read(self._port.in_waiting or 1)
        if not select.select([self._fd], [], [], max(wait, 0.0))[0]:
            return b""
        return self._port.read(1 << 16)


class _SerialSource:
    """What the sources share: the port, the frame buffer, reading, errors, closing."""

    _baudrate: int
    #: What closing writes when the source started a stream.
    _stop_command = cyberglove.STOP_STREAMING
    #: The dtype of the parser's timestamps, for an empty read.
    _timestamp_dtype = np.dtype(np.uint32)

    def __init__(self, url: str, *, timeout: float, retries: int, serial_options: dict | None):
        if not timeout > 0:
            raise ValueError(f"timeout must be a positive number of seconds, got {timeout!r}")
        if int(retries) != retries or retries < 0:
            raise ValueError(f"retries must be a whole number >= 0, got {retries!r}")
        self.url = url
        self.timeout = float(timeout)
        self.retries = int(retries)
        self._blocks: deque = deque()
        self._n_buffered = 0
        self._timeouts = 0
        self._replies_damaged = 0
        self._samples_missed = 0
        self._peak_backlog = 0
        self._closed = False
        self._streaming = False
        options = dict(baudrate=self._baudrate, bytesize=serial.EIGHTBITS, parity=serial.PARITY_NONE,
                       stopbits=serial.STOPBITS_ONE, xonxoff=False, rtscts=False, dsrdtr=False)
        options.update(serial_options or {})
        try:
            self._port = serial.serial_for_url(url, **options)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise GloveDisconnected(f"could not open the glove port {url!r}: {exc}") from None
        try:
            self._reader = _PortReader(self._port)
            self._handshake()
        except BaseException:
            self._release()
            raise

    # --------------------------------------------------------- subclass API
    def _handshake(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _on_event(self, event) -> None:
        """A non-frame event from the parser."""

    def _meta(self, frames: list[Frames]) -> dict:
        return {"sample_index": np.concatenate([f.sample_index for f in frames])}

    def _request_frames(self, attempt: int) -> None:
        """Ask for frames (poll) or restart the stream after a silence (``attempt`` > 0)."""

    def _count_missed(self, meta: dict) -> None:
        """Count the samples missing between the frames just received (needs a glove timestamp)."""

    # --------------------------------------------------------- public API
    @property
    def columns(self) -> tuple[str, ...]:
        """The sensor column names, in layout order."""
        return self.layout.names

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    @property
    def counters(self) -> SourceCounters:
        """A :class:`SourceCounters` snapshot."""
        parsed = self._parser.counters
        return SourceCounters(frames_received=parsed.records_ok, bytes_received=parsed.bytes_in,
                              bytes_dropped=parsed.bytes_dropped, records_dropped=parsed.records_dropped,
                              glove_errors=parsed.glove_errors, timeouts=self._timeouts,
                              samples_missed=self._samples_missed, peak_backlog=self._peak_backlog,
                              replies_damaged=self._replies_damaged)

    def read(self, n_frames: int, return_meta: bool = False):
        """Read exactly ``n_frames`` frames.

        Parameters
        ----------
        n_frames : int
        return_meta : bool, default=False
            Also return the aligned frame of per-sample metadata.

        Returns
        -------
        X : DataFrame of shape (n_frames, n_sensors)
            Raw counts (as floats) in the layout's columns and nothing else,
            indexed by the host's ``time.monotonic()`` when the frame was read
            (``"host_time"``; frames read together share it).
        meta : DataFrame, only if ``return_meta``
            Same index: ``sample_index`` (position among the frames received),
            and for a CyberGlove with those options ``glove_timestamp`` and the
            status bits ``plugged_in``, ``wrist_switch``, ``light``.

        Raises
        ------
        GloveTimeout, GloveNoisyLine, GloveNotPluggedIn, GloveDisconnected
        """
        self._check_open()
        if int(n_frames) != n_frames or n_frames < 0:
            raise ValueError(f"n_frames must be a whole number >= 0, got {n_frames!r}")
        return self._take(self._wait_for_batch(int(n_frames)), return_meta)

    def iter_chunks(self, chunk_size: int | None = None, return_meta: bool = False):
        """Yield frames as DataFrames until the source is closed.

        Parameters
        ----------
        chunk_size : int, optional
            Frames per chunk. None yields whatever has arrived (at least one
            frame) as soon as it arrives: the lowest latency.
        return_meta : bool, default=False
            Yield ``(X, meta)`` pairs, as :meth:`read`.
        """
        while not self._closed:
            yield self._take(self._wait_for_batch(chunk_size), return_meta)

    def iter_counts(self, chunk_size: int | None = None):
        """Yield ``(counts, host_times)`` arrays, without building DataFrames: the low-latency path.

        ``counts`` has shape (n_frames, n_sensors) in layout order and the
        wire's integer dtype; ``host_times`` holds each frame's receive time.
        Feed ``counts`` to :meth:`LiveCalibrator.transform_frames`.
        """
        while not self._closed:
            counts, times, _ = self._take_arrays(self._wait_for_batch(chunk_size))
            yield counts, times

    def __iter__(self):
        return self.iter_chunks()

    def flush(self) -> None:
        """Forget the frames received but not read, and the bytes still in the port."""
        self._check_open()
        self._blocks.clear()
        self._n_buffered = 0
        try:
            self._port.reset_input_buffer()
        except (serial.SerialException, OSError) as exc:
            raise self._disconnected(exc) from None
        self._parser.discard_pending()

    def close(self) -> None:
        """Stop the stream and release the port. Safe to call twice, and after an error."""
        if self._closed:
            return
        self._closed = True
        self._release()

    def __enter__(self):
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else "open"
        return f"{type(self).__name__}({self.url!r}, layout={self.layout.name!r}, {state})"

    # -------------------------------------------------------------- engine
    def _release(self) -> None:
        port = getattr(self, "_port", None)
        if port is None:
            return
        if self._streaming:
            try:
                port.write(self._stop_command)
            except (serial.SerialException, OSError):
                pass  # the line is gone; there is nothing left to stop
            self._streaming = False
        try:
            port.close()
        except (serial.SerialException, OSError):
            pass

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f"I/O operation on a closed {type(self).__name__} ({self.url!r})")

    def _disconnected(self, exc: Exception) -> GloveDisconnected:
        return GloveDisconnected(f"the glove on {self.url!r} went away ({exc}); "
                                 f"check the cable and the power, then open the source again")

    def _write(self, data: bytes) -> None:
        try:
            self._port.write(data)
        except (serial.SerialException, OSError) as exc:
            raise self._disconnected(exc) from None

    def _read_raw(self, wait: float) -> bytes:
        try:
            return self._reader.read(wait)
        except (serial.SerialException, OSError) as exc:
            raise self._disconnected(exc) from None

    def _receive(self, wait: float) -> None:
        """Feed what arrives within ``wait`` seconds to the parser, and handle its events."""
        self._handle_events(time.monotonic())
        data = self._read_raw(wait)
        if data:
            self._peak_backlog = max(self._peak_backlog, len(data))
            self._parser.receive_data(data)
            self._handle_events(time.monotonic())

    def _handle_events(self, received_at: float) -> None:
        frames = []
        try:
            for event in self._parser.events():
                if isinstance(event, Frames):
                    frames.append(event)
                else:
                    self._on_event(event)
        finally:  # frames before an error event are kept for the next read
            if frames:
                counts = np.concatenate([f.counts for f in frames])
                times = np.full(len(counts), received_at)
                meta = self._meta(frames)
                self._blocks.append((counts, times, meta))
                self._n_buffered += len(counts)
                self._count_missed(meta)

    def _drain(self) -> None:
        """Discard input until the line has been silent for a moment."""
        deadline = time.monotonic() + _MAX_DRAIN
        quiet_since = time.monotonic()
        while time.monotonic() - quiet_since < _QUIET and time.monotonic() < deadline:
            if self._read_raw(_QUIET):
                quiet_since = time.monotonic()

    def _wait_for(self, ready, what: str, on_attempt=None, damaged=None):
        """Receive until ``ready()`` gives something; retry ``self.retries`` times, then fail.

        An attempt ends when its timeout runs out, or as soon as ``damaged()``
        says the reply came and is unusable: the glove answered, so waiting
        longer would only delay the retry.
        """
        attempts = self.retries + 1
        n_damaged = 0
        for attempt in range(attempts):
            if on_attempt is not None:
                on_attempt(attempt)
            deadline = time.monotonic() + self.timeout
            while True:
                found = ready()
                if found:
                    return found
                if damaged is not None and damaged():
                    n_damaged += 1
                    self._replies_damaged += 1
                    break
                left = deadline - time.monotonic()
                if left <= 0:
                    self._timeouts += 1
                    break
                self._receive(left)
        tried = f"{attempts} attempt{'s' * (attempts > 1)}"
        if n_damaged > 1 or n_damaged == attempts:
            raise GloveNoisyLine(
                f"{what} from the {self._glove_name} on {self.url!r} that arrived whole: it answered, but "
                f"{n_damaged} of {tried} came damaged or as an error reply. A noisy line: check the cable and "
                f"its connectors, keep it away from motors and power leads, or allow more retries (retries=)")
        raise GloveTimeout(f"{what} from the {self._glove_name} on {self.url!r} within {self.timeout:g} s, "
                           f"{tried}; check that it is powered, connected "
                           f"and set to {self._baudrate} baud 8N1")

    def _wait_for_batch(self, chunk_size: int | None) -> int:
        """Receive until ``chunk_size`` frames (None: at least one) are buffered; return how many to take."""
        while self._n_buffered < (1 if chunk_size is None else chunk_size):
            self._wait_for_frames()
        return self._n_buffered if chunk_size is None else chunk_size

    def _wait_for_frames(self) -> None:
        before = self._parser.records_ok
        if self._streaming:
            self._wait_for(lambda: self._parser.records_ok > before, "no frame arrived", self._request_frames)
            return
        # A polled reply is one record: the parser's count of lost records, or of error replies, rising
        # after the request says that the reply came damaged, so the request is sent again at once.
        asked = {}

        def request(attempt):
            asked.update(lost=self._parser.records_dropped, errors=self._parser.glove_errors)
            self._request_frames(attempt)

        def damaged():
            return self._parser.records_dropped > asked["lost"] or self._parser.glove_errors > asked["errors"]

        self._wait_for(lambda: self._parser.records_ok > before, "no reply to G", request, damaged)

    def _take_arrays(self, n_frames: int):
        """Remove ``n_frames`` buffered frames: counts (wire dtype), receive times, metadata."""
        if len(self._blocks) > 1:
            parts = list(self._blocks)
            merged = {key: np.concatenate([p[2][key] for p in parts]) for key in parts[0][2]}
            self._blocks = deque([(np.concatenate([p[0] for p in parts]),
                                   np.concatenate([p[1] for p in parts]), merged)])
        if not self._blocks:
            no_frames = Frames(np.empty((0, self.layout.n_sensors)), np.empty(0, np.int64),
                               np.empty(0, self._timestamp_dtype), np.empty(0, np.uint8))
            return no_frames.counts, np.empty(0), self._meta([no_frames])
        counts, times, meta = self._blocks.popleft()
        if n_frames < len(counts):
            self._blocks.append((counts[n_frames:], times[n_frames:],
                                 {key: value[n_frames:] for key, value in meta.items()}))
        self._n_buffered -= min(n_frames, len(counts))
        return counts[:n_frames], times[:n_frames], {key: value[:n_frames] for key, value in meta.items()}

    def _take(self, n_frames: int, return_meta: bool):
        counts, times, meta = self._take_arrays(n_frames)
        index = pd.Index(times, name=TIME_INDEX)
        X = pd.DataFrame(counts.astype(np.float64), index=index, columns=list(self.columns))
        X.attrs.update(self._attrs())
        return (X, pd.DataFrame(meta, index=index)) if return_meta else X

    def _attrs(self) -> dict:
        return {"glove": self.layout.model, "layout": self.layout.name,
                "handedness": self.layout.handedness, "source": self.url}


def _pick_layout(layout, n_sensors: int, handedness: str, candidates) -> GloveLayout:
    if layout is None:
        found = {lay.n_sensors: lay for lay in candidates}.get(n_sensors)
        if found is None:
            raise GloveCommandError(f"the glove reports {n_sensors} sensors; no built-in layout has that many "
                                    f"({', '.join(str(lay.n_sensors) for lay in candidates)}); pass layout=")
        return found.with_handedness(handedness)
    chosen = get_layout(layout, handedness if isinstance(layout, str) else None)
    if chosen.n_sensors != n_sensors:
        raise ValueError(f"layout {chosen.name!r} has {chosen.n_sensors} sensors but the glove sends {n_sensors}")
    return chosen


class CyberGloveSource(_SerialSource):
    """Read a CyberGlove I/II over any line pyserial opens, as DataFrames of counts.

    Opening the source runs the handshake: stop any stream (^C), wait for the
    line to go quiet, ask the sensor count (``?S``), the hand (``?R``) and the
    info text (``?i``), set the timestamp and status options (``D``, ``U``),
    the rate if asked (``T``), and start streaming (``S``) in stream mode.

    Parameters
    ----------
    url : str
        Anything ``serial.serial_for_url`` accepts: ``"/dev/ttyUSB0"``, a pty
        path, ``"socket://host:port"``, ``"loop://"``.
    layout : str or GloveLayout, optional
        Override the layout picked from ``?S`` and ``?R``. A name takes the
        glove's hand; a :class:`GloveLayout` is used as given. Its sensor
        count must match the glove's.
    mode : {"stream", "poll"}, default="stream"
        Stream (``S`` records at the glove's rate) or poll (one ``G`` per frame).
    rate_hz : float, optional
        Set the sample rate with ``T``; default: leave the glove's rate.
    timestamp, status : bool, default=False
        Switch on the glove's timestamp field and status byte; they go to the
        metadata frame (``read(..., return_meta=True)``).
    timeout : float, default=1.0
        Seconds to wait for a reply or a frame before retrying; make it
        longer than the sample period.
    retries : int, default=2
        Retries (command resent, stream restarted) before :class:`GloveTimeout`.
        In poll mode a reply that arrives damaged is asked for again at once,
        without waiting out the timeout; when the retries run out that way,
        :class:`GloveNoisyLine` is raised instead.
    serial_options : dict, optional
        Extra keyword arguments for ``serial_for_url``; the line settings
        default to the protocol's (115200 baud, 8N1, no flow control).

    Attributes
    ----------
    layout : GloveLayout
        The glove's layout: its names are the columns of every frame.
    n_sensors : int
    info : str
        The glove's ``?i`` text.
    counters : SourceCounters
        Frames received, bytes and records dropped, glove errors, timeouts.

    Raises
    ------
    GloveTimeout
        The glove did not answer the handshake.
    GloveNoisyLine
        In poll mode, the glove's replies kept arriving damaged.
    GloveNotPluggedIn
        The interface box answers ``eg``: no sensor glove plugged in.
    GloveDisconnected
        The port could not be opened, or vanished.
    GloveCommandError
        The glove refused a setting (e.g. a rate too fast for the line).

    See Also
    --------
    DG5Source : The same for a 5DT Data Glove 16.
    GloveEmulator : A glove on a pty, to test against.
    stream_calibrated : Calibrated angles from a source.

    Notes
    -----
    Frames are DataFrames whose columns are the layout's sensors and nothing
    else, so ``pipeline.transform(chunk)`` works directly. The index is the
    host's ``time.monotonic()`` when the read that completed the record
    returned; records completed by one read share it. The sample index, the
    glove timestamp and the status bits are in a second frame with the same
    index (``return_meta=True``), never in the sensor columns.

    Loss: records damaged on the line are dropped by the parser and counted
    (``counters.bytes_dropped``, ``records_dropped``). Records lost whole, as
    in a UART overrun, leave no trace in the framing; with ``timestamp=True``
    in stream mode the gaps in the glove's timestamp count them
    (``counters.samples_missed``).

    The source is a context manager; closing it stops the stream and releases
    the port, also after an error. Use one source per glove, from one thread;
    two gloves are two sources.

    Examples
    --------
    >>> from glove_estimators.io import CyberGloveSource, GloveEmulator
    >>> with GloveEmulator("cyberglove_18", time_scale=10) as glove, CyberGloveSource(glove.url) as source:
    ...     X, meta = source.read(5, return_meta=True)
    >>> X.shape, X.columns[0], X.index.name, list(meta.columns)
    ((5, 18), 'thumb_rotation', 'host_time', ['sample_index'])
    """

    _baudrate = cyberglove.BAUDRATE
    _glove_name = "CyberGlove"

    def __init__(self, url: str, layout=None, *, mode: str = "stream", rate_hz: float | None = None,
                 timestamp: bool = False, status: bool = False, timeout: float = 1.0, retries: int = 2,
                 serial_options: dict | None = None):
        if mode not in ("stream", "poll"):
            raise ValueError(f"mode must be 'stream' or 'poll', got {mode!r}")
        if rate_hz is not None:
            cyberglove.period_words(rate_hz)  # refuse an impossible rate before opening the port
        self.mode = mode
        self.rate_hz = rate_hz
        self.timestamp = bool(timestamp)
        self.status = bool(status)
        self._layout_override = layout
        self._replies: deque = deque()
        self._last_tick = self._tick_period = None
        self._parser = cyberglove.CyberGloveParser(synced=True)
        super().__init__(url, timeout=timeout, retries=retries, serial_options=serial_options)

    def _handshake(self) -> None:
        self._write(cyberglove.STOP_STREAMING)
        self._drain()
        self._port.reset_input_buffer()
        self.n_sensors = self.query("S")
        right_handed = self.query("R")
        self.info = self.query("i")
        self.layout = _pick_layout(self._layout_override, self.n_sensors, "right" if right_handed else "left",
                                   (CYBERGLOVE_18, CYBERGLOVE_22))
        self._parser.configure(n_sensors=self.n_sensors)
        self._set("D", cyberglove.timestamp_command(self.timestamp), f"timestamp {'on' if self.timestamp else 'off'}")
        self._parser.configure(timestamp=self.timestamp)
        self._set("U", cyberglove.status_command(self.status), f"status byte {'on' if self.status else 'off'}")
        self._parser.configure(status=self.status)
        if self.rate_hz is not None:
            self._set("T", cyberglove.period_command(self.rate_hz), f"a rate of {self.rate_hz:g} Hz")
        if self.mode == "stream":
            self._write(cyberglove.STREAM)
            self._streaming = True

    def query(self, letter: str):
        """Ask the glove a ``?`` query and return its value (int for ``S``/``R``, else text)."""
        self._check_open()
        reply = self._command(cyberglove.query_command(letter), "?" + letter, f"?{letter}",
                              lambda e: isinstance(e, cyberglove.QueryReply) and e.query == letter)
        return reply.value

    def _set(self, letter: str, command: bytes, meaning: str) -> None:
        self._command(command, letter, f"{letter} ({meaning})", lambda e: e == cyberglove.CommandEcho(letter))

    def _command(self, command: bytes, echo: str, description: str, matches):
        """Send ``command`` until a reply ``matches``; its error reply (echoed ``echo``) raises."""
        self._replies.clear()

        def reply():
            while self._replies:
                event = self._replies.popleft()
                if isinstance(event, cyberglove.GloveErrorReply) and event.command == echo:
                    raise GloveCommandError(f"the CyberGlove on {self.url!r} refused {description}: "
                                            f"error e{event.code} ({event.meaning})")
                if matches(event):
                    return event
            return None

        return self._wait_for(reply, f"no reply to {description}", lambda attempt: self._write(command))

    def flush(self) -> None:
        super().flush()
        self._last_tick = None  # the frames flushed were not missed

    def _request_frames(self, attempt: int) -> None:
        if self._streaming:
            if attempt:
                self._write(cyberglove.STREAM)  # a glove that was reset has stopped streaming
        else:
            self._write(cyberglove.SAMPLE)

    def _on_event(self, event) -> None:
        if isinstance(event, cyberglove.GloveErrorReply) and event.code == "g":
            raise GloveNotPluggedIn(f"the CyberGlove interface on {self.url!r} reports no glove plugged in "
                                    f"(error eg): plug the sensor glove into the box")
        self._replies.append(event)  # replies and other errors go to the command waiting for them

    def _count_missed(self, meta: dict) -> None:
        if not (self._streaming and self.timestamp):
            return
        ticks = meta["glove_timestamp"].astype(np.int64)
        if self._last_tick is not None:
            ticks = np.concatenate([[self._last_tick], ticks])
        self._last_tick = int(ticks[-1])
        steps = np.diff(ticks) % (1 << 32)  # the glove's counter wraps at 32 bits
        steps = steps[steps > 0]
        if not len(steps):
            return
        # The smallest step seen is one sample period: lost samples only lengthen steps.
        self._tick_period = min(self._tick_period or steps.min(), steps.min())
        self._samples_missed += int(np.maximum(np.rint(steps / self._tick_period) - 1, 0).sum())

    def _meta(self, frames: list[Frames]) -> dict:
        meta = super()._meta(frames)
        if self.timestamp:
            meta["glove_timestamp"] = np.concatenate([f.timestamp for f in frames])
        if self.status:
            status = np.concatenate([f.status for f in frames])
            for name, bit in (("plugged_in", cyberglove.STATUS_PLUGGED_IN),
                              ("wrist_switch", cyberglove.STATUS_WRIST_SWITCH), ("light", cyberglove.STATUS_LIGHT)):
                meta[name] = (status & bit) != 0
        return meta

    def _attrs(self) -> dict:
        return {**super()._attrs(), "mode": self.mode, "rate_hz": self.rate_hz}


class DG5Source(_SerialSource):
    """Read a 5DT Data Glove 16 over any line pyserial opens, as DataFrames of counts.

    The glove streams without being asked (19200 baud, 8N1). Opening the
    source waits for the first info packet, which gives the hand; frames that
    arrive meanwhile are kept.

    Parameters
    ----------
    url : str
        As for :class:`CyberGloveSource`.
    layout : str or GloveLayout, optional
        Default ``"5dt_16"`` with the hand from the info packet (right if no
        info packet arrives within ``timeout`` while frames do).
    timeout : float, default=1.0
        Seconds without a packet before :class:`GloveTimeout` (after the retries).
    retries : int, default=2
        Further waits before giving up.
    serial_options : dict, optional
        Extra keyword arguments for ``serial_for_url``.

    Attributes
    ----------
    layout : GloveLayout
    info : Info or None
        The last info packet.
    counters : SourceCounters

    See Also
    --------
    CyberGloveSource : Reading, metadata and errors work the same way.

    Examples
    --------
    >>> from glove_estimators.io import DG5Source, GloveEmulator
    >>> with GloveEmulator("5dt_16", time_scale=10) as glove, DG5Source(glove.url) as source:
    ...     X = source.read(3)
    >>> X.shape, source.layout.handedness
    ((3, 16), 'right')
    """

    _baudrate = dg5.BAUDRATE
    _glove_name = "5DT Data Glove"

    def __init__(self, url: str, layout=None, *, timeout: float = 1.0, retries: int = 2,
                 serial_options: dict | None = None):
        self._layout_override = layout
        self.info = None
        self._parser = dg5.DG5Parser()
        super().__init__(url, timeout=timeout, retries=retries, serial_options=serial_options)

    def _handshake(self) -> None:
        self._port.reset_input_buffer()
        self._parser.discard_pending()  # the line is joined mid-stream
        self._wait_for(lambda: self._n_buffered or self.info, "no packet arrived")
        deadline = time.monotonic() + self.timeout
        while self.info is None and time.monotonic() < deadline:
            self._receive(deadline - time.monotonic())
        handedness = self.info.handedness if self.info else "right"
        self.layout = _pick_layout(self._layout_override, dg5.N_VALUES, handedness, (DG5_16,))
        self._streaming = False  # nothing to stop: the glove streams on its own

    def _on_event(self, event) -> None:
        if isinstance(event, dg5.Info):
            self.info = event


class CyberGlove3Source(_SerialSource):
    """Read a CyberGlove III streaming over USB, as DataFrames of 12-bit counts.

    Opening the source writes ``1eu`` (enable USB streaming) and ``1S``
    (start the stream), nothing else unless asked, and waits for no reply:
    the glove sends none that anyone has documented. If no frame arrives
    within ``timeout``, ``1S`` is sent again (``retries`` times). Closing it
    sends ``^c`` and the byte 0x03 (which of the two stops the glove is
    unconfirmed). The framing is that of
    :class:`~glove_estimators.io.protocols.CyberGlove3Parser`, with its
    sources and open questions in :doc:`/protocols`.

    Parameters
    ----------
    url : str
        As for :class:`CyberGloveSource`; a USB glove appears as a serial port.
    layout : str or GloveLayout, default="cyberglove3_22"
        A name takes ``hand``; a :class:`GloveLayout` (of 22 sensors) is used as given.
    hand : {"right", "left"}, default="right"
        The glove's hand: the stream does not say it.
    rate_hz : float, optional
        Send the ``t`` command for this rate before ``1S``; default: send none.
    interrupt_first : bool, default=False
        Send 0x03 before ``1eu``, to stop a stream left running.
    timeout : float, default=1.0
        Seconds without a frame before ``1S`` is resent; make it longer than
        two sample periods, since a frame is confirmed by the next one.
    retries : int, default=2
        ``1S`` resends before :class:`GloveTimeout`.
    serial_options : dict, optional
        Extra keyword arguments for ``serial_for_url`` (default 115200 baud, 8N1).

    Attributes
    ----------
    layout : GloveLayout
    counters : SourceCounters
        As for :class:`CyberGloveSource`, with ``sensor_errors``: frames dropped
        for a value of 0 or above 4095.

    See Also
    --------
    CyberGloveSource : Reading, metadata and errors work the same way.
    source_for_layout : The source class for a layout name.

    Notes
    -----
    A frame is handed out when the next frame's sync confirms it, one frame
    period after its last byte. The metadata frame (``return_meta=True``)
    holds ``sample_index`` and the glove's timestamp as ``glove_seconds``
    (from ``HH:MM:SS``), ``glove_sample`` and ``glove_multiplier``.

    Examples
    --------
    >>> from glove_estimators.io import CyberGlove3Source, GloveEmulator
    >>> with GloveEmulator("cyberglove3_22", time_scale=10) as glove, CyberGlove3Source(glove.url) as source:
    ...     X, meta = source.read(5, return_meta=True)
    >>> X.shape, X.attrs["layout"], list(meta.columns)
    ((5, 22), 'cyberglove3_22', ['sample_index', 'glove_seconds', 'glove_sample', 'glove_multiplier'])
    """

    _baudrate = cyberglove.BAUDRATE
    _glove_name = "CyberGlove III"
    _stop_command = cyberglove3.USB_CLOSE_COMMANDS
    _timestamp_dtype = cyberglove3.TIMESTAMP_DTYPE

    def __init__(self, url: str, layout=None, *, hand: str = "right", rate_hz: float | None = None,
                 interrupt_first: bool = False, timeout: float = 1.0, retries: int = 2,
                 serial_options: dict | None = None):
        if hand not in ("right", "left"):
            raise ValueError(f"hand must be 'right' or 'left', got {hand!r}")
        self._start_commands = cyberglove3.usb_open_commands(interrupt_first)
        if rate_hz is not None:  # refuses an impossible rate before the port opens
            rate_command = cyberglove3.sample_rate_command(rate_hz)
            start = len(cyberglove3.START_USB_STREAMING)
            self._start_commands = self._start_commands[:-start] + rate_command + self._start_commands[-start:]
        self.rate_hz = rate_hz
        self.layout = _pick_layout("cyberglove3_22" if layout is None else layout, cyberglove3.N_SENSORS, hand, ())
        self.n_sensors = cyberglove3.N_SENSORS
        self._parser = cyberglove3.CyberGlove3Parser()
        super().__init__(url, timeout=timeout, retries=retries, serial_options=serial_options)

    def _handshake(self) -> None:
        self._write(self._start_commands)
        self._streaming = True

    def _request_frames(self, attempt: int) -> None:
        if attempt:
            self._write(cyberglove3.START_USB_STREAMING)  # a glove that missed 1S, or was reset

    @property
    def counters(self) -> SourceCounters:
        return dataclasses.replace(super().counters, sensor_errors=self._parser.sensor_errors)

    def _meta(self, frames: list[Frames]) -> dict:
        meta = super()._meta(frames)
        stamps = np.concatenate([f.timestamp for f in frames])
        meta.update({f"glove_{field}": stamps[field] for field in cyberglove3.TIMESTAMP_DTYPE.names})
        return meta

    def _attrs(self) -> dict:
        return {**super()._attrs(), "rate_hz": self.rate_hz}


#: The source class that reads each built-in layout's glove.
_SOURCES = {"cyberglove_18": CyberGloveSource, "cyberglove_22": CyberGloveSource,
            "cyberglove3_22": CyberGlove3Source, "5dt_16": DG5Source}


def source_for_layout(layout) -> type[_SerialSource]:
    """The source class that reads a layout's glove.

    Parameters
    ----------
    layout : str or GloveLayout
        ``"cyberglove_18"`` or ``"cyberglove_22"`` (:class:`CyberGloveSource`),
        ``"cyberglove3_22"`` (:class:`CyberGlove3Source`), ``"5dt_16"``
        (:class:`DG5Source`); a :class:`GloveLayout` by its name.

    Examples
    --------
    >>> source_for_layout("cyberglove3_22").__name__, source_for_layout("5dt_16").__name__
    ('CyberGlove3Source', 'DG5Source')
    """
    name = layout.name if isinstance(layout, GloveLayout) else layout
    try:
        return _SOURCES[name]
    except (KeyError, TypeError):
        raise ValueError(f"no glove source reads layout {layout!r}; choose one of {', '.join(_SOURCES)}") from None
