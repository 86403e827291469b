"""The virtual contact gap against geometry worked out independently, on synthetic contact and pinch frames."""

import re

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import least_squares
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.model_selection import cross_validate
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer

from glove_estimators import HandModel, comparison_pipelines
from glove_estimators.evaluation import (
    CalibrationScorer, RepetitionSplit, calibrated_frame, compare, contact_gaps, fitted_hand, get_scorer,
    get_scorer_names, pooled_mean_gap,
)
from glove_estimators.hand import DEFAULT_FINGER_BASES, DEFAULT_LINK_LENGTHS, FINGERS

THUMB = ("thumb_rotation", "thumb_mpj", "thumb_ij", "thumb_abduction")
# A direction that leaves the fingertip towards the thumb side and the palm (unit length).
AWAY = np.array([0.0, 0.6, -0.8])


class ScaledHand(TransformerMixin, BaseEstimator):
    """A passthrough step that, like a calibrator fitting the user's hand, offers the hand it fitted."""

    def __init__(self, scale=1.0):
        self.scale = scale

    def fit(self, X, y=None):
        self.asked_ = []
        return self

    def transform(self, X):
        return X

    def hand_model(self, handedness=None):
        self.asked_.append(handedness)
        return HandModel(handedness=handedness or "right").scaled(self.scale)


def identity():
    return FunctionTransformer(feature_names_out="one-to-one").set_output(transform="pandas")


def labels(motions, fingers, handedness=None):
    y = pd.DataFrame({"motion": list(motions), "pair": "", "finger": list(fingers), "repetition": 0})
    if handedness:
        y.attrs["handedness"] = handedness
    return y


def touching(finger, offset_mm, hand=None, flex=50.0):
    """Angles with the finger curled and the thumb tip ``offset_mm`` from its tip along AWAY, solved numerically."""
    hand = hand or HandModel()
    fingers = {f"{finger}_mpj": flex, f"{finger}_pij": flex}
    tip = hand.forward_kinematics(fingers).fingertips[0, 1 + FINGERS.index(finger)]
    target = tip + offset_mm * AWAY

    def miss(thumb):
        return hand.forward_kinematics({**fingers, **dict(zip(THUMB, thumb))}).fingertips[0, 0] - target

    solved = least_squares(miss, [40.0, 20.0, 20.0, 30.0], xtol=1e-12, ftol=1e-12)
    assert np.abs(solved.fun).max() < 1e-6, "the test's own solve missed its target"
    return {**{f"{f}_{j}": 0.0 for f in FINGERS for j in ("mpj", "pij")}, **fingers, **dict(zip(THUMB, solved.x))}


def frames(cases, hand=None):
    """Angle frame and labels for cases ``(motion, finger, offset_mm)``."""
    angles = pd.DataFrame([touching(finger, offset, hand) for _, finger, offset in cases])
    return angles, labels([c[0] for c in cases], [c[1] for c in cases])


def flat_gap_by_hand(finger, scale=1.0):
    """Flat hand, every angle zero: each chain is straight along its base yaw, in the palm plane of its base."""
    def tip(name):
        (x, y, z), yaw = DEFAULT_FINGER_BASES[name]
        length = sum(DEFAULT_LINK_LENGTHS[name])
        return np.array([x, y, z]) + length * np.array([np.cos(np.radians(yaw)), np.sin(np.radians(yaw)), 0.0])
    return scale * float(np.linalg.norm(tip("thumb") - tip(finger)))


def flat_contacts():
    angles = pd.DataFrame(0.0, index=range(4), columns=list(THUMB) + [f"{f}_mpj" for f in FINGERS])
    return angles, labels(["contact"] * 4, FINGERS)


def test_a_flat_hand_gives_the_gap_of_its_straight_chains():
    angles, y = flat_contacts()
    table = contact_gaps(angles, y).set_index(["finger", "motion"])
    for finger in FINGERS:
        row = table.loc[(finger, "contact")]
        assert row["n"] == 1
        assert row["mean_gap_mm"] == pytest.approx(flat_gap_by_hand(finger), abs=1e-9)
        assert row["median_gap_mm"] == row["max_gap_mm"] == row["mean_gap_mm"]
        assert table.loc[(finger, "pinch"), "n"] == 0 and np.isnan(table.loc[(finger, "pinch"), "mean_gap_mm"])
    assert flat_gap_by_hand("pinky") > flat_gap_by_hand("index")  # the cases differ, so a swapped finger fails


