"""Lazy package namespaces (PEP 562): a package's public name is imported from its module on first use."""

import importlib
import sys


def lazy_namespace(package: str, exports: dict[str, str], subpackages: tuple[str, ...] = ()):
    """The ``__getattr__`` and ``__dir__`` of the lazy package ``package``.

    ``exports`` maps each public name to the module, relative to ``package``, that defines it; ``subpackages``
    are the child modules reachable as attributes. A name found once is stored in the package's namespace,
    so that later look-ups skip ``__getattr__``.

    Examples
    --------
    >>> import glove_estimators.io
    >>> glove_estimators.io.__getattr__("GloveEmulator").__module__
    'glove_estimators.io._emulator._glove'
    """

    def __getattr__(name):
        if name in exports:
            value = getattr(importlib.import_module(f".{exports[name]}", package), name)
        elif name in subpackages:
            value = importlib.import_module(f".{name}", package)
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        setattr(sys.modules[package], name, value)
        return value

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(exports) | set(subpackages))

    return __getattr__, __dir__
