"""One output rule for every calibration: named columns out when named columns came in; set_output decides else."""

import numpy as np
import pandas as pd
import pytest
import sklearn
from sklearn.pipeline import make_pipeline

from glove_estimators import (
    IsosurfaceAbductionCalibrator, LinearAbductionCalibrator, LinearFlexCalibrator, RegressionCalibrator,
    comparison_pipelines,
)


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=4, n_repetitions=1)


def _single(cls):
    return cls(lut_resolution=16) if cls is IsosurfaceAbductionCalibrator else cls()


def _calibrations():
    """Each kind the rule covers: a single calibrator, a plain make_pipeline, each comparison pipeline."""
    kinds = {f"single {cls.__name__}": (lambda cls=cls: _single(cls)) for cls in
             (LinearFlexCalibrator, LinearAbductionCalibrator, RegressionCalibrator, IsosurfaceAbductionCalibrator)}
    kinds["make_pipeline"] = lambda: make_pipeline(IsosurfaceAbductionCalibrator(lut_resolution=16),
                                                   LinearFlexCalibrator())
    for name in comparison_pipelines(include_thumb=True):
        kinds[f"comparison {name}"] = lambda name=name: comparison_pipelines(lut_resolution=16,
                                                                             include_thumb=True)[name]
    return kinds


CALIBRATIONS = _calibrations()


@pytest.mark.parametrize("kind", CALIBRATIONS)
def test_a_dataframe_in_gives_the_same_columns_and_index_out(kind, session):
    X, y = session
    calibration = CALIBRATIONS[kind]().fit(X, y)
    out = calibration.transform(X.iloc[100:160])
    assert isinstance(out, pd.DataFrame)
    assert list(out.columns) == list(X.columns) and out.index.equals(X.index[100:160])


@pytest.mark.parametrize("kind", [k for k in CALIBRATIONS if k.startswith("single") or k == "make_pipeline"])
def test_an_array_in_gives_an_array_out_unless_set_output_asks(kind, session):
    X, y = session
    y = y.reset_index(drop=True)  # an array's rows are numbered, so the labels are too
    calibration = CALIBRATIONS[kind]().fit(X.to_numpy(), y)
    out = calibration.transform(X.to_numpy()[:50])
    assert isinstance(out, np.ndarray) and out.shape == (50, X.shape[1])
    if not kind.startswith("single"):
        return  # a later step finds no sensor in sklearn's x0, x1, ... names: give a pipeline named columns
    pandas = CALIBRATIONS[kind]().set_output(transform="pandas").fit(X.to_numpy(), y)
    named = pandas.transform(X.to_numpy()[:50])
    # sklearn's names for unnamed columns, as get_feature_names_out gives them
    assert isinstance(named, pd.DataFrame) and list(named.columns) == list(pandas.get_feature_names_out())
    np.testing.assert_allclose(named.to_numpy(), out)


@pytest.mark.parametrize("kind", CALIBRATIONS)
def test_set_output_default_gives_an_array_even_for_a_dataframe(kind, session):
    X, y = session
    calibration = CALIBRATIONS[kind]().set_output(transform="default").fit(X, y)
    out = calibration.transform(X.iloc[:40])
    assert isinstance(out, np.ndarray) and out.shape == (40, X.shape[1])


def test_sklearn_s_global_output_setting_is_followed(session):
    X, y = session
    calibration = LinearFlexCalibrator().fit(X, y)
    with sklearn.config_context(transform_output="pandas"):
        assert isinstance(calibration.transform(X.to_numpy()[:10]), pd.DataFrame)
    assert isinstance(calibration.transform(X.to_numpy()[:10]), np.ndarray)


def test_the_values_do_not_depend_on_the_container(session):
    X, y = session
    named = make_pipeline(IsosurfaceAbductionCalibrator(lut_resolution=16), LinearFlexCalibrator()).fit(X, y)
    plain = make_pipeline(IsosurfaceAbductionCalibrator(lut_resolution=16), LinearFlexCalibrator()).set_output(
        transform="default").fit(X, y)
    np.testing.assert_array_equal(named.transform(X).to_numpy(), plain.transform(X))
