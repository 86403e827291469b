"""The plausible range of every nominal-angle label: decided once, in the protocol, and checked at every entry."""

import numpy as np
import pandas as pd
import pytest

from glove_estimators import (
    IsosurfaceAbductionCalibrator, LinearAbductionCalibrator, LinearFlexCalibrator, RegressionCalibrator,
    ThumbContactCalibrator, simulate_session,
)
from glove_estimators.hand import DEFAULT_LIMITS, PAIR_SENSORS
from glove_estimators.protocol import (
    FINGER_SPREAD_LABELS, NOMINAL_ANGLE_RANGES, LabelError, MotionStep, check_angle, check_labels,
    motion_steps, nominal_angles, protocol_step, select,
)


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=0, n_repetitions=1)


def test_every_joint_has_a_label_range_that_holds_its_static_constraint_and_every_protocol_label():
    assert set(NOMINAL_ANGLE_RANGES) == set(DEFAULT_LIMITS)
    for joint, bounds in NOMINAL_ANGLE_RANGES.items():
        assert bounds.source
        if joint not in PAIR_SENSORS.values():
            assert bounds.low < DEFAULT_LIMITS[joint].low and bounds.high > DEFAULT_LIMITS[joint].high, joint
    # It bounds the labels, not the hand: the default wedge is past the middle and ring fingers' static spread.
    assert DEFAULT_LIMITS["ring_middle_abduction"].high < 25.0 <= NOMINAL_ANGLE_RANGES["ring_middle_abduction"].high
    for step in motion_steps(n_repetitions=1):
        for joint, angle in step.angles.items():
            assert NOMINAL_ANGLE_RANGES[joint].low <= angle <= NOMINAL_ANGLE_RANGES[joint].high, (step.motion, joint)


def test_the_default_session_and_the_bounds_themselves_pass(session):
    _, y = session
    assert check_labels(y) is y
    y = y.copy()
    for joint, bounds in NOMINAL_ANGLE_RANGES.items():
        y[joint] = np.where(np.arange(len(y)) % 2, bounds.low, bounds.high)  # both ends are plausible
    check_labels(y)


# (case id, nominal-angle column, a bad value, words the message must hold)
BAD_LABELS = [
    ("spread-negative", "middle_index_abduction", -25.0, "-25 of 'middle_index_abduction'"),
    ("spread-full-turn", "ring_middle_abduction", 360.0, "360 of 'ring_middle_abduction'"),
    ("spread-huge", "pinky_ring_abduction", 1e6, "1e+06"),
    ("spread-inf", "middle_index_abduction", np.inf, "inf"),
    ("spread-minus-inf", "middle_index_abduction", -np.inf, "-inf"),
    ("fist-past-a-turn", "index_mpj", 400.0, "400 of 'index_mpj'"),
    ("pij-minus-a-turn", "middle_pij", -360.0, "-360"),
    ("thumb-huge", "thumb_abduction", 1e3, "1000 of 'thumb_abduction'"),
    ("wrist-past-half-a-turn", "wrist_pitch", 200.0, "200 of 'wrist_pitch'"),
    ("palm-arch-negative", "palm_arch", -90.0, "-90 of 'palm_arch'"),
]
TEXT_LABELS = [
    ("word", "middle_index_abduction", "twenty"),
    ("number-as-text", "index_mpj", "90"),
    ("empty-text", "ring_middle_abduction", ""),
    ("boolean", "index_mpj", True),
]


def _place(y, column, value, motion):
    """``y`` with ``value`` in ``column`` on every row of ``motion``, the first of them at the returned position."""
    y = y.copy()
    rows = select(y, motion)
    if not isinstance(value, float):
        y[column] = y[column].astype(object)
    y.loc[rows, column] = value
    return y, int(np.flatnonzero(rows)[0])


def _motion_of(column):
    return "spread" if column in PAIR_SENSORS.values() else "fist"


@pytest.mark.parametrize("column, value, words", [case[1:] for case in BAD_LABELS], ids=[c[0] for c in BAD_LABELS])
def test_check_labels_refuses_an_implausible_angle_naming_the_value_the_row_and_the_range(session, column, value,
                                                                                          words):
    y, row = _place(session[1], column, value, _motion_of(column))
    bounds = NOMINAL_ANGLE_RANGES[column]
    with pytest.raises(LabelError, match="plausible range") as caught:
        check_labels(y)
    message = str(caught.value)
    assert words in message and f"at row {row} " in message and f"{bounds.low:g}..{bounds.high:g} degrees" in message
    assert (caught.value.column, caught.value.row) == (column, row)
    with pytest.raises(LabelError, match="plausible range"):
        nominal_angles(y, column)


@pytest.mark.parametrize("column, value", [case[1:] for case in TEXT_LABELS], ids=[c[0] for c in TEXT_LABELS])
def test_text_in_a_nominal_angle_column_is_refused_not_read_as_unknown(session, column, value):
    y, row = _place(session[1], column, value, _motion_of(column))
    for read in (check_labels, lambda y: nominal_angles(y, column)):
        with pytest.raises(LabelError, match=rf"nominal-angle column '{column}' holds .* at row {row} ") as caught:
            read(y)
        assert (caught.value.column, caught.value.row) == (column, row)


