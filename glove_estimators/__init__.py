"""glove_estimators: visual-fidelity dataglove calibration as scikit-learn estimators.

Implements Kahlesz, Zachmann and Klein, *Visual-fidelity dataglove
calibration* (CGI 2004) and the two baselines it compares against.
"""

from ._version import __version__
from ._persistence import CalibrationFileError, load, save
from .hand import CYBERGLOVE_18, CYBERGLOVE_22, DG5_16, GloveLayout, Sensor, get_layout
from .recordings import LabelError, check_labels
from .hand import HandModel
from .simulation import GloveSimulator, simulate_session
from .calibrators import CalibrationError, IsosurfaceAbductionCalibrator, LinearAbductionCalibrator, LinearFlexCalibrator, RegressionCalibrator
from .calibrators import comparison_pipelines, make_calibration_pipeline

__all__ = [
    "__version__", "CalibrationFileError", "load", "save",
    "CYBERGLOVE_18", "CYBERGLOVE_22", "DG5_16", "GloveLayout", "Sensor", "get_layout",
    "LabelError", "check_labels", "HandModel", "GloveSimulator", "simulate_session",
    "CalibrationError", "IsosurfaceAbductionCalibrator", "LinearAbductionCalibrator", "LinearFlexCalibrator", "RegressionCalibrator",
    "comparison_pipelines", "make_calibration_pipeline",
]
