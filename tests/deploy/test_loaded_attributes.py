"""load refuses a calibration file whose fitted attributes were edited to values no fit makes, naming the attribute.

The table below holds, per attribute name, the edits that make it invalid, each
of a kind: non-finite, wrong shape, wrong dtype or type, index out of range,
inconsistent with another attribute or the layout, a value no fit makes. The
attributes come from the fitted estimators themselves: a new one without a
case here fails ``test_every_attribute_has_its_cases``.
"""

import copy
import json
import pickle
import re

import numpy as np
import pytest
import skops.io as sio
import sklearn

import glove_estimators
from glove_estimators import CalibrationFileError, LinearMapCalibrator, comparison_pipelines, load, save
from glove_estimators._persistence import FILE_FORMAT, FORMAT_VERSION, TRUSTED_ESTIMATORS
from glove_estimators.hand import LAYOUTS


@pytest.fixture(scope="module")
def fitted(simulated_session):
    """One fitted step of every trusted estimator, by class name (the isosurface with wedge surfaces)."""
    X, y = simulated_session(seed=0, n_repetitions=1)
    pipelines = comparison_pipelines(lut_resolution=6, include_thumb=True)
    steps = {}
    for name in ("linear", "regression", "thumb"):
        for step in pipelines[name].fit(X, y):
            steps.setdefault(type(step).__name__, step)
    steps["LinearMapCalibrator"] = LinearMapCalibrator().set_output(transform="pandas").fit(X, y)
    return steps


def _state(step):
    """Every attribute of a fitted step that is not one of its parameters: what its fit (or set_output) set."""
    return sorted(set(vars(step)) - set(step.get_params(deep=False)))


def _set(name, value):
    def edit(step):
        setattr(step, name, value(step) if callable(value) else value)
    return edit


def _array_edit(name, change):
    """An edit of a copy of array ``name``: ``change(array)`` edits it in place or returns the new value."""
    def edit(step):
        array = np.array(getattr(step, name), copy=True)
        changed = change(array)
        setattr(step, name, array if changed is None else changed)
    return edit


def _put(index, value):
    def change(array):
        array[index] = value
    return change


def _float_cases(name):
    """The edits every float array fails: NaN, inf, a shape one short, an integer and an object dtype, a list."""
    return [
        ("non-finite", _array_edit(name, lambda a: a.reshape(-1).__setitem__(0, np.nan))),
        ("non-finite", _array_edit(name, lambda a: a.reshape(-1).__setitem__(-1, np.inf))),
        ("shape", _array_edit(name, lambda a: a[:-1])),
        ("shape", _array_edit(name, lambda a: a[..., None])),
        ("dtype", _array_edit(name, lambda a: a.astype(np.int64))),
        ("dtype", _array_edit(name, lambda a: a.astype(object))),
        ("type", _set(name, lambda s: getattr(s, name).tolist())),
    ]


def _index_cases(name, n):
    """The edits every array of positions fails: out of range either way, a float dtype, another shape."""
    return [
        ("index", _array_edit(name, lambda a: a.reshape(-1).__setitem__(0, n))),
        ("index", _array_edit(name, lambda a: a.reshape(-1).__setitem__(0, -1))),
        ("dtype", _array_edit(name, lambda a: a.astype(np.float64))),
        ("shape", _array_edit(name, lambda a: a[..., None])),
    ]


def _swap(a):
    a[[0, 1]] = a[[1, 0]]


def _foreign_column(step):
    """``columns_[0]`` (and its sensor) moved to a column of the layout this step does not own; False if none."""
    layout = LAYOUTS[step.layout_]
    names = list(step.feature_names_in_)
    own = layout.owned_by(step._owner)
    other = [j for j, n in enumerate(names) if n in layout and n not in own and j not in step.columns_]
    if not other:
        return False
    columns = step.columns_.copy()
    columns[0] = other[0]
    step.columns_, step.sensors_ = columns, [names[j] for j in columns]


def _nested(name, path, value):
    """An edit of a copy of dict attribute ``name`` at ``path``: keys, ``0`` standing for the first key there."""
    def edit(step):
        data = copy.deepcopy(getattr(step, name))
        inner = data
        for key in path[:-1]:
            inner = inner[next(iter(inner)) if key == 0 else key]
        last = next(iter(inner)) if path[-1] == 0 else path[-1]
        if value is _DELETE:
            del inner[last]
        else:
            inner[last] = value(inner[last]) if callable(value) else value
        setattr(step, name, data)
    return edit


_DELETE = object()
N = 22  # the columns of the sessions the fixture fits


def _n_features_plus_one(step):
    step.n_features_in_ += 1


# Per attribute: (kind, edit). An edit returning False does not apply to that step (a regression owns every
# column, so no column belongs to another family).
CASES = {
    "n_features_in_": [("type", _set("n_features_in_", 22.5)), ("range", _set("n_features_in_", 0)),
                       ("inconsistent", _n_features_plus_one)],
    "feature_names_in_": [("shape", _array_edit("feature_names_in_", lambda a: a[:-1])),
                          ("dtype", _array_edit("feature_names_in_", lambda a: a.astype(str))),
                          ("inconsistent", _array_edit("feature_names_in_", _put(1, "thumb_rotation"))),
                          ("type", _set("feature_names_in_", lambda s: list(s.feature_names_in_)))],
    "layout_": [("value", _set("layout_", "cyberglove_99")), ("inconsistent", _set("layout_", "5dt_16")),
                ("type", _set("layout_", 22))],
    "_layout_of_fit": [("inconsistent", _set("_layout_of_fit", "cyberglove3_22")),
                       ("value", _set("_layout_of_fit", "no_such_glove"))],
    "columns_": [*_index_cases("columns_", N), ("inconsistent", _array_edit("columns_", lambda a: _put(1, a[0])(a))),
                 ("layout", _foreign_column), ("shape", _array_edit("columns_", lambda a: a[:0]))],
    "sensors_": [("inconsistent", _set("sensors_", lambda s: s.sensors_[::-1])),
                 ("shape", _set("sensors_", lambda s: s.sensors_[:-1])),
                 ("type", _set("sensors_", lambda s: tuple(s.sensors_)))],
    "_sklearn_output_config": [("value", _set("_sklearn_output_config", {"transform": "arrow"})),
                               ("type", _set("_sklearn_output_config", "pandas"))],
    "slope_": [*_float_cases("slope_"), ("value", _array_edit("slope_", _put(0, 0.0)))],
    "intercept_": _float_cases("intercept_"),
    "points_": [("inconsistent", _nested("points_", [0], _DELETE)),
                ("value", _nested("points_", [0, "source"], "guessed")),
                ("inconsistent", _nested("points_", [0, "source"], "uncalibrated")),  # yet its line has a slope
                ("non-finite", _nested("points_", [0, "readings"], [np.nan, 1.0])),
                ("type", _set("points_", lambda s: list(s.points_.values())))],
    "n_points_": [("inconsistent", _nested("n_points_", [0], _DELETE)), ("value", _nested("n_points_", [0], -1)),
                  ("type", _nested("n_points_", [0], 2.5))],
    "neighbour_columns_": [*_index_cases("neighbour_columns_", N),
                           ("layout", _array_edit("neighbour_columns_", lambda a: a[:, ::-1].copy())),
                           ("inconsistent", _array_edit("neighbour_columns_", lambda a: _put((0, 1), a[0, 0])(a))),
                           ("shape", _array_edit("neighbour_columns_", lambda a: a[:, [0, 1, 1]]))],
    "luts_": _float_cases("luts_"),
    "domains_": [*_float_cases("domains_"), ("value", _array_edit("domains_", lambda a: a[:, [1, 0, 2, 3]].copy()))],
    "gains_": [*_float_cases("gains_"), ("value", _array_edit("gains_", _put(0, 0.0)))],
    "origins_": _float_cases("origins_"),
    "lut_coefficients_": [*_float_cases("lut_coefficients_"),
                          ("inconsistent", _array_edit("lut_coefficients_", lambda a: a + 1.0))],
    "wedge_sensors_": [*_index_cases("wedge_sensors_", 3),
                       ("inconsistent", _array_edit("wedge_sensors_", lambda a: _put(1, a[0])(a)))],
    "wedge_angles_": [*_float_cases("wedge_angles_"), ("range", _array_edit("wedge_angles_", _put(0, 360.0))),
                      ("range", _array_edit("wedge_angles_", _put(0, -25.0)))],
    "wedge_luts_": _float_cases("wedge_luts_"),
    "wedge_lut_coefficients_": [*_float_cases("wedge_lut_coefficients_"),
                                ("inconsistent", _array_edit("wedge_lut_coefficients_", lambda a: a * 2.0))],
    "denominator_floors_": [*_float_cases("denominator_floors_"),
                            ("value", _array_edit("denominator_floors_", _put(0, 0.0)))],
    "surfaces_": [("inconsistent", _nested("surfaces_", [0], _DELETE)),
                  ("inconsistent", _nested("surfaces_", [0, "neighbours"], lambda n: n[::-1])),
                  ("non-finite", _nested("surfaces_", [0, "plane_origin"], lambda a: a * np.nan)),
                  ("type", _set("surfaces_", lambda s: list(s.surfaces_.values())))],
    "limits_": [*_float_cases("limits_"), ("value", _array_edit("limits_", lambda a: a[:, ::-1].copy()))],
    "handedness_": [("value", _set("handedness_", "both")), ("type", _set("handedness_", 1))],
    "n_contact_frames_": [("range", _set("n_contact_frames_", 3)), ("type", _set("n_contact_frames_", 80.5))],
    "fallback_": [("type", _set("fallback_", 3.0))],
    "coef_": _float_cases("coef_"),
    "output_names_": [("shape", _set("output_names_", lambda s: s.output_names_[:-1])),
                      ("type", _set("output_names_", lambda s: tuple(s.output_names_))),
                      ("inconsistent", _set("output_names_", lambda s: [s.output_names_[1]] + s.output_names_[1:]))],
    "metadata_": [("type", _set("metadata_", lambda s: [s.metadata_])),
                  ("value", _nested("metadata_", ["source"], "guessed")),
                  ("non-finite", _nested("metadata_", ["n_points", 0], np.nan))],
    "hand_scale_": [("non-finite", _set("hand_scale_", np.nan)), ("range", _set("hand_scale_", 10.0)),
                    ("type", _set("hand_scale_", "large"))],
    "conditioning_": [("inconsistent", _nested("conditioning_", ["rank"], _DELETE)),
                      ("non-finite", _nested("conditioning_", ["data_share"], lambda a: a * np.nan)),
                      ("shape", _nested("conditioning_", ["data_share"], lambda a: a[:-1])),
                      ("range", _nested("conditioning_", ["data_share"], lambda a: a + 2.0)),
                      ("inconsistent", _nested("conditioning_", ["determined"], ["A[wrist,wrist]"])),
                      ("range", _nested("conditioning_", ["rank"], 1000)),
                      ("non-finite", _nested("conditioning_", ["singular_values"], lambda a: a * np.inf))],
    "free_coef_": _float_cases("free_coef_"),
    "free_intercept_": _float_cases("free_intercept_"),
    "contact_fingers_": [("value", _set("contact_fingers_", ["thumb"])), ("value", _set("contact_fingers_", [])),
                         ("type", _set("contact_fingers_", lambda s: tuple(s.contact_fingers_))),
                         ("inconsistent", _set("contact_fingers_", lambda s: s.contact_fingers_[:-1])),
                         ("value", _set("contact_fingers_", lambda s: [s.contact_fingers_[0]] * 2
                                        + s.contact_fingers_[2:]))],
    "contact_inputs_": [*_index_cases("contact_inputs_", N),
                        ("inconsistent", _array_edit("contact_inputs_", lambda a: a[:, ::-1].copy())),
                        ("shape", _array_edit("contact_inputs_", lambda a: a[:, :-1]))],
    "contact_centres_": _float_cases("contact_centres_"),
    "contact_scales_": [*_float_cases("contact_scales_"),
                        ("value", _array_edit("contact_scales_", lambda a: a.reshape(-1).__setitem__(0, -1.0)))],
    "contact_coef_": [*_float_cases("contact_coef_"),
                      ("shape", _array_edit("contact_coef_", lambda a: a[:, :-1]))],
    "n_clipped_training_frames_": [("range", _set("n_clipped_training_frames_", -1)),
                                   ("type", _set("n_clipped_training_frames_", 2.5)),
                                   ("type", _set("n_clipped_training_frames_", None))],
    "reversed_sensors_": [("value", _set("reversed_sensors_", ["index_mpj"])),
                          ("type", _set("reversed_sensors_", "thumb_rotation"))],
    "contact_gaps_": [("value", _set("contact_gaps_", {})), ("value", _nested("contact_gaps_", ["thumb"], {})),
                      ("range", _nested("contact_gaps_", [0, "fitted"], -1.0)),
                      ("non-finite", _nested("contact_gaps_", [0, "two_point"], np.nan)),
                      ("inconsistent", _nested("contact_gaps_", [0, "fitted"], _DELETE))],
}


