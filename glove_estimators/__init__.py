"""glove_estimators: visual-fidelity dataglove calibration as scikit-learn estimators.

Implements Kahlesz, Zachmann and Klein, *Visual-fidelity dataglove
calibration* (CGI 2004) and the two baselines it compares against. The
subpackages hold the parts; the names users need most are re-exported here.
"""

from ._persistence import CalibrationFileError, load, save
from ._version import __version__
from .calibrators import (
    CalibrationError, IsosurfaceAbductionCalibrator, LinearAbductionCalibrator, LinearFlexCalibrator,
    RegressionCalibrator, comparison_pipelines, make_calibration_pipeline, rezero, transform_in_chunks,
)
from .hand import CYBERGLOVE_18, CYBERGLOVE_22, DG5_16, GloveLayout, HandModel, Sensor, get_layout
from .io import (
    CyberGloveSource, DG5Source, GloveDisconnected, GloveEmulator, GloveError, GloveNotPluggedIn, GloveTimeout,
    LiveCalibrator, MotionStep, record_session, stream_calibrated,
)
from .recordings import (
    LabelError, Recording, RecordingError, check_labels, read_recording, read_vendor_log, write_recording,
)
from .simulation import GloveSimulator, simulate_session

__all__ = [
    "__version__",
    # calibrators
    "CalibrationError", "IsosurfaceAbductionCalibrator", "LinearAbductionCalibrator", "LinearFlexCalibrator",
    "RegressionCalibrator", "comparison_pipelines", "make_calibration_pipeline", "rezero",
    "transform_in_chunks",
    # deployment
    "CalibrationFileError", "load", "save",
    # hand and glove models
    "CYBERGLOVE_18", "CYBERGLOVE_22", "DG5_16", "GloveLayout", "HandModel", "Sensor", "get_layout",
    # serial I/O
    "CyberGloveSource", "DG5Source", "GloveDisconnected", "GloveEmulator", "GloveError", "GloveNotPluggedIn",
    "GloveTimeout", "LiveCalibrator", "MotionStep", "record_session", "stream_calibrated",
    # recordings
    "LabelError", "Recording", "RecordingError", "check_labels", "read_recording", "read_vendor_log",
    "write_recording",
    # simulation
    "GloveSimulator", "simulate_session",
]
