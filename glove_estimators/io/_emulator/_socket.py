"""The loopback TCP transport (``socket://``), for systems without pseudo-terminals."""

from __future__ import annotations

import socket


class SocketLink:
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