def _write(step, path):
    """The file save would write for ``step``, without save's own check (which load's refusal also stops)."""
    info = {"library_version": glove_estimators.__version__, "sklearn_version": sklearn.__version__}
    sio.dump({"format": FILE_FORMAT, "format_version": FORMAT_VERSION, "metadata": json.dumps(info),
              "estimator": step}, path)
    return path


def test_every_trusted_estimator_is_checked_here(fitted):
    assert {f"{type(step).__module__}.{name}" for name, step in fitted.items()} == set(TRUSTED_ESTIMATORS)


@pytest.mark.parametrize("name", [t.rsplit(".", 1)[1] for t in TRUSTED_ESTIMATORS])
def test_every_attribute_has_its_cases(fitted, name):
    step = fitted[name]
    for attribute in _state(step):
        kinds = {kind for kind, _ in CASES.get(attribute, [])}
        assert kinds, f"{name}.{attribute} has no case in CASES: add the edits that make it invalid"
        value = getattr(step, attribute)
        if isinstance(value, np.ndarray):
            needed = {"shape", "dtype"} | ({"non-finite"} if value.dtype.kind == "f" else set()) | (
                {"index"} if value.dtype.kind in "iu" else set())
            assert needed <= kinds, f"{name}.{attribute} lacks cases of the kinds {needed - kinds}"