def test_the_gap_is_the_offset_from_a_solved_contact_per_finger_and_statistic():
    offsets = {"index": (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0), "middle": (12.0,), "ring": (1.0, 9.0),
               "pinky": (3.0, 3.0, 12.0)}
    cases = [("contact", f, d) for f, ds in offsets.items() for d in ds]
    angles, y = frames(cases)
    table = contact_gaps(angles, y, motions=("contact",)).set_index("finger")
    assert list(table["motion"]) == ["contact"] * 4
    for finger, ds in offsets.items():
        assert table.loc[finger, "n"] == len(ds)
        assert table.loc[finger, "mean_gap_mm"] == pytest.approx(np.mean(ds), abs=1e-5)
        assert table.loc[finger, "median_gap_mm"] == pytest.approx(np.median(ds), abs=1e-5)
        assert table.loc[finger, "max_gap_mm"] == pytest.approx(max(ds), abs=1e-5)
        assert get_scorer(f"neg_contact_gap_mm_{finger}")(identity().fit(angles), angles, y) == pytest.approx(
            -np.mean(ds), abs=1e-5)
    # The mean scorer averages the fingers' means, not the frames.
    mean_of_means = np.mean([np.mean(ds) for ds in offsets.values()])
    assert mean_of_means != pytest.approx(np.mean([d for ds in offsets.values() for d in ds]), abs=1.0)
    assert get_scorer("neg_contact_gap_mm")(identity().fit(angles), angles, y) == pytest.approx(-mean_of_means,
                                                                                                abs=1e-5)


def test_a_finger_without_frames_scores_nan_and_the_mean_skips_it():
    angles, y = frames([("contact", "index", 2.0), ("contact", "index", 4.0), ("contact", "ring", 9.0)])
    fitted = identity().fit(angles)
    assert np.isnan(get_scorer("neg_contact_gap_mm_middle")(fitted, angles, y))
    assert np.isnan(get_scorer("neg_contact_gap_mm_pinky")(fitted, angles, y))
    assert get_scorer("neg_contact_gap_mm")(fitted, angles, y) == pytest.approx(-(3.0 + 9.0) / 2, abs=1e-5)
    table = contact_gaps(angles, y).set_index(["finger", "motion"])
    assert table.loc[("middle", "contact"), "n"] == 0 and np.isnan(table.loc[("middle", "contact"), "max_gap_mm"])


def test_without_any_contact_the_mean_scorer_raises_and_a_finger_scorer_is_nan():
    angles, y = frames([("contact", "index", 2.0)])
    y["motion"], y["finger"] = "flat", ""
    fitted = identity().fit(angles)
    with pytest.raises(ValueError, match="hold nothing for CalibrationScorer\\('contact_gap_mm'"):
        get_scorer("neg_contact_gap_mm")(fitted, angles, y)
    assert np.isnan(get_scorer("neg_contact_gap_mm_index")(fitted, angles, y))
    assert contact_gaps(angles, y)["n"].sum() == 0


def test_pinch_scorers_see_only_the_pinch_frames():
    angles, y = frames([("contact", "index", 10.0), ("pinch", "index", 2.0), ("pinch", "index", 4.0),
                        ("contact", "pinky", 6.0)])
    fitted = identity().fit(angles)
    assert get_scorer("neg_pinch_gap_mm_index")(fitted, angles, y) == pytest.approx(-3.0, abs=1e-5)
    assert get_scorer("neg_pinch_gap_mm")(fitted, angles, y) == pytest.approx(-3.0, abs=1e-5)  # only the index
    assert np.isnan(get_scorer("neg_pinch_gap_mm_pinky")(fitted, angles, y))
    # Over contact and pinch together: the index's three frames, then the mean with the pinky.
    assert get_scorer("neg_contact_gap_mm_index")(fitted, angles, y) == pytest.approx(-16.0 / 3, abs=1e-5)
    assert get_scorer("neg_contact_gap_mm")(fitted, angles, y) == pytest.approx(-(16.0 / 3 + 6.0) / 2, abs=1e-5)
    table = contact_gaps(angles, y).set_index(["finger", "motion"])
    assert table.loc[("index", "pinch"), "mean_gap_mm"] == pytest.approx(3.0, abs=1e-5)
    assert table.loc[("index", "contact"), "mean_gap_mm"] == pytest.approx(10.0, abs=1e-5)


