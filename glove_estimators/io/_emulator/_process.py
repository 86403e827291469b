"""The child-process mode: a GloveEmulator in a ``multiprocessing`` manager's server process."""

from __future__ import annotations

import multiprocessing
from multiprocessing.managers import BaseManager, BaseProxy

#: What the parent may call on the child's emulator; properties are read through ``__getattribute__``.
EXPOSED = ("start", "start_socket", "stop", "set_frames", "stall", "hang_up", "unplug", "plug_in",
           "damaged_sequences", "__getattribute__")


class _EmulatorProxy(BaseProxy):
    # No generated methods: a generated __getattribute__ would shadow the proxy's own.
    _exposed_ = EXPOSED


class _EmulatorManager(BaseManager):
    pass


def serve(factory) -> None:
    """Make ``factory(**settings)`` (the GloveEmulator class) what the child process builds."""
    _EmulatorManager.register("GloveEmulator", callable=factory, proxytype=_EmulatorProxy)


class ChildEmulator:
    """A GloveEmulator running in a child process, and the calls that reach it."""

    def __init__(self, settings: dict):
        # spawn, not fork: a forked copy of a threaded process can inherit held locks
        self._manager = _EmulatorManager(ctx=multiprocessing.get_context("spawn"))
        self._manager.start()
        self._remote = self._manager.GloveEmulator(**settings)

    def call(self, name: str, args: tuple = ()):
        """Call the method ``name`` of the child's emulator; its exceptions are raised here."""
        return self._remote._callmethod(name, args)

    def get(self, name: str):
        """Read the attribute ``name`` of the child's emulator."""
        return self._remote._callmethod("__getattribute__", (name,))

    def stop(self) -> None:
        try:
            self.call("stop")
        except (EOFError, OSError):
            pass  # the child has already gone
        self._remote = None
        self._manager.shutdown()
