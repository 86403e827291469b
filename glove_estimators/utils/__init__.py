"""Utilities: estimator discovery, pipeline steps and the shared test instances."""

from ._discovery import all_estimators
from .._pipeline import pipeline_steps

__all__ = ["all_estimators", "pipeline_steps"]
