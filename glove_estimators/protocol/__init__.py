"""The calibration protocol and the label contract: the layer every other part reads.

The label contract says what a recording's ``y`` holds; the calibrators,
the simulator, the recordings and the serial recorder all read it from here,
so that there is one definition of it.
"""

from ._labels import (
    FINGER_MOTIONS, LABEL_COLUMNS, MOTIONS, PAIR_MOTIONS, TRUE_PREFIX, WEDGE_MOTIONS, ZERO_MOTIONS, LabelError,
    check_labels, has_labels, nominal_angles, select,
)

__all__ = [
    "FINGER_MOTIONS", "LABEL_COLUMNS", "MOTIONS", "PAIR_MOTIONS", "TRUE_PREFIX", "WEDGE_MOTIONS", "ZERO_MOTIONS",
    "LabelError", "check_labels", "has_labels", "nominal_angles", "select",
]
