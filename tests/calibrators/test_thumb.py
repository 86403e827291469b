"""ThumbContactCalibrator: its maths on analytic sessions, its refusals, and its place in pipelines.

The analytic sessions are built with the hand model itself: every contact frame touches exactly, and the
thumb columns are a known affine function of the true thumb angles, so the fit must give that function back.
"""

from __future__ import annotations

import copy
import functools
import pickle
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.optimize import least_squares
from sklearn.base import clone

from glove_estimators.evaluation import contact_gaps, pooled_mean_gap
from glove_estimators import (
    CalibrationError, HandModel, LabelError, LinearFlexCalibrator, LiveCalibrator, ThumbContactCalibrator,
    comparison_pipelines, get_layout, load, rezero, save,
)
from glove_estimators.calibrators import CalibrationWarning
from glove_estimators.calibrators._thumb import PUBLISHED_THUMB_RANGES
from glove_estimators.hand import DEFAULT_LIMITS, FINGERS
from glove_estimators.hand._model import DEFAULT_LINK_LENGTHS, DIJ_PER_PIJ
from glove_estimators.protocol import CONTACT_MOTIONS, protocol_step

from .test_contract import OWNS, assert_deep_equal, assert_plain, fitted_state

THUMB = get_layout("cyberglove_22").owned_by("thumb")
#: The analytic map: the thumb columns read theta = A x + b, so x = A^-1 (theta - b).
TRUE_A = np.array([[1.05, 0.10, 0.00, -0.15],
                   [0.00, 0.90, 0.08, 0.05],
                   [-0.05, 0.00, 1.10, 0.00],
                   [0.12, -0.06, 0.00, 0.95]])
TRUE_B = np.array([4.0, -3.0, 2.5, -5.0])
#: A regularization small enough that the prior moves no parameter the contacts determine measurably.
TINY = 1e-9


def limit(angle):
    return DEFAULT_LIMITS[angle].low, DEFAULT_LIMITS[angle].high


def links_scaled(scale):
    return {f: tuple(v * scale for v in DEFAULT_LINK_LENGTHS[f]) for f in DEFAULT_LINK_LENGTHS}


def touching_pose(hand, finger, rng):
    """Thumb and finger angles whose tips coincide in ``hand``, near a random start."""
    names = [*THUMB, f"{finger}_mpj", f"{finger}_pij", "palm_arch"]
    bounds = np.array([limit(n) for n in names])
    start = rng.uniform(bounds[:, 0] + 0.25 * np.ptp(bounds, axis=1), bounds[:, 1] - 0.25 * np.ptp(bounds, axis=1))

    def gaps(points):  # thumb_tip_gap: forward_kinematics' tips to the bit, from the two chains only
        return hand.thumb_tip_gap(dict(zip(names, points.T, strict=True)), finger)

    def gap_jacobian(v):
        """The forward-difference Jacobian of the gap, its 7 steps in one call (each step away from a bound)."""
        step = np.sqrt(np.finfo(float).eps) * np.maximum(1.0, np.abs(v))
        step = np.where(v + step > bounds[:, 1], -step, step)
        g = gaps(np.vstack([v, v + np.diag(step)]))
        return (g[1:] - g[0]).T / step

    pull = 1e-3  # a faint pull towards the start, residual and Jacobian alike
    fit = least_squares(lambda v: np.concatenate([gaps(v[None])[0], pull * (v - start)]), start,
                        jac=lambda v: np.vstack([gap_jacobian(v), pull * np.eye(len(v))]),
                        bounds=(bounds[:, 0], bounds[:, 1]))
    # Then without the pull towards the start, so that the tips meet to rounding.
    fit = least_squares(lambda v: gaps(v[None])[0], fit.x, jac=gap_jacobian, bounds=(bounds[:, 0], bounds[:, 1]),
                        xtol=1e-12, ftol=1e-12, gtol=1e-12)
    pose = dict(zip(names, fit.x, strict=True))
    return {**pose, f"{finger}_dij": DIJ_PER_PIJ * pose[f"{finger}_pij"]}


