"""Sensors that run against the layout's direction are learned or named, never silently inverted (issue 17).

On physics "v5" each glove's thumb rotation, thumb abduction, palm arch and wrist sensors run either way, and
its recordings follow the paper's protocol only (no ``thumb_out`` or ``thumb_across`` posture), so the two-point
line of a thumb rotation or abduction sensor takes its direction from the layout. Seeds (tuning seeds of "v5",
never report seeds): 602's glove runs its thumb rotation, thumb abduction and palm arch sensors the other way;
607's runs none of them the other way. Which way a sensor runs is read here from the session itself (the sign of
its counts' correlation with the truth, against the layout's direction), not from the simulator's internals.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from glove_estimators import HandModel, comparison_pipelines, get_layout
from glove_estimators.calibrators import CalibrationWarning
from glove_estimators.evaluation import RepetitionSplit
from glove_estimators.hand import FINGERS

from .test_thumb import gap_per_finger

LAYOUT = get_layout("cyberglove_22")
REVERSED_GLOVE, PLAIN_GLOVE = 602, 607
#: The v5 contact target (issue 17): worst per-finger mean gap on held-out repetitions.
MAX_GAP_MM = 4.0


def runs_the_other_way(X, y, sensor):
    """Whether the sensor's counts fall as its joint's true angle rises, against the layout's direction."""
    return np.corrcoef(X[sensor], y[f"true_{sensor}"])[0, 1] * LAYOUT[sensor].direction < 0


@pytest.fixture(scope="module", params=[REVERSED_GLOVE, PLAIN_GLOVE], ids=["reversed", "plain"])
def fitted(simulated_session, request):
    X, y = simulated_session(seed=request.param, n_repetitions=2, physics="v5")
    train, test = next(RepetitionSplit(n_splits=2).split(X, y))
    pipeline = comparison_pipelines(lut_resolution=16, include_thumb=True)["thumb"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pipeline.fit(X.iloc[train], y.iloc[train])
    thumb_warnings = [str(w.message) for w in caught if "ThumbContactCalibrator" in str(w.message)]
    return {"seed": request.param, "X": X, "y": y, "test": test, "pipeline": pipeline, "warnings": thumb_warnings,
            "angles": pipeline.transform(X.iloc[test])}


def test_the_sessions_are_the_gloves_the_tests_say(fitted):
    X, y = fitted["X"], fitted["y"]
    expected = fitted["seed"] == REVERSED_GLOVE
    for sensor in ("thumb_rotation", "thumb_abduction", "palm_arch"):
        assert runs_the_other_way(X, y, sensor) == expected, sensor


def test_a_reversed_thumb_sensor_is_found_by_the_contacts_and_named_in_the_one_warning(fitted):
    X, y = fitted["X"], fitted["y"]
    thumb = fitted["pipeline"][-1]
    reversed_ = [s for s in ("thumb_rotation", "thumb_abduction") if runs_the_other_way(X, y, s)]
    assert thumb.reversed_sensors_ == reversed_
    if reversed_:
        assert len(fitted["warnings"]) == 1
        message = fitted["warnings"][0]
        assert "thumb_rotation, thumb_abduction run(s) against the direction" in message
        assert "'thumb_out', 'thumb_across'" in message or "'thumb_across', 'thumb_out'" in message
    else:
        assert fitted["warnings"] == []


def test_a_reversed_thumb_sensor_closes_the_held_out_contacts_as_well_as_a_plain_one(fitted):
    gaps = gap_per_finger(HandModel(), fitted["angles"], fitted["y"].iloc[fitted["test"]])
    assert max(gaps.values()) <= MAX_GAP_MM, gaps
    assert set(gaps) == set(FINGERS)


def test_a_reversed_palm_sensor_is_calibrated_the_right_way_round(fitted):
    # The palm arch's second point is the fist's, a labelled posture: its direction is learned, not assumed.
    y = fitted["y"].iloc[fitted["test"]]
    correlation = np.corrcoef(fitted["angles"]["palm_arch"], y["true_palm_arch"])[0, 1]
    assert correlation > 0.95, correlation
