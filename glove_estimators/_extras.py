"""Optional dependencies: import one, or say in one line which extra brings it."""

from __future__ import annotations

import importlib


class MissingExtraError(ImportError):
    """An optional dependency is not installed; the message names the ``pip install`` that brings it."""


def import_extra(module: str, extra: str, purpose: str):
    """Import ``module``, or raise :class:`MissingExtraError` naming the extra that installs it.

    Parameters
    ----------
    module : str
        The module to import, such as ``"matplotlib.figure"``.
    extra : str
        The extra of ``glove_estimators`` that depends on it, such as ``"plot"``.
    purpose : str
        What needs it, in a few words (``"figures"``), for the message.

    Examples
    --------
    >>> import_extra("json", extra="none", purpose="a test").__name__
    'json'
    >>> import_extra("no_such_module_here", extra="plot", purpose="figures")
    Traceback (most recent call last):
    ...
    glove_estimators._extras.MissingExtraError: figures need the optional dependency no_such_module_here: pip install 'glove_estimators[plot]'
    """
    try:
        return importlib.import_module(module)
    except ImportError as error:
        top = module.split(".")[0]
        raise MissingExtraError(
            f"{purpose} need the optional dependency {top}: pip install 'glove_estimators[{extra}]'") from error