@functools.lru_cache(maxsize=None)
def _analytic_session(scale, n_per_finger, seed, constant):
    return _build_analytic_session(scale, n_per_finger, seed, constant)


def analytic_session(scale=1.0, n_per_finger=8, seed=0, constant=None):
    """Copies of a cached :func:`_build_analytic_session` (each takes seconds to solve)."""
    return tuple(part.copy() for part in _analytic_session(scale, n_per_finger, seed, constant))


def _build_analytic_session(scale, n_per_finger, seed, constant):
    """Contact frames that touch exactly in the hand of ``scale``-times links, and their thumb readings.

    ``constant``: the thumb_abduction column reads this on every frame (its joint moves only as the map
    couples it to the other readings), so the data cannot tell that column of A from the offsets b.
    """
    rng = np.random.default_rng(seed)
    hand = HandModel(link_lengths=links_scaled(scale))
    rows, labels = [], []
    for finger in FINGERS:
        for _ in range(n_per_finger):
            pose = touching_pose(hand, finger, rng)
            if constant is not None:
                pose = _with_constant_abduction_reading(hand, finger, pose, constant)
            rows.append(pose)
            labels.append(finger)
    truth = pd.DataFrame(rows).reindex(columns=get_layout("cyberglove_22").names).fillna(0.0)
    gaps = hand.forward_kinematics(truth).thumb_tip_distances()
    assert gaps[np.arange(len(truth)), [FINGERS.index(f) for f in labels]].max() < 1e-6  # every contact touches
    X = truth.copy()
    X[list(THUMB)] = np.linalg.solve(TRUE_A, (truth[list(THUMB)].to_numpy() - TRUE_B).T).T
    if constant is not None:
        X["thumb_abduction"] = constant  # as it was, without the solve's rounding
    y = pd.DataFrame({"motion": "contact", "pair": "", "finger": labels, "repetition": 0}, index=X.index)
    return X, y, truth


def _with_constant_abduction_reading(hand, finger, pose, reading):
    """The contact pose moved so that the thumb_abduction column reads ``reading``: solved over the other
    thumb readings and the finger, the thumb angles following from the true map."""
    j = THUMB.index("thumb_abduction")
    x = np.linalg.solve(TRUE_A, np.array([pose[n] for n in THUMB]) - TRUE_B)
    others = [f"{finger}_mpj", f"{finger}_pij", "palm_arch"]
    box = np.array([limit(n) for n in others])

    def angles_of(v):
        readings = np.insert(v[:3], j, reading)
        angles = dict(zip(THUMB, TRUE_A @ readings + TRUE_B, strict=True))
        angles.update(zip(others, v[3:], strict=True))
        angles[f"{finger}_dij"] = DIJ_PER_PIJ * angles[f"{finger}_pij"]
        return angles

    def miss(v):
        return hand.thumb_tip_gap({a: [value] for a, value in angles_of(v).items()}, finger)[0]

    start = np.concatenate([np.delete(x, j), [pose[n] for n in others]])
    low = np.concatenate([np.full(3, -np.inf), box[:, 0]])
    high = np.concatenate([np.full(3, np.inf), box[:, 1]])
    fit = least_squares(miss, start, bounds=(low, high), xtol=1e-12, ftol=1e-12, gtol=1e-12)
    return angles_of(fit.x)


def gap_per_finger(hand, angles, y):
    """The mean distance between the thumb tip and the labelled fingertip on the contact and pinch frames."""
    table = contact_gaps(angles, y, hand)
    return {finger: pooled_mean_gap(table[table["finger"] == finger]) for finger in FINGERS}


# -- the maths ------------------------------------------------------------------------------


