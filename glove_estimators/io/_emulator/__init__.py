"""A glove emulator on a real pseudo-terminal (or ``socket://``): CyberGlove I/II and III, 5DT DG16.

It answers the gloves' commands, streams at a configurable rate, paces its
bytes at the simulated baud rate, overruns like a UART when the reader leaves
too much unread, and injects faults while logging which records they hit. It
is public API: users test their own setups against it without a glove.

One job per module: ``_models`` (the gloves as sans-I/O state machines),
``_frames`` (the counts they measure), ``_line`` (wire clock and overrun),
``_faults`` (fault injection and its log), ``_pty`` and ``_socket`` (the
transports), ``_process`` (the child-process mode), ``_testing`` (numbered
frames) and ``_glove`` (the public :class:`GloveEmulator`).
"""

from ._faults import FaultConfig, FaultEvent, apply_framing_fault
from ._glove import GloveEmulator
from ._testing import frame_numbers, numbered_frames

__all__ = ["FaultConfig", "FaultEvent", "GloveEmulator", "apply_framing_fault", "frame_numbers", "numbered_frames"]
