"""Estimator discovery on an install without the optional extras."""

import subprocess
import sys


def test_all_estimators_without_numba_finds_every_calibrator():
    # sys.modules[name] = None makes any import of it fail, as on an install without the 'fast' extra.
    code = ("import sys; sys.modules['numba'] = None\n"
            "from glove_estimators.utils import all_estimators\n"
            "print(' '.join(name for name, _ in all_estimators()))")
    names = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert {"IsosurfaceAbductionCalibrator", "LinearAbductionCalibrator", "LinearFlexCalibrator",
            "RegressionCalibrator"} <= set(names)