def test_an_exact_affine_thumb_is_recovered():
    X, y, truth = analytic_session()
    calib = ThumbContactCalibrator(regularization=TINY).fit(X, y)
    assert calib.sensors_ == list(THUMB)
    assert_allclose(calib.coef_, TRUE_A, atol=1e-5)
    assert_allclose(calib.intercept_, TRUE_B, atol=1e-3)
    out = pd.DataFrame(calib.transform(X), columns=X.columns)
    assert_allclose(out[list(THUMB)], truth[list(THUMB)], atol=1e-3)
    assert max(gap_per_finger(calib.hand_model(), out, y).values()) < 1e-3
    assert max(g["fitted"] for g in calib.contact_gaps_.values()) < 1e-3
    assert min(g["two_point"] for g in calib.contact_gaps_.values()) > 1.0
    # Four fingers of varied contacts determine every one of the 20 parameters.
    conditioning = calib.conditioning_
    assert conditioning["rank"] == 20 and len(conditioning["determined"]) == 20
    assert (conditioning["data_share"] > 0.99).all()


def test_a_fitted_link_scale_is_no_longer_offered_and_a_longer_hand_is_closed_in_the_default_one():
    # A fitted scale absorbed what the map could not do (0.72-0.86 in every fold on a hand the library does not
    # know, issue 17): hand_scale is a given number now.
    X, y, _ = analytic_session(scale=1.08, seed=1)
    with pytest.raises(ValueError, match="hand_scale='fit' is no longer offered.*as a number"):
        ThumbContactCalibrator(hand_scale="fit").fit(X, y)
    # The per-finger corrections close the contacts of a hand 8% longer in the default hand, where no affine map
    # can (the contact map alone leaves centimetres' worth of mm).
    calib = ThumbContactCalibrator(regularization=TINY).fit(X, y)
    assert calib.hand_scale_ == 1.0
    out = pd.DataFrame(calib.transform(X), columns=X.columns)
    assert max(gap_per_finger(HandModel(), out, y).values()) < 1.0
    assert max(g["fitted"] for g in calib.contact_gaps_.values()) < 1.0


def test_a_given_hand_scale_is_the_fitted_hand():
    X, y, _ = analytic_session(scale=0.95, seed=2, n_per_finger=6)
    calib = ThumbContactCalibrator(regularization=TINY, hand_scale=0.95).fit(X, y)
    assert calib.hand_scale_ == 0.95
    assert_allclose(calib.coef_, TRUE_A, atol=1e-4)
    assert calib.hand_model().link_lengths["thumb"] == pytest.approx(tuple(0.95 * v for v in
                                                                          DEFAULT_LINK_LENGTHS["thumb"]))
    assert calib.hand_model("left").handedness == "left"


def test_conditioning_names_the_parameters_the_contacts_cannot_separate():
    # The thumb_abduction column reads 15 degrees throughout: for each output angle, its coefficient on that
    # column and its offset act alike (theta_i = ... + A_i,abd * 15 + b_i), so one direction per output is free.
    # In the prior's units (q_A = 30 (A - I), q_b = b) that direction is (1, -15/30) normalised, and the
    # share of the data is 1 minus its squared component: 0.2 for the coefficient, 0.8 for the offset.
    X, y, _ = analytic_session(seed=3, constant=15.0)
    assert np.ptp(X["thumb_abduction"]) == 0
    # Some of these poses leave the static constraints (the reading is forced): no clipping, pure maths.
    unbounded = {sensor: (-360.0, 360.0) for sensor in THUMB}
    calib = ThumbContactCalibrator(regularization=TINY, limits=unbounded).fit(X, y)
    conditioning = calib.conditioning_
    share = dict(zip(conditioning["parameters"], conditioning["data_share"], strict=True))
    assert conditioning["rank"] == 16
    singular = conditioning["singular_values"]
    assert (singular[-4:] ** 2 < TINY).all() and singular[-5] ** 2 > 1000 * TINY
    for out in THUMB:
        assert share[f"A[{out},thumb_abduction]"] == pytest.approx(0.2, abs=0.01), out
        assert share[f"b[{out}]"] == pytest.approx(0.8, abs=0.01), out
        assert share[f"A[{out},thumb_rotation]"] > 0.99
        assert f"A[{out},thumb_abduction]" not in conditioning["determined"]
        assert f"b[{out}]" in conditioning["determined"]
    # The contacts still close: the free directions do not move the thumb on these frames.
    assert max(g["fitted"] for g in calib.contact_gaps_.values()) < 1e-3


