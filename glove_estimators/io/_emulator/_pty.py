"""The pseudo-terminal transport: the only module of the emulator that uses the POSIX terminal modules.

It imports them when a pty is opened, not at import time, so that every
module of the package imports on systems without them (Windows).
"""

from __future__ import annotations

import errno
import os
import struct


def bytes_unread(fd: int) -> int:
    """Bytes waiting in the terminal's input queue (FIONREAD)."""
    import fcntl
    import termios

    return struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD, b"\0\0\0\0"))[0]


class PtyLink:
    """The master side of a pseudo-terminal; the reader opens the slave path.

    The emulator keeps its own descriptor of the slave open, raw, to ask the
    kernel how many bytes the reader has left unread (FIONREAD on the slave
    counts the line discipline's buffer, the same whichever descriptor asks).
    """

    def __init__(self):
        import tty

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
        return bytes_unread(self._slave)

    def close(self) -> None:
        for fd in (self.master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass
