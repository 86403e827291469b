"""Recordings: the label contract, CSV + JSON sidecar files, vendor capture logs."""

from ._labels import (
    FINGER_MOTIONS, LABEL_COLUMNS, MOTIONS, PAIR_MOTIONS, TRUE_PREFIX, WEDGE_MOTIONS,
    ZERO_MOTIONS, LabelError, check_labels, has_labels, nominal_angles, select,
)

__all__ = [
    "FINGER_MOTIONS", "LABEL_COLUMNS", "MOTIONS", "PAIR_MOTIONS", "TRUE_PREFIX",
    "WEDGE_MOTIONS", "ZERO_MOTIONS", "LabelError", "check_labels", "has_labels",
    "nominal_angles", "select",
]