def test_regularization_pulls_the_map_towards_the_identity():
    X, y, _ = analytic_session()
    distance = [np.abs(ThumbContactCalibrator(regularization=r).fit(X, y).coef_ - np.eye(4)).sum()
                for r in (TINY, 1.0, 100.0)]
    assert distance[0] > distance[1] > distance[2]
    assert_allclose(ThumbContactCalibrator(regularization=1e6).fit(X, y).coef_, np.eye(4), atol=1e-3)


def test_transform_clips_to_the_static_constraints_and_passes_the_rest_bit_for_bit():
    # A given range is clipped to as given; the others are the published ranges, widened by what the fitted map
    # gives the training contacts (these analytic contacts lie within the library's static constraints, which lie
    # within the published ranges, so nothing widens them).
    X, y, _ = analytic_session()
    calib = ThumbContactCalibrator(regularization=TINY, limits={"thumb_mpj": (-5.0, 55.0)}).fit(X, y)
    wild = X.copy()
    wild[list(THUMB)] = np.repeat(np.linspace(-200, 300, len(X))[:, None], len(THUMB), axis=1)
    out = pd.DataFrame(calib.transform(wild), columns=X.columns)
    for k, sensor in enumerate(THUMB):
        low, high = (-5.0, 55.0) if sensor == "thumb_mpj" else PUBLISHED_THUMB_RANGES[sensor]
        assert_array_equal(calib.limits_[k], [low, high])
        assert out[sensor].min() == low and out[sensor].max() == high
    others = [c for c in X.columns if c not in THUMB]
    assert_array_equal(out[others].to_numpy(), wild[others].to_numpy(), strict=True)


# -- refusals ----------------------------------------------------------------------------------


def test_raw_counts_are_refused_naming_the_step_to_put_first(simulated_session):
    X, y = simulated_session(seed=0, n_repetitions=1)
    with pytest.raises(CalibrationError, match="put LinearFlexCalibrator .*before it|Put LinearFlexCalibrator"):
        ThumbContactCalibrator().fit(X, y)
    # Fingers in degrees but the thumb still in counts: the thumb column is named.
    X_deg = LinearFlexCalibrator().fit(X, y).transform(X)
    X_deg = pd.DataFrame(X_deg, columns=X.columns, index=X.index)
    X_deg[list(get_layout("cyberglove_22").owned_by("abduction"))] = 10.0
    X_deg["thumb_ij"] = X["thumb_ij"]
    with pytest.raises(CalibrationError, match="thumb column 'thumb_ij'.*raw counts"):
        ThumbContactCalibrator().fit(X_deg, y)


def test_no_contact_frames_say_what_to_record():
    X, y, _ = analytic_session()
    y = y.assign(motion="free")
    with pytest.raises(CalibrationError) as error:
        ThumbContactCalibrator().fit(X, y)
    message = str(error.value)
    for part in ("'contact'", "'pinch'", "record the protocol steps 'contact index'", "'pinch pinky'",
                 protocol_step("contact", finger="index").instruction()):
        assert part in message, message


def test_too_few_contact_frames_are_refused():
    X, y, _ = analytic_session(n_per_finger=1)
    with pytest.raises(CalibrationError, match=r"only 4 contact or pinch frames, fewer than the 20 parameters"):
        ThumbContactCalibrator().fit(X, y)


