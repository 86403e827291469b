"""Collection of the package's doctests (``testpaths`` includes ``glove_estimators``)."""

from glove_estimators.maths import numba_available

# The compiled look-up kernel imports numba, an optional extra (``fast``); without it the
# module cannot be imported, and it has no doctests to lose.
collect_ignore = [] if numba_available() else ["glove_estimators/maths/_lut_numba.py"]
