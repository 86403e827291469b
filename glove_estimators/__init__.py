"""glove_estimators: visual-fidelity dataglove calibration as scikit-learn estimators.

Implements Kahlesz, Zachmann and Klein, *Visual-fidelity dataglove
calibration* (CGI 2004) and the two baselines it compares against. The
subpackages hold the parts; the names users need most are re-exported here.

The top level is lazy, like scikit-learn's: a name or subpackage is imported
on first use, so reading a recording does not pay for the estimators, scipy or
the serial stack.
"""

from ._lazy import lazy_namespace
from ._version import __version__

# Each re-exported name and the module that defines it; a new public name is one entry here.
_EXPORTS = {
    # calibrators
    "CalibrationError": "calibrators",
    "CalibrationWarning": "calibrators",
    "CountRangeWarning": "calibrators",
    "IsosurfaceAbductionCalibrator": "calibrators",
    "LinearAbductionCalibrator": "calibrators",
    "LinearFlexCalibrator": "calibrators",
    "LinearMapCalibrator": "calibrators",
    "ReadingError": "calibrators",
    "RegressionCalibrator": "calibrators",
    "ThumbContactCalibrator": "calibrators",
    "comparison_pipelines": "calibrators",
    "make_calibration_pipeline": "calibrators",
    "rezero": "calibrators",
    "transform_in_chunks": "calibrators",
    # deployment
    "CalibrationFileError": "_persistence",
    "load": "_persistence",
    "save": "_persistence",
    # other programs' calibration files
    "export_calibration": "interop",
    "import_calibration": "interop",
    # optional dependencies
    "MissingExtraError": "_extras",
    # hand poses for other tools
    "calibrated_pose": "evaluation",
    # hand and glove models
    "CYBERGLOVE_18": "hand",
    "CYBERGLOVE_22": "hand",
    "CYBERGLOVE3_22": "hand",
    "DG5_16": "hand",
    "GloveLayout": "hand",
    "HandModel": "hand",
    "HandPose": "hand",
    "KEYPOINT_NAMES": "hand",
    "Sensor": "hand",
    "get_layout": "hand",
    # serial I/O
    "CyberGlove3Source": "io",
    "CyberGloveSource": "io",
    "DG5Source": "io",
    "GloveDisconnected": "io",
    "GloveEmulator": "io",
    "GloveError": "io",
    "GloveNoisyLine": "io",
    "GloveNotPluggedIn": "io",
    "GlovePortError": "io",
    "GloveTimeout": "io",
    "LiveCalibrator": "io",
    "MotionStep": "io",
    "find_glove_port": "io",
    "record_session": "io",
    "source_for_layout": "io",
    "stream_calibrated": "io",
    "stream_to_lsl": "io",
    # recordings
    "LabelError": "recordings",
    "Recording": "recordings",
    "RecordingError": "recordings",
    "check_labels": "recordings",
    "read_recording": "recordings",
    "read_vendor_log": "recordings",
    "write_recording": "recordings",
    # simulation
    "GloveSimulator": "simulation",
    "simulate_session": "simulation",
}

#: The subpackages, reachable as attributes (``glove_estimators.plotting``) without an import statement.
_SUBPACKAGES = (
    "calibrators", "cli", "evaluation", "hand", "interop", "io", "maths", "plotting", "protocol", "recordings",
    "scale_out", "simulation", "utils",
)

__all__ = ["__version__", *_EXPORTS]


__getattr__, __dir__ = lazy_namespace(__name__, _EXPORTS, _SUBPACKAGES)