def test_missing_values_of_any_kind_are_unknown_angles_and_numbers_of_any_dtype_are_read(session):
    y = session[1].copy()
    y["index_mpj"] = y["index_mpj"].astype(object)
    y.loc[select(y, "flat"), "index_mpj"] = None
    y.loc[select(y, "spread"), "index_mpj"] = pd.NA
    assert np.isnan(nominal_angles(check_labels(y), "index_mpj")[select(y, "flat")]).all()
    y["index_mpj"] = session[1]["index_mpj"].astype("Float64")
    np.testing.assert_array_equal(nominal_angles(check_labels(y), "index_mpj"), session[1]["index_mpj"].to_numpy())
    y["index_mpj"] = np.zeros(len(y), dtype=np.int8)
    assert nominal_angles(check_labels(y), "index_mpj").dtype == np.float64


CALIBRATORS = [
    LinearFlexCalibrator(), LinearAbductionCalibrator(), RegressionCalibrator(),
    IsosurfaceAbductionCalibrator(lut_resolution=8), ThumbContactCalibrator(),
]


@pytest.mark.parametrize("calibrator", CALIBRATORS, ids=lambda c: type(c).__name__)
@pytest.mark.parametrize("column, value", [("middle_index_abduction", -25.0), ("ring_middle_abduction", 360.0),
                                           ("index_mpj", 1e6), ("middle_index_abduction", "twenty")],
                         ids=["negative-spread", "full-turn-spread", "huge-fist", "text"])
def test_every_calibrator_refuses_to_fit_on_an_implausible_or_text_label(session, calibrator, column, value):
    X, y = session
    bad, row = _place(y, column, value, _motion_of(column))
    with pytest.raises(LabelError, match=rf"'{column}' .*at row {row} "):
        calibrator.fit(X, bad)


# (case id, call, words the message must hold)
BAD_ANGLES = [
    ("wedge-zero", lambda: check_angle("middle_index_abduction", 0.0, "wedge_deg", "wedge angle", positive=True),
     "wedge_deg: 0 is no plausible wedge angle: it must be above 0 and at most 45 degrees"),
    ("wedge-full-turn", lambda: protocol_step("wedge_both", "middle_ring").nominal_angles(wedge_deg=360.0),
     "wedge_deg: 360 is no plausible wedge angle"),
    ("wedge-nan", lambda: motion_steps(n_repetitions=1, wedge_deg=float("nan")), "wedge_deg: nan"),
    ("wedge-text", lambda: motion_steps(n_repetitions=1, wedge_deg="25"), "wedge_deg: '25'"),
    ("wedge-second-text", lambda: motion_steps(n_repetitions=1, wedge_deg=(12.5, "25")), "wedge_deg[1]: '25'"),
    ("wedge-without-wedge-steps", lambda: motion_steps(n_repetitions=1, wedge_deg=360.0, motions=["flat"]),
     "wedge_deg: 360 is no plausible wedge angle"),
    ("spread-by-pair", lambda: protocol_step("spread").nominal_angles(spread_deg={"ring_pinky": 1e6}),
     "spread_deg['ring_pinky']: 1e+06 is no plausible measured spread"),
    ("spread-by-sensor", lambda: motion_steps(n_repetitions=1, spread_deg={"middle_index_abduction": -25.0}),
     "spread_deg['middle_index_abduction']: -25"),
    ("motion-step-angle", lambda: MotionStep("fist", 10, angles={"index_mpj": 900.0}),
     "MotionStep 'fist': angles['index_mpj']: 900 is no plausible nominal angle: index_mpj labels lie in -45..135"),
    ("simulator-full-turn", lambda: simulate_session(n_repetitions=1, wedge_angles=(360,)),
     "wedge_angles[0]: 360 is no plausible wedge angle: it must be above 0 and at most 45 degrees"),
    ("simulator-second-negative", lambda: simulate_session(n_repetitions=1, wedge_angles=(25.0, -25.0)),
     "wedge_angles[1]: -25 is no plausible wedge angle"),
    ("simulator-alias-huge", lambda: simulate_session(n_repetitions=1, wedge_deg=1e6), "wedge_deg: 1e+06"),
    ("simulator-text", lambda: simulate_session(n_repetitions=1, wedge_angles=("25",)), "wedge_angles[0]: '25'"),
    ("simulator-nan", lambda: simulate_session(n_repetitions=1, wedge_angles=(float("nan"),)), "wedge_angles[0]: nan"),
]


@pytest.mark.parametrize("call, words", [case[1:] for case in BAD_ANGLES], ids=[c[0] for c in BAD_ANGLES])
def test_the_protocol_refuses_an_implausible_wedge_spread_or_step_angle(call, words):
    with pytest.raises(LabelError) as caught:
        call()
    assert words in str(caught.value)


def test_a_plausible_wedge_and_spread_become_the_labels():
    wedge = protocol_step("wedge_left", "ring_pinky").nominal_angles(wedge_deg=FINGER_SPREAD_LABELS[1])
    assert wedge == {"pinky_ring_abduction": FINGER_SPREAD_LABELS[1]}
    spread = protocol_step("spread").nominal_angles(spread_deg={"index_middle": 33.0})
    assert spread["middle_index_abduction"] == 33.0 and spread["ring_middle_abduction"] == 20.0
    assert MotionStep("flat", 2, angles={"index_mpj": float("nan")}).labels(range(2), ["index_mpj"]).shape == (2, 5)
