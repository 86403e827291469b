"""sklearn's own estimator suite over every estimator of the package (the imbalanced-learn pattern)."""

import numpy as np
import pytest
from sklearn.utils import estimator_checks as ec
from sklearn.utils.estimator_checks import parametrize_with_checks

from glove_estimators.utils import all_estimators
from glove_estimators.utils._test_common import EXPECTED_FAILED_CHECKS, expected_failed_checks, make_test_instance

ESTIMATORS = [make_test_instance(cls) for _, cls in all_estimators()]
#: The checks sklearn's default generator leaves out but its own test_common.py runs.
EXTRA_CHECKS = [
    ec.check_set_output_transform, ec.check_set_output_transform_pandas, ec.check_global_output_transform_pandas,
    ec.check_transformer_get_feature_names_out, ec.check_transformer_get_feature_names_out_pandas,
    ec.check_get_feature_names_out_error, ec.check_param_validation, ec.check_dataframe_column_names_consistency,
]


def test_discovery_finds_every_calibrator_and_no_base_class():
    names = [name for name, _ in all_estimators()]
    assert names == sorted(["IsosurfaceAbductionCalibrator", "LinearAbductionCalibrator", "LinearFlexCalibrator",
                            "LinearMapCalibrator",
                            "RegressionCalibrator", "ThumbContactCalibrator"])
    assert not any(name.startswith("Base") for name in names)


def test_every_expected_failure_has_a_reason_and_a_known_estimator():
    names = {name for name, _ in all_estimators()}
    assert set(EXPECTED_FAILED_CHECKS) <= names
    for checks in EXPECTED_FAILED_CHECKS.values():
        assert all(isinstance(reason, str) and len(reason) > 20 for reason in checks.values())


@pytest.mark.parametrize("estimator", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_common_instance_owns_a_column_of_random_data(estimator):
    # A calibrator that owned nothing would pass the suite while testing nothing.
    X = np.random.default_rng(0).uniform(0, 200, (50, 4))
    if estimator.__sklearn_tags__().target_tags.required:
        columns = estimator._owned_columns(X.shape[1])
    else:
        columns = estimator.fit(X)._owned_columns(X.shape[1])
        out = estimator.transform(X)
        assert not np.allclose(out[:, 0], X[:, 0]) and np.array_equal(out[:, 1:], X[:, 1:])
    assert [c.position for c in columns] == [0]


@parametrize_with_checks(ESTIMATORS, expected_failed_checks=expected_failed_checks, xfail_strict=True)
def test_sklearn_compatible_estimator(estimator, check):
    if getattr(check, "func", check).__name__ not in expected_failed_checks(estimator):
        check(estimator)
        return
    # A strict expected failure: pytest formats its traceback, unshown, re-parsing sklearn's 5,000-line checks
    # module for each of its frames (0.4 s a check). Raised from this frame alone, it still has to fail.
    try:
        check(estimator)
    except Exception as error:
        raise error.with_traceback(None) from None


@pytest.mark.parametrize("estimator", ESTIMATORS, ids=lambda e: type(e).__name__)
@pytest.mark.parametrize("check", EXTRA_CHECKS, ids=lambda c: c.__name__)
def test_sklearn_extra_checks(estimator, check):
    name = type(estimator).__name__
    if check.__name__ in expected_failed_checks(estimator):
        # Expected to fail for the reason recorded in EXPECTED_FAILED_CHECKS: prove that it still does.
        with pytest.raises(Exception, match="labelled calibration motions|requires y"):
            check(name, estimator)
    else:
        check(name, estimator)
