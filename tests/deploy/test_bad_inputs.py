"""Damaged and foreign deployment files, each refused with a CalibrationFileError naming the file and the fault;
layouts, and files of format 1, that must keep loading."""

from __future__ import annotations

import dataclasses
import io
import json
import pickle
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import skops.io as sio
from numpy.testing import assert_array_equal
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler

from glove_estimators import (
    CYBERGLOVE_22, CalibrationFileError, GloveLayout, LinearFlexCalibrator, comparison_pipelines, get_layout, load,
    save,
)
from glove_estimators._persistence import FILE_FORMAT, FORMAT_VERSION

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=4, n_repetitions=1)


@pytest.fixture(scope="module")
def good(session, tmp_path_factory):
    """The bytes of a file save wrote, and the fitted calibrator in it."""
    X, y = session
    calibrator = LinearFlexCalibrator().fit(X, y)
    path = save(calibrator, tmp_path_factory.mktemp("good") / "good.skops")
    return path.read_bytes(), calibrator


# -- ways to spoil a file: each takes the good file's bytes and returns the bytes to write --

def _members(data):
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def _zip(members):
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        for name, content in members.items():
            archive.writestr(name, content)
    return buffer.getvalue()


def _with_schema(edit):
    def spoil(data):
        members = _members(data)
        schema = json.loads(members["schema.json"])
        edit(schema)
        members["schema.json"] = json.dumps(schema)
        return _zip(members)
    return spoil


def _set_entry(key, value):
    def edit(schema):
        schema["content"][key]["content"] = json.dumps(value)
    return edit


def _payload(obj):
    return lambda data: sio.dumps(obj)


def _header(**overrides):
    """A payload with our header and ``overrides``, around a fitted calibrator."""
    def build(data):
        X = np.random.default_rng(0).uniform(1, 254, (40, 22))
        payload = {"format": FILE_FORMAT, "format_version": FORMAT_VERSION, "metadata": "{}",
                   "estimator": LinearFlexCalibrator().fit(X)}
        payload.update(overrides)
        return sio.dumps({k: v for k, v in payload.items() if v is not _DROP})
    return build


_DROP = object()


def _drop_npy_member(data):
    members = _members(data)
    del members[next(name for name in members if name.endswith(".npy"))]
    return _zip(members)


def _garble_npy_member(data):
    members = _members(data)
    name = next(name for name in members if name.endswith(".npy"))
    members[name] = b"\x93NUMPY garbage" + bytes(range(40))
    return _zip(members)


def _rename_estimator_class(schema):
    schema["content"]["estimator"]["__class__"] = "FutureCalibrator"


def _newer_with_unknown_type(schema):
    _set_entry("format_version", FORMAT_VERSION + 1)(schema)
    _set_entry("metadata", json.dumps({"library_version": "7.3.0"}))(schema)
    _rename_estimator_class(schema)


fitted_scaler = StandardScaler().fit(np.arange(12.0).reshape(6, 2))

