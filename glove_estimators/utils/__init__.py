"""Utilities: estimator discovery and the shared test instances."""

from ._discovery import all_estimators

__all__ = ["all_estimators"]