def test_contact_frames_without_their_finger_are_refused():
    X, y, _ = analytic_session()
    y = y.copy()
    y.loc[y.index[7], "finger"] = ""
    with pytest.raises(LabelError, match=r"1 contact or pinch row\(s\) name no finger \(first at row 7"):
        ThumbContactCalibrator().fit(X, y)
    with pytest.raises(LabelError, match="requires y"):
        ThumbContactCalibrator().fit(X, None)


def test_a_missing_finger_column_is_refused():
    X, y, _ = analytic_session()
    with pytest.raises(CalibrationError, match="X has no ring_mpj, ring_pij column.*ring finger's contacts"):
        ThumbContactCalibrator().fit(X.drop(columns=["ring_mpj", "ring_pij"]), y)


# -- pipelines on the simulator ----------------------------------------------------------------


@pytest.fixture(scope="module")
def session(simulated_session):
    X, y = simulated_session(seed=0, n_repetitions=2)
    return X, y


@pytest.fixture(scope="module")
def pipeline(session):
    X, y = session
    return comparison_pipelines(lut_resolution=16, include_thumb=True)["thumb"].fit(X, y)


@pytest.fixture(scope="module")
def upstream(session, pipeline):
    """The thumb step's own input: the session as the steps before it leave it, and the labels."""
    X, y = session
    return pipeline[:-1].transform(X), y


def test_the_thumb_pipeline_closes_contacts_and_changes_only_the_thumb(session, pipeline, upstream):
    X, y = session
    before, out = upstream[0], pipeline.transform(X)
    assert list(out.columns) == list(X.columns)
    others = [c for c in X.columns if c not in THUMB]
    assert_array_equal(out[others].to_numpy(), before[others].to_numpy(), strict=True)
    thumb = pipeline[-1]
    two_point = gap_per_finger(thumb.hand_model(), before, y)
    fitted = gap_per_finger(thumb.hand_model(), out, y)
    # On the fitted frames; the held-out accuracy on the v4 physics is test_thumb_accuracy.py's.
    for finger in FINGERS:
        assert fitted[finger] < two_point[finger], (finger, fitted, two_point)
    assert np.mean(list(fitted.values())) < np.mean(list(two_point.values())) / 2
    free = (y["motion"] == "free").to_numpy()
    for k, sensor in enumerate(THUMB):
        low, high = thumb.limits_[k]
        assert low <= out.loc[free, sensor].min() and out.loc[free, sensor].max() <= high


def test_a_thumb_that_never_moved_keeps_the_two_point_thumb_or_is_refused(simulated_session):
    X, y = simulated_session(seed=1, n_repetitions=1, still=THUMB)
    pipe = comparison_pipelines(lut_resolution=16, include_thumb=True)["thumb"]
    with pytest.warns(CalibrationWarning) as record:
        pipe.fit(X, y)
    messages = [str(w.message) for w in record if "ThumbContactCalibrator" in str(w.message)]
    assert len(messages) == 1 and "kept the two-point thumb" in messages[0] and "on_unmoved='raise'" in messages[0]
    thumb = pipe[-1]
    assert thumb.fallback_ and "barely moved" in thumb.fallback_
    assert_array_equal(thumb.coef_, np.eye(4))
    assert_array_equal(thumb.intercept_, np.zeros(4))
    assert thumb.conditioning_["rank"] == 0 or max(thumb.conditioning_["data_share"]) < 1.0
    before = pipe[:-1].transform(X)
    out = pipe.transform(X)
    clipped = before[list(THUMB)].clip(lower=thumb.limits_[:, 0], upper=thumb.limits_[:, 1], axis=1)
    assert_array_equal(out[list(THUMB)].to_numpy(), clipped.to_numpy())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CalibrationWarning)  # the flex step's own fallback for the thumb
        with pytest.raises(CalibrationError, match="barely moved.*record the protocol steps 'contact index'"):
            pipe.set_params(thumbcontactcalibrator__on_unmoved="raise").fit(X, y)