DAMAGED = [
    ("truncated", lambda d: d[: len(d) // 2], "corrupt or truncated"),
    ("truncated-to-10-bytes", lambda d: d[:10], "corrupt or truncated"),
    ("empty", lambda d: b"", "an empty file"),
    ("garbage", lambda d: b"not a zip file at all, just text\n" * 3, "corrupt or truncated"),
    ("pickled-int", lambda d: pickle.dumps(5), "a pickle file"),
    ("zip-with-other-members", lambda d: _zip({"readme.txt": b"hello"}), "holds no schema.json"),
    ("schema-not-json", lambda d: _zip({**_members(d), "schema.json": b"{not json"}), "corrupt or truncated"),
    ("schema-not-utf8", lambda d: _zip({**_members(d), "schema.json": b"\xff\xfe\xfa\x00{}"}), "not a readable"),
    ("schema-a-list", lambda d: _zip({**_members(d), "schema.json": b"[]"}), "damaged"),
    ("schema-wrong-shape", lambda d: _zip({**_members(d), "schema.json": b'{"__class__": "dict", "__module__": '
                                             b'"builtins", "__loader__": "DictNode", "content": 5}'}), "damaged"),
    ("schema-missing-keys", _with_schema(lambda s: s["content"]["estimator"].pop("__loader__")), "damaged"),
    ("array-member-missing", _drop_npy_member, "damaged"),
    ("array-member-garbled", _garble_npy_member, "damaged"),
    ("metadata-not-json", _with_schema(_set_entry("metadata", "{oops")), "metadata is not a JSON object"),
    ("metadata-a-list", _with_schema(_set_entry("metadata", "[1, 2]")), "metadata is not a JSON object"),
    ("version-a-string", _with_schema(_set_entry("format_version", "1")), "'1' is not a positive whole number"),
    ("version-zero", _with_schema(_set_entry("format_version", 0)), "0 is not a positive whole number"),
    ("version-missing", _header(format_version=_DROP), "names no format version"),
    ("unknown-class", _with_schema(_rename_estimator_class), "damaged"),
    ("newer-version", _with_schema(_set_entry("format_version", FORMAT_VERSION + 1)),
     f"format {FORMAT_VERSION + 1} is newer than"),
    ("newer-version-new-types", _with_schema(_newer_with_unknown_type), "upgrade glove_estimators to >= 7.3.0"),
    ("other-format", _header(format="someone else's calibration"), "not a glove_estimators calibration"),
    ("payload-an-int", _payload(5), "not a glove_estimators calibration"),
    ("payload-a-dict", _payload({"weights": np.arange(3)}), "not a glove_estimators calibration"),
    ("no-estimator", _header(estimator=_DROP), "holds no calibration"),
    ("a-standard-scaler", _header(estimator=fitted_scaler), "holds a sklearn StandardScaler, not a glove_estimators"),
    ("a-scaler-in-a-pipeline", _header(estimator=Pipeline([("scale", fitted_scaler)])),
     "its Pipeline holds a sklearn StandardScaler"),
    ("an-int-estimator", _header(estimator=5), "holds a builtins int"),
    ("unfitted", _header(estimator=LinearFlexCalibrator()), "its LinearFlexCalibrator is not fitted"),
    ("all-passthrough", _header(estimator=Pipeline([("a", "passthrough")])), "every step is 'passthrough'"),
    ("untrusted-function", _header(estimator=FunctionTransformer(func=print)), "untrusted type(s) builtins.print"),
]


@pytest.mark.parametrize("spoil, expected", [pytest.param(s, e, id=i) for i, s, e in DAMAGED])
def test_a_damaged_or_foreign_file_is_refused_naming_file_and_fault(tmp_path, good, spoil, expected):
    path = tmp_path / "calibration.skops"
    path.write_bytes(spoil(good[0]))
    with pytest.raises(CalibrationFileError) as error:
        load(path)
    message = str(error.value)
    assert message.startswith(f"{path}: ") and expected in message, message
    shown = error.value.__cause__ or (None if error.value.__suppress_context__ else error.value.__context__)
    assert shown is None, f"{type(shown).__name__} shows through"  # skops' own error stays inside


def test_a_newer_format_says_which_version_to_upgrade_to(tmp_path, good):
    path = tmp_path / "new.skops"
    path.write_bytes(_with_schema(_newer_with_unknown_type)(good[0]))
    with pytest.raises(CalibrationFileError, match=rf"format {FORMAT_VERSION + 1} is newer than this "
                                                   rf"glove_estimators .* reads \(format {FORMAT_VERSION}\); "
                                                   rf"upgrade glove_estimators to >= 7\.3\.0"):
        load(path)


@pytest.mark.parametrize("where, expected", [("missing.skops", "no such calibration file"),
                                             ("folder", "is a directory, not a calibration file")])
def test_missing_files_and_folders_are_refused(tmp_path, where, expected):
    (tmp_path / "folder").mkdir()
    with pytest.raises(CalibrationFileError, match=expected):
        load(tmp_path / where)


class _HomeMadeLayout(GloveLayout):
    """A layout type of the user's own: not on the trusted list."""


NOT_SAVED = [
    ("an-int", 5, TypeError, "it holds a builtins int"),
    ("a-standard-scaler", fitted_scaler, TypeError, "a sklearn StandardScaler, not a glove_estimators calibrator"),
    ("a-scaler-in-a-pipeline", Pipeline([("scale", fitted_scaler)]), TypeError, "its Pipeline holds a sklearn"),
    ("unfitted", LinearFlexCalibrator(), NotFittedError, "not fitted"),
]


@pytest.mark.parametrize("obj, kind, expected", [pytest.param(o, k, e, id=i) for i, o, k, e in NOT_SAVED])
def test_save_refuses_what_load_would_refuse(tmp_path, obj, kind, expected):
    path = tmp_path / "out.skops"
    with pytest.raises(kind, match=expected):
        save(obj, path)
    assert not path.exists() and not list(tmp_path.iterdir())


def test_save_refuses_a_calibration_holding_an_untrusted_type_and_writes_nothing(tmp_path, session):
    X, y = session
    layout = _HomeMadeLayout(**{f.name: getattr(CYBERGLOVE_22, f.name) for f in dataclasses.fields(GloveLayout)
                                if f.init})
    calibrator = LinearFlexCalibrator(layout=layout).fit(X, y)
    with pytest.raises(CalibrationFileError, match="not written, as load would refuse it: .*untrusted.*HomeMadeLayout"):
        save(calibrator, tmp_path / "out.skops")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("layout", [pytest.param(CYBERGLOVE_22, id="built-in"),
                                    pytest.param(dataclasses.replace(CYBERGLOVE_22, name="lab_glove",
                                                                     count_range=(0, 1023)), id="custom")])
def test_a_layout_object_as_parameter_round_trips(tmp_path, session, layout):
    X, y = session
    pipe = comparison_pipelines(lut_resolution=16)["isosurface"]
    pipe.set_params(isosurfaceabductioncalibrator__layout=layout, linearflexcalibrator__layout=layout)
    pipe.fit(X, y)
    loaded = load(save(pipe, tmp_path / "layout.skops"))
    assert loaded[0].layout == layout and loaded[0].layout._index == layout._index
    assert_array_equal(loaded.transform(X).to_numpy(), pipe.transform(X).to_numpy())


def test_a_format_1_file_loads_and_transforms_bit_for_bit():
    """The fixture was written by glove_estimators 0.1.0.dev0 (commit 3cb5d0d), before ``out_of_range`` existed."""
    path = DATA / "format1_isosurface.skops"
    assert b"out_of_range" not in path.read_bytes()  # so loading it exercises the defaults of newer parameters
    expected = np.load(DATA / "format1_isosurface_expected.npz")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".* was written with ", category=UserWarning)
        pipeline, info = load(path, return_metadata=True)
    assert info["layout"] == "cyberglove_22"
    assert [step.get_params()["out_of_range"] for _, step in pipeline.steps] == ["raise", "raise"]
    counts = pd.DataFrame(expected["counts"], columns=list(expected["columns"]))
    got = pipeline.transform(counts).to_numpy()
    assert got.dtype == expected["angles"].dtype and np.array_equal(got, expected["angles"])


def test_a_format_1_file_written_now_loads_the_same(tmp_path, session):
    X, y = session
    pipe = comparison_pipelines(lut_resolution=16)["isosurface"].fit(X, y)
    with zipfile.ZipFile(save(pipe, tmp_path / "now.skops")) as archive:
        schema = json.loads(archive.read("schema.json"))
    assert json.loads(schema["content"]["format_version"]["content"]) == FORMAT_VERSION == 1
    assert get_layout(load(tmp_path / "now.skops")[0].layout_) is CYBERGLOVE_22
