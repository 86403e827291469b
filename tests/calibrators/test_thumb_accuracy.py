"""The thumb calibration's targets (issue 12) on held-out repetitions of the v4 simulator.

Seeds 0-5 are the test's; the calibrator's defaults were chosen on seeds 100-109 and never on these. Each
seed's user has their own hand (link lengths and bases differing from the default model), thumb sensors that
read each other's joints, and contact and pinch poses that touch in that hand. The gaps are measured in each
pipeline's own fitted hand: the default hand model for the two-point baseline, the thumb step's
``hand_model()`` for the thumb pipeline. The thumb angles' RMSE against the simulator's truth is printed
(``pytest -s``) beside the two-point's, without a bound: closing contacts in the default hand need not give
the user's own angles.
"""

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from glove_estimators import HandModel, comparison_pipelines, get_layout
from glove_estimators.evaluation import RepetitionSplit, fitted_hand
from glove_estimators.calibrators._thumb import PUBLISHED_THUMB_RANGES
from glove_estimators.hand import FINGERS
from glove_estimators.protocol import CONTACT_MOTIONS

from .test_thumb import gap_per_finger

SEEDS = range(6)
PHYSICS = "v4"
THUMB = get_layout("cyberglove_22").owned_by("thumb")
#: The issue's target: at most this many mm of mean gap for every finger, and at most half the two-point's.
MAX_GAP_MM = 5.0
#: (seed, finger) where the target is not met, with the measured gap: an open shortfall, kept visible as a
#: strict expected failure (it must start failing the xfail the day the calibration meets it).
KNOWN_MISSES: dict = {}
#: Today's maxima before the per-finger corrections (issue 17): no finger may exceed them.
EARLIER_MAXIMA_MM = {"index": 2.3, "middle": 4.8, "ring": 7.8, "pinky": 4.6}


def thumb_rmse(angles, y, rows):
    """Per thumb angle, the RMSE in degrees against the simulator's truth on ``rows``."""
    return {s: float(np.sqrt(np.mean((angles.loc[rows, s] - y.loc[rows, f"true_{s}"]) ** 2))) for s in THUMB}


@pytest.fixture(scope="module", params=SEEDS, ids=lambda s: f"seed{s}")
def held_out(simulated_session, request):
    """Both pipelines fitted on two repetitions and applied to the third (RepetitionSplit's first fold)."""
    X, y = simulated_session(seed=request.param, n_repetitions=3, physics=PHYSICS)
    assert X.attrs["simulator"]["physics"] == PHYSICS
    train, test = next(RepetitionSplit(n_splits=3).split(X, y))
    pipelines = comparison_pipelines(lut_resolution=32, include_thumb=True)
    result = {"y": y.iloc[test], "seed": request.param}
    for name in ("isosurface", "thumb"):
        pipeline = pipelines[name].fit(X.iloc[train], y.iloc[train])
        result[name] = pipeline.transform(X.iloc[test])
        result[f"{name}_pipeline"] = pipeline
    hands = {name: fitted_hand(result[f"{name}_pipeline"], X.attrs["handedness"]) for name in ("isosurface", "thumb")}
    assert hands["isosurface"] == HandModel()  # no step of the baseline fits a hand
    result["two_point_gaps"] = gap_per_finger(hands["isosurface"], result["isosurface"], result["y"])
    result["thumb_gaps"] = gap_per_finger(hands["thumb"], result["thumb"], result["y"])
    # For the record, not bounded: the thumb pipeline's angles in the default hand, without its fitted link scale.
    print(f"\nseed {request.param}: thumb pipeline gaps in the default hand "
          f"{gap_per_finger(HandModel(), result['thumb'], result['y'])}")
    rows = result["y"]["motion"].isin(CONTACT_MOTIONS).to_numpy()
    print(f"\nseed {request.param}: gaps two-point {result['two_point_gaps']}, thumb {result['thumb_gaps']}; "
          f"thumb RMSE vs truth on contacts: two-point {thumb_rmse(result['isosurface'], result['y'], rows)}, "
          f"thumb {thumb_rmse(result['thumb'], result['y'], rows)}")
    return result


@pytest.mark.parametrize("finger", FINGERS)
def test_held_out_contact_gap_is_small_and_at_most_half_the_two_point(held_out, finger, request):
    miss = KNOWN_MISSES.get((held_out["seed"], finger))
    if miss:
        request.applymarker(pytest.mark.xfail(strict=True, reason=miss))
    thumb, two_point = held_out["thumb_gaps"][finger], held_out["two_point_gaps"][finger]
    assert thumb <= MAX_GAP_MM, (finger, thumb)
    assert thumb <= EARLIER_MAXIMA_MM[finger], (finger, thumb)
    assert thumb <= two_point / 2, (finger, thumb, two_point)


def test_the_finger_columns_are_the_baseline_bit_for_bit(held_out):
    others = [c for c in held_out["thumb"].columns if c not in THUMB]
    assert_array_equal(held_out["thumb"][others].to_numpy(), held_out["isosurface"][others].to_numpy(), strict=True)


def test_free_motion_keeps_the_thumb_within_its_limits(held_out):
    # The limits are the published ranges widened by what the training contacts reach, no longer the library's
    # static constraints (whose 0-60 degrees of thumb rotation is a guess of ours, where goniometry reports 80-90):
    # transform clips to them, and free motion stays near the two-point thumb inside them.
    free = (held_out["y"]["motion"] == "free").to_numpy()
    assert free.sum() > 100
    thumb = held_out["thumb_pipeline"][-1]
    for k, sensor in enumerate(THUMB):
        low, high = thumb.limits_[k]
        published = PUBLISHED_THUMB_RANGES[sensor]
        assert low <= published[0] and high >= published[1], sensor
        values = held_out["thumb"].loc[free, sensor]
        assert low <= values.min() and values.max() <= high, sensor
