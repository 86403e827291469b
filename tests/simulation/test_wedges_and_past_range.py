"""Wedges at several angles and the held-out ``zero_deep`` test motion (physics "v3"), against the
simulator's own documented physics."""

import numpy as np
import pytest

from glove_estimators.hand import PAIRS
from glove_estimators.protocol import PROTOCOL, TEST_MOTIONS, TEST_STEPS, WEDGE_MOTIONS, ZERO_MOTIONS, select
from glove_estimators.simulation import PHYSICS, ANGLES, GloveSimulator, simulate_session

PAIR_SENSOR = {"index_middle": "middle_index_abduction", "middle_ring": "ring_middle_abduction",
               "ring_pinky": "pinky_ring_abduction"}
PAIR_FINGERS = {"index_middle": ("index", "middle"), "middle_ring": ("middle", "ring"), "ring_pinky": ("ring", "pinky")}
ANGLES_DEG = (25.0, 12.5, 30.0)


@pytest.fixture(scope="module")
def v3_session():
    include = ZERO_MOTIONS + WEDGE_MOTIONS + TEST_MOTIONS + ("flat", "spread")
    return GloveSimulator(seed=4, physics="v3").record_session(n_repetitions=2, wedge_angles=ANGLES_DEG,
                                                                include=include)


def test_v2_is_unchanged_by_the_new_spellings():
    X0, y0 = simulate_session(seed=2, n_repetitions=1, physics="v2")
    X1, y1 = simulate_session(seed=2, n_repetitions=1, wedge_angles=(25.0,), physics="v2")
    X2, y2 = simulate_session(seed=2, n_repetitions=1, wedge_deg=25.0, physics="v2")
    assert X0.equals(X1) and X0.equals(X2) and y0.equals(y1) and y0.equals(y2)
    assert not y0["motion"].isin(TEST_MOTIONS).any()
    assert X0.attrs["simulator"] == {"physics": "v2", "seed": 2, "wedge_deg": 25.0}


def test_v2_and_v3_share_every_sensor_parameter():
    v2, v3 = PHYSICS["v2"], PHYSICS["v3"]
    assert v2.past_range_flex == 0 and v3.past_range_flex > 1
    assert {**vars(v2), "past_range_flex": 0} == {**vars(v3), "past_range_flex": 0}


def test_both_spellings_of_the_wedge_at_once_are_refused():
    with pytest.raises(ValueError, match="either as wedge_angles"):
        simulate_session(n_repetitions=1, wedge_angles=(12.5, 25.0), wedge_deg=30.0)
    with pytest.raises(ValueError, match="distinct positive"):
        simulate_session(n_repetitions=1, wedge_angles=(25.0, 25.0))


def test_each_wedge_is_recorded_at_every_angle_and_labelled_with_it(v3_session):
    X, y = v3_session
    assert X.attrs["simulator"]["wedge_angles"] == list(ANGLES_DEG)
    for pair, sensor in PAIR_SENSOR.items():
        for motion in WEDGE_MOTIONS:
            rows = select(y, motion, pair=pair)
            nominal = y.loc[rows, sensor]
            for rep in (0, 1):
                mine = rows & (y["repetition"] == rep).to_numpy()
                assert sorted(set(y.loc[mine, sensor])) == sorted(ANGLES_DEG)
            for angle in ANGLES_DEG:
                at = rows & (nominal == angle).reindex(y.index, fill_value=False).to_numpy()
                true = y.loc[at, "true_" + sensor].to_numpy()
                # The documented wobble: a constant offset and a slow wander of 0.5 degrees standard deviation.
                assert abs(np.median(true) - angle) < 2.0, (pair, motion, angle)


def test_zero_deep_flexes_past_the_zero_trajectories_at_zero_abduction(v3_session):
    _, y = v3_session
    assert [s.motion for s in TEST_STEPS] == ["zero_deep"] * 3 and not set(TEST_MOTIONS) & {s.motion for s in PROTOCOL}
    for pair, sensor in PAIR_SENSOR.items():
        deep = select(y, "zero_deep", pair=pair)
        zero = select(y, ZERO_MOTIONS, pair=pair)
        assert deep.any() and (y.loc[deep, sensor] == 0.0).all()
        assert abs(np.median(y.loc[deep, "true_" + sensor])) < 2.0
        for finger in PAIR_FINGERS[pair]:
            past = y.loc[deep, f"true_{finger}_mpj"].max() - y.loc[zero, f"true_{finger}_mpj"].max()
            assert past > 5.0, (pair, finger, past)


def test_the_abduction_gain_falls_with_flexion_as_documented():
    sim = GloveSimulator(seed=1, physics="v3")
    rest = {a: np.zeros(2) for a in ANGLES}

    def response(flex):
        angles = {**rest, "middle_mpj": np.full(2, flex), "ring_mpj": np.full(2, flex),
                  "ring_middle_abduction": np.array([0.0, 10.0])}
        counts = sim.noise_free_counts(angles)["ring_middle_abduction"].to_numpy()
        return abs(counts[1] - counts[0])

    assert response(90.0) / response(0.0) == pytest.approx(1.0 - sim.physics.abduction_gain_flex_drop)
    assert response(0.0) == pytest.approx(10 * sim.donning["abduction_gain"]["middle_ring"] * sim.count_scale)


def test_the_regression_never_fits_the_test_motion(v3_session):
    from glove_estimators import RegressionCalibrator
    X, y = v3_session
    with_test = RegressionCalibrator(sensors=list(PAIR_SENSOR.values())).fit(X, y)
    keep = ~y["motion"].isin(TEST_MOTIONS).to_numpy()
    without = RegressionCalibrator(sensors=list(PAIR_SENSOR.values())).fit(X[keep], y[keep])
    np.testing.assert_array_equal(with_test.slope_, without.slope_)
    np.testing.assert_array_equal(with_test.intercept_, without.intercept_)
