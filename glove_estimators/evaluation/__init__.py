"""Evaluation: coupling analysis, scorers, cross-validation over repetitions and method comparison."""

from ._coupling import (
    PAPER_TABLES, WORKSPACE_POSTURES, coupling_statistics, coupling_table, paper_coupling_comparison,
    sensor_workspace,
)
from ._model_selection import CALIBRATION_MOTIONS, FoldError, RepetitionSplit, compare
from ._scoring import (
    SCORERS, CalibrationScorer, abduction_errors, calibrated_frame, error_statistics, get_scorer,
    get_scorer_names, make_scorers, pooled_rmse, reference_angles, signed_abduction_error,
)

__all__ = [
    "PAPER_TABLES", "WORKSPACE_POSTURES", "coupling_statistics", "coupling_table",
    "paper_coupling_comparison", "sensor_workspace",
    "CALIBRATION_MOTIONS", "FoldError", "RepetitionSplit", "compare",
    "SCORERS", "CalibrationScorer", "abduction_errors", "calibrated_frame", "error_statistics", "get_scorer",
    "get_scorer_names", "make_scorers", "pooled_rmse", "reference_angles", "signed_abduction_error",
]
