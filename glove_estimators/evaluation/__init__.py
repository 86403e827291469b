"""Evaluation: coupling analysis, scorers, splitters and method comparison."""

from ._coupling import (
    PAPER_TABLES, WORKSPACE_POSTURES, coupling_statistics, coupling_table, paper_coupling_comparison,
    sensor_workspace,
)

__all__ = [
    "PAPER_TABLES", "WORKSPACE_POSTURES", "coupling_statistics", "coupling_table",
    "paper_coupling_comparison", "sensor_workspace",
]
