"""Find every public estimator of the package, so the common tests cover a new one on the day it is added."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

from sklearn.base import BaseEstimator


def all_estimators():
    """Every public, concrete estimator class of ``glove_estimators``.

    Classes whose name starts with ``Base`` or ``_`` are abstract scaffolding
    and left out.

    Returns
    -------
    list of (str, type)
        Sorted by name.

    Examples
    --------
    >>> from glove_estimators.utils import all_estimators
    >>> [name for name, _ in all_estimators()][:2]
    ['IsosurfaceAbductionCalibrator', 'LinearAbductionCalibrator']
    """
    import glove_estimators

    found = {}
    for module_info in pkgutil.walk_packages(glove_estimators.__path__, "glove_estimators."):
        if ".tests" in module_info.name or module_info.name.endswith(("__main__", ".cli")):
            continue
        try:
            module = importlib.import_module(module_info.name)
        except ModuleNotFoundError as error:
            if (error.name or "").startswith("glove_estimators"):
                raise
            continue  # a module of an optional extra that is not installed (numba's kernel) holds no estimator
        for name, cls in inspect.getmembers(module, inspect.isclass):
            if (issubclass(cls, BaseEstimator) and cls.__module__.startswith("glove_estimators")
                    and not name.startswith(("Base", "_")) and not inspect.isabstract(cls)):
                found[name] = cls
    return sorted(found.items())
