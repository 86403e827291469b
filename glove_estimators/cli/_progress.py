"""A small progress bar for the terminal: no dependency, quiet when stderr is not a terminal."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """``with ProgressBar(total, "calibrating") as bar: bar.update(n)``.

    On a terminal it redraws one line; elsewhere (a log, CI) it prints a line
    at every tenth of the way, so logs stay short.
    """

    def __init__(self, total, label, unit="frames", stream=None, width=30):
        self.total, self.label, self.unit, self.width = max(int(total), 1), label, unit, width
        self.stream = stream or sys.stderr
        self.done, self._last_tenth, self._start = 0, -1, time.monotonic()
        self._tty = getattr(self.stream, "isatty", lambda: False)()

    def __enter__(self):
        self._draw()
        return self

    def __exit__(self, *exc):
        if self._tty:
            self.stream.write("\n")
        self.stream.flush()

    def update(self, n=1):
        self.done = min(self.done + n, self.total)
        self._draw()

    def _draw(self):
        fraction = self.done / self.total
        if self._tty:
            filled = int(round(fraction * self.width))
            bar = "#" * filled + "-" * (self.width - filled)
            self.stream.write(f"\r{self.label} [{bar}] {fraction:4.0%} {self.done}/{self.total} {self.unit}")
            self.stream.flush()
        elif int(fraction * 10) != self._last_tenth:
            self._last_tenth = int(fraction * 10)
            elapsed = time.monotonic() - self._start
            self.stream.write(f"{self.label}: {fraction:4.0%} ({self.done}/{self.total} {self.unit}, {elapsed:.1f} s)\n")
            self.stream.flush()
