"""Deployment files: skops round trips, trusted types only, clear errors for damaged files."""

import json
import pickle
import warnings
import zipfile

import numpy as np
import pytest
import skops.io as sio

from glove_estimators import CalibrationFileError, comparison_pipelines, load, save
from glove_estimators._persistence import TRUSTED_ESTIMATORS
from glove_estimators.utils import all_estimators


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=4, n_repetitions=1)


@pytest.fixture(scope="module")
def fitted(session):
    X, y = session
    return {name: pipe.fit(X, y) for name, pipe in comparison_pipelines(lut_resolution=16).items()}


@pytest.mark.parametrize("method", ["linear", "regression", "isosurface"])
def test_round_trip_is_bit_identical(tmp_path, session, fitted, method):
    X, _ = session
    path = save(fitted[method], tmp_path / f"{method}.skops", metadata={"cv_score": -1.25, "glove_model": "sim"})
    loaded, info = load(path, return_metadata=True)
    expected = fitted[method].transform(X)
    got = loaded.transform(X)
    assert list(got.columns) == list(expected.columns)
    assert np.array_equal(got.to_numpy(), expected.to_numpy())
    assert info["cv_score"] == -1.25 and info["glove_model"] == "sim"
    assert info["layout"] == "cyberglove_22"
    assert {"library_version", "sklearn_version", "saved_at"} <= set(info)


def test_plain_pickle_also_round_trips(session, fitted):
    X, _ = session
    again = pickle.loads(pickle.dumps(fitted["isosurface"]))
    assert np.array_equal(again.transform(X).to_numpy(), fitted["isosurface"].transform(X).to_numpy())


def test_trusted_list_covers_every_estimator_of_the_package():
    names = {f"{cls.__module__}.{cls.__name__}" for _, cls in all_estimators()}
    assert names == set(TRUSTED_ESTIMATORS)


def test_an_untrusted_type_is_refused_by_name(tmp_path):
    from sklearn.preprocessing import FunctionTransformer

    # A FunctionTransformer wrapping an arbitrary function is the classic way to smuggle code in.
    path = tmp_path / "evil.skops"
    sio.dump({"format": "glove_estimators calibration", "format_version": 1, "metadata": "{}",
              "estimator": FunctionTransformer(func=print)}, path)
    with pytest.raises(CalibrationFileError, match="untrusted type.*print"):
        load(path)


def test_truncated_and_corrupt_files_give_clear_errors(tmp_path, fitted):
    path = save(fitted["linear"], tmp_path / "ok.skops")
    data = path.read_bytes()
    truncated = tmp_path / "truncated.skops"
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(CalibrationFileError, match="truncated|damaged"):
        load(truncated)
    garbage = tmp_path / "garbage.skops"
    garbage.write_bytes(b"not a zip file at all")
    with pytest.raises(CalibrationFileError, match="corrupt or truncated"):
        load(garbage)
    with pytest.raises(CalibrationFileError, match="no such calibration file"):
        load(tmp_path / "missing.skops")


def test_a_foreign_skops_file_is_refused(tmp_path):
    path = tmp_path / "other.skops"
    sio.dump({"weights": np.arange(3)}, path)
    with pytest.raises(CalibrationFileError, match="not a glove_estimators calibration"):
        load(path)


def test_loading_a_file_from_another_version_warns(tmp_path, fitted):
    path = save(fitted["linear"], tmp_path / "old.skops", metadata={"library_version": "0.0.1"})
    with pytest.warns(UserWarning, match="0.0.1"):
        load(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load(save(fitted["linear"], tmp_path / "current.skops"))


def test_unfitted_and_unserialisable_metadata_are_refused(tmp_path, fitted):
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError):
        save(comparison_pipelines()["linear"], tmp_path / "unfitted.skops")
    with pytest.raises(TypeError, match="JSON"):
        save(fitted["linear"], tmp_path / "bad.skops", metadata={"when": object()})


def test_the_file_is_a_zip_holding_no_pickle(tmp_path, fitted):
    path = save(fitted["isosurface"], tmp_path / "iso.skops")
    with zipfile.ZipFile(path) as archive:
        schema = json.loads(archive.read("schema.json"))
    assert "pickle" not in json.dumps(schema).lower()
