"""Every public helper that reads label columns refuses incomplete labels with a LabelError that names what is missing.

The table names each helper and the label columns it reads; every public
function of the evaluation, plotting, scale-out and protocol packages that
takes a ``y`` must have a row, so a new one without a case fails.
"""

import inspect
import warnings

import numpy as np
import pytest

import glove_estimators.evaluation as evaluation
import glove_estimators.plotting as plotting
import glove_estimators.protocol as protocol
import glove_estimators.scale_out as scale_out
from glove_estimators import comparison_pipelines
from glove_estimators.evaluation import (
    RepetitionSplit, abduction_errors, angle_masks, compare, contact_gaps, coupling_table, get_scorer,
    paper_coupling_comparison, reference_angles, sensor_workspace, signed_abduction_error, without_measured_spread,
)
from glove_estimators.plotting import (
    plot_abduction_traces, plot_coupling_tables, plot_isosurface, plot_regression_fit, plot_thumb_contacts,
)
from glove_estimators.protocol import (
    LABEL_COLUMNS, LabelError, contact_rows, motion_angles, motion_groups, motion_keys, nominal_angles, select,
)

#: Functions whose y is optional or is what they inspect: they take any y.
TAKE_ANY_Y = {"check_labels", "require_labels", "has_labels", "recording_handedness"}


@pytest.fixture(scope="module")
def fitted(simulated_session):
    X, y = simulated_session(seed=0, n_repetitions=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pipelines = {name: pipe.fit(X, y) for name, pipe in comparison_pipelines(lut_resolution=8).items()}
    return {"X": X, "y": y, "angles": pipelines["isosurface"].transform(X), **pipelines}


# helper: (call with the fixture and a y, the label columns it reads)
HELPERS = {
    "coupling_table": (lambda f, y: coupling_table(f["X"], y, "abduction"), LABEL_COLUMNS),
    "paper_coupling_comparison": (lambda f, y: paper_coupling_comparison(f["X"], y), LABEL_COLUMNS),
    "sensor_workspace": (lambda f, y: sensor_workspace(f["X"], y, "index_mpj", "flex"), ("motion",)),
    "RepetitionSplit.split": (lambda f, y: list(RepetitionSplit(2).split(f["X"], y)), LABEL_COLUMNS),
    "compare": (lambda f, y: compare({"linear": comparison_pipelines()["linear"]}, f["X"], y, cv=RepetitionSplit(2)),
                LABEL_COLUMNS),
    "without_measured_spread": (lambda f, y: without_measured_spread(y), ("motion",)),
    "CalibrationScorer": (lambda f, y: get_scorer("neg_zero_abduction_rmse")(f["isosurface"], f["X"], y),
                          LABEL_COLUMNS),
    "abduction_errors": (lambda f, y: abduction_errors(f["angles"], y), ("motion", "pair")),
    "angle_masks": (lambda f, y: angle_masks(y, np.ones(len(f["y"]), dtype=bool)), ("pair",)),
    "reference_angles": (lambda f, y: reference_angles(y, "index_mpj"), ()),
    "signed_abduction_error": (lambda f, y: signed_abduction_error(f["angles"], y, "index_middle",
                                                                   np.ones(len(f["y"]), dtype=bool)), ()),
    "contact_gaps": (lambda f, y: contact_gaps(f["angles"], y), ("motion", "finger")),
    "plot_abduction_traces": (lambda f, y: plot_abduction_traces({"iso": f["angles"]}, y, "index_middle"),
                              LABEL_COLUMNS),
    "plot_coupling_tables": (lambda f, y: plot_coupling_tables(f["X"], y), LABEL_COLUMNS),
    "plot_isosurface": (lambda f, y: plot_isosurface(f["isosurface"], "middle_index_abduction", f["X"], y),
                        LABEL_COLUMNS),
    "plot_regression_fit": (lambda f, y: plot_regression_fit(f["regression"], f["X"], y, "index_mpj"),
                            LABEL_COLUMNS),
    "plot_thumb_contacts": (lambda f, y: plot_thumb_contacts({"iso": f["angles"]}, y), LABEL_COLUMNS),
    "select": (lambda f, y: select(y, "contact", finger="index"), ("motion", "finger")),
    "contact_rows": (lambda f, y: contact_rows(y), ("motion", "finger")),
    "nominal_angles": (lambda f, y: nominal_angles(y, "index_mpj"), ()),
    "motion_angles": (lambda f, y: motion_angles(y), ("pair",)),
    "motion_keys": (lambda f, y: motion_keys(y), LABEL_COLUMNS),
    "motion_groups": (lambda f, y: motion_groups(y), LABEL_COLUMNS),
}
#: The helpers that read the contact frames' fingers.
CONTACT_HELPERS = ("contact_gaps", "contact_rows", "CalibrationScorer (contact gap)")


def test_every_public_helper_that_takes_y_has_a_row():
    takes_y = {name for package in (evaluation, plotting, scale_out, protocol) for name in package.__all__
               if inspect.isfunction(getattr(package, name))
               and "y" in inspect.signature(getattr(package, name)).parameters}
    assert takes_y - TAKE_ANY_Y <= set(HELPERS), f"add a row for {sorted(takes_y - TAKE_ANY_Y - set(HELPERS))}"
    assert set(HELPERS) - takes_y == {"RepetitionSplit.split", "CalibrationScorer"}


@pytest.mark.parametrize("name, column", [(n, c) for n, (_, columns) in HELPERS.items() for c in columns])
def test_a_missing_label_column_is_named(fitted, name, column):
    call, _ = HELPERS[name]
    with pytest.raises(LabelError, match=rf"y is missing the label column\(s\) {column}; it has "):
        call(fitted, fitted["y"].drop(columns=[column]))


@pytest.mark.parametrize("name", HELPERS)
@pytest.mark.parametrize("y", [None, "array", "series"], ids=["None", "array", "series"])
def test_labels_that_are_no_dataframe_are_refused(fitted, name, y):
    call, _ = HELPERS[name]
    bad = {"array": fitted["y"].to_numpy(), "series": fitted["y"]["motion"]}.get(y)
    with pytest.raises(LabelError, match="y must be a pandas DataFrame of calibration labels"):
        call(fitted, bad)


@pytest.mark.parametrize("call", [
    lambda f, y: contact_gaps(f["angles"], y), lambda f, y: contact_rows(y),
    lambda f, y: get_scorer("neg_contact_gap_mm")(f["isosurface"], f["X"], y)], ids=CONTACT_HELPERS)
def test_a_contact_frame_that_names_no_finger_is_refused_not_left_out(fitted, call):
    y = fitted["y"].copy()
    rows = np.flatnonzero(select(y, "contact", finger="ring"))
    y.iloc[rows[3], y.columns.get_loc("finger")] = ""
    with pytest.raises(LabelError, match=rf"1 contact or pinch row\(s\) name no finger \(first at row {rows[3]},"):
        call(fitted, y)


def test_the_helpers_still_answer_on_complete_labels(fitted):
    """Each row's call works on the fixture's labels, so a refusal above is the missing column's doing."""
    for name, (call, _) in HELPERS.items():
        call(fitted, fitted["y"])