@pytest.mark.parametrize("name", [t.rsplit(".", 1)[1] for t in TRUSTED_ESTIMATORS])
def test_load_refuses_every_edited_attribute_naming_it(tmp_path, fitted, name):
    step = fitted[name]
    assert isinstance(load(_write(step, tmp_path / "good.skops")), type(step))  # the unedited step loads
    failures, tried = [], 0
    for attribute in _state(step):
        for number, (kind, edit) in enumerate(CASES[attribute]):
            edited = copy.deepcopy(step)  # a deepcopy runs no check: the edit stays
            if edit(edited) is False:
                continue
            path = _write(edited, tmp_path / f"{attribute.strip('_')}-{number}.skops")
            tried += 1
            try:
                load(path)
            except CalibrationFileError as error:
                message = str(error)
                if not (message.startswith(str(path)) and re.search(rf"\b{re.escape(attribute)}", message)
                        and "\n" not in message):
                    failures.append(f"{attribute} ({kind}): the message does not name it: {message}")
            except Exception as error:  # noqa: BLE001 - anything but CalibrationFileError is the bug looked for
                failures.append(f"{attribute} ({kind}): {type(error).__name__}: {error}")
            else:
                failures.append(f"{attribute} ({kind}): loaded")
    assert tried and not failures, "\n".join(failures)


def test_save_refuses_an_edited_calibration_and_writes_nothing(tmp_path, fitted):
    step = copy.deepcopy(fitted["LinearFlexCalibrator"])
    step.intercept_[3] = np.nan
    with pytest.raises(CalibrationFileError, match=r"not written.*intercept_ holds nan at index \(3,\)"):
        save(step, tmp_path / "edited.skops")
    assert not list(tmp_path.iterdir())


def test_load_refuses_edited_parameters_naming_them(tmp_path, fitted):
    step = copy.deepcopy(fitted["IsosurfaceAbductionCalibrator"])
    step.out_of_domain = "wrap"
    with pytest.raises(CalibrationFileError, match=r"invalid parameter: The 'out_of_domain' parameter"):
        load(_write(step, tmp_path / "param.skops"))


def test_load_refuses_steps_fitted_on_other_columns(tmp_path, fitted):
    first, second = (copy.deepcopy(fitted[n]) for n in ("IsosurfaceAbductionCalibrator", "LinearFlexCalibrator"))
    second.feature_names_in_ = second.feature_names_in_.copy()
    second.feature_names_in_[[0, 1]] = second.feature_names_in_[[1, 0]]
    second.sensors_ = [str(second.feature_names_in_[j]) for j in second.columns_]
    pipe = sklearn.pipeline.make_pipeline(first, second)
    with pytest.raises(CalibrationFileError, match=r"step 2 \(LinearFlexCalibrator\) was fitted on other columns"):
        load(_write(pipe, tmp_path / "pipe.skops"))


def test_copies_and_pickles_run_no_check(fitted):
    """The check is load's: a deepcopy or a pickle, which run ``__setstate__``, keep even an edited state."""
    step = copy.deepcopy(fitted["ThumbContactCalibrator"])
    step.coef_ = step.coef_[:2]
    assert pickle.loads(pickle.dumps(step)).coef_.shape == (2, 4)
    assert copy.deepcopy(step).coef_.shape == (2, 4)