def test_save_and_load_transform_identically(pipeline, session, tmp_path):
    X, _ = session
    loaded = load(save(pipeline, tmp_path / "thumb.skops"))
    assert_array_equal(loaded.transform(X).to_numpy(), pipeline.transform(X).to_numpy(), strict=True)
    assert_deep_equal(fitted_state(loaded[-1]), fitted_state(pipeline[-1]))


def test_rezero_keeps_the_thumb_map_and_rezeroes_the_two_point_zero(pipeline, session):
    X, y = session
    flat = (y["motion"] == "flat").to_numpy()
    shifted = X[flat] + 6.0  # the glove sits differently now: every count 6 higher
    fixed, drift = rezero(pipeline, shifted)
    assert_array_equal(fixed[-1].coef_, pipeline[-1].coef_)
    assert_array_equal(fixed[-1].intercept_, pipeline[-1].intercept_)
    assert "ThumbContactCalibrator" not in set(drift["step"])
    assert drift.loc["thumb_mpj", "drift"] == pytest.approx(6.0, abs=0.5)
    # The two-point zero is re-zeroed: the thumb step's input reads the flat angles (0) on the flat posture ...
    two_point = fixed[:-1].transform(shifted)
    assert_allclose(two_point[list(THUMB)].median().to_numpy(), 0.0, atol=1e-9)
    assert not np.allclose(pipeline[:-1].transform(shifted)[list(THUMB)].median().to_numpy(), 0.0, atol=1.0)
    # ... and the unchanged map acts on it.
    assert_array_equal(fixed.transform(shifted).to_numpy(), fixed[-1].transform(two_point).to_numpy(), strict=True)
    assert_array_equal(fixed[-1].transform(two_point).to_numpy(), pipeline[-1].transform(two_point).to_numpy())


def test_the_single_frame_path_gives_the_pipeline_numbers(pipeline, session):
    X, _ = session
    live = LiveCalibrator(pipeline)
    rows = np.random.default_rng(3).choice(len(X), 6, replace=False)
    batch = pipeline.transform(X.iloc[rows]).to_numpy()
    for i, row in enumerate(rows):
        assert_array_equal(live.transform_frame(X.iloc[row].to_numpy()), batch[i], strict=True)
    frame = X.iloc[rows[0]].to_numpy().copy()
    frame[list(X.columns).index("thumb_mpj")] = np.nan
    with pytest.raises(ValueError, match="NaN.*'thumb_mpj'"):
        live.transform_frame(frame)


# -- the contract of every calibrator, on the thumb step's own input -------------------------------


def test_ownership_is_the_thumb_sensors(pipeline, upstream):
    X, _ = upstream
    thumb = pipeline[-1]
    assert thumb.sensors_ == [c for c in X.columns if OWNS["ThumbContactCalibrator"](c)]
    assert thumb.layout_ == "cyberglove_22"
    five = get_layout("5dt_16")
    assert [c for c in five.names if OWNS["ThumbContactCalibrator"](c)] == list(five.owned_by("thumb"))


def test_pickle_clone_and_fitted_state(pipeline, upstream):
    X, _ = upstream
    thumb = pipeline[-1]
    restored = pickle.loads(pickle.dumps(thumb))
    assert_array_equal(restored.transform(X), thumb.transform(X), strict=True)
    twin = clone(thumb)
    assert twin.get_params() == thumb.get_params() and not fitted_state(twin)
    for key, value in fitted_state(thumb).items():
        assert_plain(value, key)
    assert all(isinstance(v, (str, int, float, type(None))) for v in thumb.get_params().values()
               if not isinstance(v, (dict, list)))


def test_fitting_again_or_on_shuffled_rows_gives_the_same_map(pipeline, upstream):
    X, y = upstream
    first = pipeline[-1]
    again = copy.deepcopy(first).fit(X, y)
    assert_deep_equal(fitted_state(again), fitted_state(first))
    order = np.random.default_rng(7).permutation(len(X))
    shuffled = clone(first).fit(X.iloc[order], y.iloc[order])
    # An iterative fit: the same minimum to the optimiser's tolerance, not to rounding.
    assert_allclose(shuffled.coef_, first.coef_, atol=1e-5)
    assert_allclose(shuffled.intercept_, first.intercept_, atol=1e-4)


