"""The serial line: a wire clock that paces bytes at the baud rate, and a UART that overruns."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

#: Bits per byte on an 8N1 line: start bit, 8 data bits, stop bit.
BITS_PER_BYTE = 10
# The most wire time a late tick may catch up in one burst: a longer catch-up
# would hand the reader a burst no real line produces.
MAX_CATCH_UP = 0.010


@dataclass
class _Outgoing:
    data: bytes
    sequence: int | None = None
    sent: int = 0
    deliver: bool | None = None  # decided when its first byte goes out


class Line:
    """What the glove has queued for the reader, sent on a wire clock through a transport.

    Byte ``i`` of the queue leaves at ``line_time + i / byte_rate``. Before
    the first byte of a record goes out, the reader's unread bytes are asked
    (``link.unread()``); if the record would not fit in ``receive_buffer``
    it is lost whole, its wire time still passing (an overrun).

    Parameters
    ----------
    byte_rate : float
        Bytes per wall-clock second.
    receive_buffer : int
        Bytes the reader may leave unread before an overrun.
    """

    def __init__(self, byte_rate: float, receive_buffer: int):
        self.byte_rate = byte_rate
        self.receive_buffer = receive_buffer
        self.link = None
        self.time = 0.0
        self.bytes_written = 0
        self.bytes_overrun = 0
        self._queue: deque[_Outgoing] = deque()
        self._backlog = b""

    @property
    def busy(self) -> bool:
        """Whether bytes wait to go out."""
        return bool(self._queue or self._backlog)

    def idle_until(self, now: float) -> None:
        """The line has been silent until ``now``: silence saves no capacity."""
        self.time = now

    def enqueue(self, data: bytes, at: float, sequence: int | None = None) -> None:
        """Queue ``data`` (record ``sequence``, if it is one) to go out from ``at`` on."""
        if not self.busy:
            self.time = max(self.time, at)
        self._queue.append(_Outgoing(data, sequence))

    def transmit(self, now: float) -> tuple[list[int], list[int]]:
        """Send what the wire carries by ``now``; the records finished and those overrun."""
        self.time = max(self.time, now - MAX_CATCH_UP)
        budget = int((now - self.time) * self.byte_rate)
        finished, overrun = [], []
        if self._backlog:
            # The transport refused bytes last time (a socket reader not reading): they go first.
            written = self.link.write(self._backlog)
            self._backlog = self._backlog[written:]
            self.bytes_written += written
            if self._backlog:
                return finished, overrun
        out = bytearray()
        unread = None
        sent = 0
        while self._queue and sent < budget:
            item = self._queue[0]
            if item.deliver is None:
                if unread is None:
                    unread = self.link.unread()
                item.deliver = unread is None or unread + len(out) + len(item.data) <= self.receive_buffer
                if not item.deliver:
                    self.bytes_overrun += len(item.data)
                    if item.sequence is not None:
                        overrun.append(item.sequence)
            n_bytes = min(budget - sent, len(item.data) - item.sent)
            if item.deliver:
                out += item.data[item.sent:item.sent + n_bytes]
            item.sent += n_bytes
            sent += n_bytes
            if item.sent == len(item.data):
                self._queue.popleft()
                if item.deliver and item.sequence is not None:
                    finished.append(item.sequence)
        self.time += sent / self.byte_rate
        if out:
            written = self.link.write(bytes(out))
            self._backlog = bytes(out[written:])
            self.bytes_written += written
        return finished, overrun
