"""Hand and glove models: glove layouts, the kinematic hand, static constraints."""

from ._layouts import (
    CYBERGLOVE_18, CYBERGLOVE_22, DG5_16, FINGERS, LAYOUTS, PAIRS,
    GloveLayout, Sensor, get_layout, layout_for_columns, layout_for_width,
)

__all__ = [
    "CYBERGLOVE_18", "CYBERGLOVE_22", "DG5_16", "FINGERS", "LAYOUTS", "PAIRS",
    "GloveLayout", "Sensor", "get_layout", "layout_for_columns", "layout_for_width",
]