def test_a_few_rows_at_a_time_and_float32(pipeline, upstream):
    X, _ = upstream
    thumb = copy.deepcopy(pipeline[-1]).set_output(transform="default")
    frame = X.iloc[np.random.default_rng(11).choice(len(X), 9, replace=False)]
    batch = thumb.transform(frame)
    for start, size in ((0, 1), (1, 3), (4, 5)):
        assert_array_equal(thumb.transform(frame.iloc[start:start + size]), batch[start:start + size], strict=True)
    single = X.astype(np.float32)
    out = thumb.transform(single)
    assert out.dtype == np.float32
    assert_array_equal(out, thumb.transform(single.astype(np.float64)).astype(np.float32))


def test_subsampled_fit_is_close_and_uses_fewer_frames(pipeline, upstream):
    X, y = upstream
    full = pipeline[-1]
    part = clone(full).set_params(max_frames_per_step=6).fit(X, y)
    groups = y.loc[y["motion"].isin(CONTACT_MOTIONS), ["motion", "finger", "repetition"]].drop_duplicates()
    assert part.n_contact_frames_ == 6 * len(groups) < full.n_contact_frames_ == 12 * len(groups)
    for finger in FINGERS:
        assert abs(part.contact_gaps_[finger]["fitted"] - full.contact_gaps_[finger]["fitted"]) < 1.0


def test_nan_and_renamed_columns_are_refused(pipeline, upstream):
    X, y = upstream
    thumb = pipeline[-1]
    bad = X.copy()
    bad.iloc[5, bad.columns.get_loc("index_pij")] = np.nan
    with pytest.raises(ValueError, match="NaN.*'index_pij'.*Drop or interpolate"):
        clone(thumb).fit(bad, y)
    bad = X.copy()
    bad.iloc[3, bad.columns.get_loc("thumb_ij")] = np.inf
    with pytest.raises(ValueError, match="'thumb_ij'"):
        thumb.transform(bad)
    with pytest.raises(ValueError, match="feature names should match"):
        thumb.transform(X.rename(columns={"thumb_ij": "thumb_ip"}))


def test_an_unnamed_array_of_full_layout_width(pipeline, upstream):
    X, y = upstream
    unnamed = clone(pipeline[-1]).fit(X.to_numpy(), y.reset_index(drop=True).set_axis(range(len(X))))
    assert unnamed.sensors_ == ["x0", "x1", "x2", "x3"] and unnamed.layout_ == "cyberglove_22"
    assert_allclose(unnamed.transform(X.to_numpy()), pipeline[-1].transform(X), rtol=1e-9, atol=1e-9)


# -- calibrations saved by earlier versions --------------------------------------------------------

FORMAT_1 = Path(__file__).parents[1] / "deploy" / "data"


def test_a_thumb_calibration_saved_by_the_affine_version_transforms_bit_for_bit():
    """``format1_thumb.skops``: the two-point flex and thumb steps of a thumb pipeline, saved by commit f9abbcb (the
    affine map clipped to the default static constraints), with its input counts and output angles; 64 of the
    outputs sit at a clip limit."""
    expected = np.load(FORMAT_1 / "format1_thumb_expected.npz")
    pipeline = load(FORMAT_1 / "format1_thumb.skops")
    counts = pd.DataFrame(expected["counts"], columns=list(expected["columns"]))
    got = pipeline.transform(counts).to_numpy()
    assert got.dtype == expected["angles"].dtype
    assert_array_equal(got, expected["angles"], strict=True)
    thumb = pipeline[-1]
    at_limit = np.isin(got[:, thumb.columns_], thumb.limits_).sum()
    assert at_limit == 64