def test_a_left_hand_is_the_mirror_image_and_is_asked_for():
    angles, y = frames([("contact", "middle", 5.0), ("pinch", "ring", 8.0)])
    left = y.copy()
    left.attrs["handedness"] = "left"
    pipe = make_pipeline(identity(), ScaledHand()).fit(angles)
    assert get_scorer("neg_contact_gap_mm")(pipe, angles, left) == pytest.approx(-6.5, abs=1e-5)
    assert pipe[-1].asked_ == ["left"]
    assert fitted_hand(identity(), "left") == HandModel(handedness="left")
    assert fitted_hand(identity()) == HandModel()
    # The mirror really is a mirror: the left thumb tip sits at minus the right one's y.
    right_pose, left_pose = (HandModel(handedness=h).forward_kinematics(angles) for h in ("right", "left"))
    assert np.allclose(left_pose.fingertips[..., 1], -right_pose.fingertips[..., 1])
    assert right_pose.fingertips[0, 0, 1] > 0


def test_the_last_step_with_a_hand_decides_the_hand_and_scales_the_gap():
    angles, y = flat_contacts()
    by_hand = np.mean([flat_gap_by_hand(f) for f in FINGERS])
    scorer = get_scorer("neg_contact_gap_mm")
    cases = {
        "no step has a hand": (make_pipeline(identity(), identity()), None),
        "one step": (make_pipeline(ScaledHand(1.2), identity()), 1.2),
        "the last of two": (make_pipeline(ScaledHand(1.2), ScaledHand(0.5)), 0.5),
        "not a pipeline": (ScaledHand(0.8), 0.8),
    }
    for what, (estimator, scale) in cases.items():
        estimator.fit(angles)
        assert scorer(estimator, angles, y) == pytest.approx(-(scale or 1.0) * by_hand, abs=1e-9), what
        expected = HandModel() if scale is None else HandModel().scaled(scale)
        assert fitted_hand(estimator, "right") == expected, what
    # A hand given to the scorer wins over the fitted one.
    given = CalibrationScorer("contact_gap_mm", hand=HandModel().scaled(2.0))
    assert given(ScaledHand(0.5).fit(angles), angles, y) == pytest.approx(-2.0 * by_hand, abs=1e-9)


def test_solved_contacts_in_a_scaled_hand_stay_closed_in_that_hand():
    big = HandModel().scaled(1.15)
    angles, y = frames([("contact", f, 3.0) for f in FINGERS], hand=big)
    assert get_scorer("neg_contact_gap_mm")(ScaledHand(1.15).fit(angles), angles, y) == pytest.approx(-3.0, abs=1e-5)
    # The default hand is the big one shrunk by 1 / 1.15, and so is every distance in it.
    assert get_scorer("neg_contact_gap_mm")(identity().fit(angles), angles, y) == pytest.approx(-3.0 / 1.15,
                                                                                                abs=1e-5)


def test_a_hand_model_that_returns_no_hand_model_is_refused():
    class Broken(ScaledHand):
        def hand_model(self, handedness=None):
            return {"scale": self.scale}

    with pytest.raises(TypeError, match="must return the glove_estimators.HandModel"):
        fitted_hand(make_pipeline(Broken(), identity()).fit(pd.DataFrame({"a": [0.0]})))


