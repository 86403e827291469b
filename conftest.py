"""Collection of the package's doctests (``testpaths`` includes ``glove_estimators``)."""

import importlib.util

# The compiled look-up kernel imports numba, an optional extra (``fast``); without it the
# module cannot be imported, and it has no doctests to lose.
collect_ignore = [] if importlib.util.find_spec("numba") else ["glove_estimators/maths/_lut_numba.py"]