@pytest.mark.parametrize("call, error, message", [
    (lambda a, y: contact_gaps(a, y, motions=("flat",)), ValueError, "thumb touches a fingertip"),
    (lambda a, y: contact_gaps(a.iloc[:1], y), ValueError, "rows but y has"),
    (lambda a, y: contact_gaps(a.drop(columns=list(THUMB)), y), ValueError, "need the thumb's calibrated angles"),
    (lambda a, y: CalibrationScorer("abduction_rmse", finger="index"), ValueError, "needs metric='contact_gap_mm'"),
    (lambda a, y: CalibrationScorer("contact_gap_mm", finger="thumb"), ValueError, "one of index, middle"),
    (lambda a, y: CalibrationScorer("contact_gap_mm", motions=("zero_left",)), ValueError, "'contact', 'pinch'"),
])
def test_bad_input_gets_one_clear_error(call, error, message):
    angles, y = flat_contacts()
    with pytest.raises(error, match=message):
        call(angles, y)


def test_the_scorers_are_registered_and_work_in_cross_validate_with_nan():
    names = get_scorer_names()
    for stem in ("neg_contact_gap_mm", "neg_pinch_gap_mm"):
        assert {stem, *(f"{stem}_{f}" for f in FINGERS)} <= set(names)
    assert "neg_contact_error_mm" in names  # the truth-based scorer stays
    angles, y = frames([("contact", "index", 2.0), ("contact", "index", 2.0), ("pinch", "ring", 5.0),
                        ("pinch", "ring", 5.0)])
    y["repetition"] = [0, 1, 0, 1]
    folds = [(np.array([0, 2]), np.array([1, 3])), (np.array([1, 3]), np.array([0, 2]))]
    scores = cross_validate(identity(), angles, y, cv=folds, scoring={
        "gap": get_scorer("neg_contact_gap_mm"), "middle": get_scorer("neg_contact_gap_mm_middle"),
        "pinch_ring": get_scorer("neg_pinch_gap_mm_ring")}, error_score="raise")
    assert np.allclose(scores["test_gap"], -3.5, atol=1e-5)
    assert np.isnan(scores["test_middle"]).all()
    assert np.allclose(scores["test_pinch_ring"], -5.0, atol=1e-5)


def test_a_simulated_session_without_ground_truth_is_scored_and_compared(simulated_session):
    X, y = simulated_session(seed=1, n_repetitions=2)
    real = y.drop(columns=[c for c in y.columns if c.startswith("true_")])
    pipelines = comparison_pipelines(lut_resolution=16)
    table, gaps = compare(pipelines, X, real, cv=RepetitionSplit(2), return_contact_gaps=True)
    assert table.equals(compare(pipelines, X, real, cv=RepetitionSplit(2)))  # the abduction table is unchanged
    assert list(gaps.columns) == ["method", "fold", "finger", "motion", "mean_gap_mm", "median_gap_mm",
                                  "max_gap_mm", "n"]
    assert len(gaps) == len(pipelines) * 2 * len(FINGERS) * 2
    contact = gaps[gaps["motion"] == "contact"]
    assert (contact["n"] > 0).all() and (contact["mean_gap_mm"] > 0).all()
    # Each fold's row is the gap of that fold's fit on its test repetitions.
    train, test = next(RepetitionSplit(2).split(X, real))
    fitted = pipelines["linear"].fit(X.iloc[train], real.iloc[train])
    expected = contact_gaps(calibrated_frame(fitted, X.iloc[test]), real.iloc[test])
    mine = gaps[(gaps["method"] == "linear") & (gaps["fold"] == 0)].reset_index(drop=True)
    pd.testing.assert_frame_equal(mine.drop(columns=["method", "fold"]), expected)
    score = get_scorer("neg_contact_gap_mm")(fitted, X.iloc[test], real.iloc[test])
    per_finger = expected.groupby("finger")[["mean_gap_mm", "n"]].apply(pooled_mean_gap)
    assert score == pytest.approx(-per_finger.mean())


def test_the_user_guide_lists_every_scorer():
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "docs" / "user_guide.rst").read_text(encoding="utf-8")
    table = page[page.index("The scorers, by name"):page.index("The gap is measured in the hand")]
    listed = set(re.findall(r"``(\w+)``", table))
    suffixes = {f"_{f}" for f in FINGERS} | {"_index_middle", "_middle_ring", "_ring_pinky"}
    for name in get_scorer_names():
        stem = next((name[:-len(s)] for s in suffixes if name.endswith(s) and name[:-len(s)] in listed), name)
        assert stem in listed, f"add {name} to the scorer table of docs/user_guide.rst"
