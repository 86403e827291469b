"""The protocol definition: it speaks the label contract, and everything that records or fits reads it."""

from pathlib import Path

import pandas as pd
import pytest

import glove_estimators.io
from glove_estimators.hand import DEFAULT_LIMITS, LAYOUTS, PAIR_SENSORS, PAIRS
from glove_estimators.protocol import (
    FINGER_MOTIONS, MOTIONS, PAIR_MOTIONS, PROTOCOL, TEST_MOTIONS, TEST_STEPS, MotionStep, ProtocolTiming,
    check_labels, describe_protocol, how_to_record, motion_steps, motions_used_by, needed_motions, protocol_step,
)
from glove_estimators.evaluation import CALIBRATION_MOTIONS

CALIBRATORS = ("LinearFlexCalibrator", "LinearAbductionCalibrator", "RegressionCalibrator",
               "IsosurfaceAbductionCalibrator", "ThumbContactCalibrator")


@pytest.mark.parametrize("step", PROTOCOL, ids=lambda step: step.name)
def test_every_step_speaks_the_label_contract_and_names_real_joints(step):
    assert step.motion in MOTIONS
    assert bool(step.pair) == (step.motion in PAIR_MOTIONS) and (not step.pair or step.pair in PAIRS)
    assert bool(step.finger) == (step.motion in FINGER_MOTIONS)
    for joint in (*step.nominal, *step.moves, *step.still, *step.swept):
        assert joint in DEFAULT_LIMITS, joint
    assert not set(step.moves) & set(step.still)
    assert set(step.swept) <= set(step.moves)
    assert set(step.needed_by) <= set(step.used_by) <= set(CALIBRATORS)
    assert step.seconds() > 0
    text = step.instruction(wedge_deg=20.0)
    assert text and "{" not in text and text[0].isupper()
    assert ("20-degree wedge" in text) == step.motion.startswith("wedge_")


def test_every_motion_of_the_contract_is_a_step_once_per_pair_or_finger():
    assert {s.motion for s in PROTOCOL} == set(MOTIONS) - set(TEST_MOTIONS)
    assert {s.motion for s in TEST_STEPS} == set(TEST_MOTIONS)
    keys = [(s.motion, s.pair, s.finger) for s in PROTOCOL + TEST_STEPS]
    assert len(keys) == len(set(keys))
    for motion in PAIR_MOTIONS:
        assert sorted(s.pair for s in PROTOCOL + TEST_STEPS if s.motion == motion) == sorted(PAIRS)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_every_sensor_a_two_point_calibrator_owns_has_a_step_that_moves_it_to_a_nominal_angle(layout):
    layout = LAYOUTS[layout]
    for owner, calibrator in (("flex", "LinearFlexCalibrator"), ("abduction", "LinearAbductionCalibrator")):
        for sensor in layout.owned_by(owner):
            steps = [s for s in PROTOCOL if calibrator in s.used_by and sensor in s.moves and sensor in s.nominal]
            assert steps, (calibrator, sensor)


def test_the_calibrators_needs_are_what_every_fold_must_keep():
    assert needed_motions() == ("flat", "fist", "spread", "zero_left", "zero_both", "zero_right")
    assert CALIBRATION_MOTIONS == needed_motions()
    assert motions_used_by("LinearFlexCalibrator", needed_only=True) == ("flat", "fist")
    assert motions_used_by("LinearAbductionCalibrator", needed_only=True) == ("flat", "spread")
    # The thumb and wrist steps are optional for every calibrator.
    for motion in ("thumb_out", "thumb_across", "wrist_down", "wrist_sideways"):
        assert not protocol_step(motion).needed_by


def test_motion_steps_time_and_label_the_whole_protocol():
    timing = ProtocolTiming.from_seconds(hold_s=1.0, motion_s=2.0)
    steps = motion_steps(n_repetitions=2, sample_rate_hz=50.0, wedge_deg=20.0, timing=timing,
                         spread_deg={"index_middle": 31.0})
    assert len(steps) == 2 * len(PROTOCOL)
    assert [s.repetition for s in steps] == [0] * len(PROTOCOL) + [1] * len(PROTOCOL)
    by_name = {(s.motion, s.pair, s.finger): s for s in steps[:len(PROTOCOL)]}
    assert by_name["flat", "", ""].n_frames == 50 and by_name["zero_left", "ring_pinky", ""].n_frames == 100
    assert by_name["free", "", ""].n_frames == 150
    assert by_name["wedge_both", "middle_ring", ""].angles == {PAIR_SENSORS["middle_ring"]: 20.0}
    spread = by_name["spread", "", ""].angles
    assert spread["middle_index_abduction"] == 31.0  # measured
    assert spread["ring_middle_abduction"] == DEFAULT_LIMITS["ring_middle_abduction"].high  # the default
    assert by_name["wrist_down", "", ""].angles == {"wrist_pitch": DEFAULT_LIMITS["wrist_pitch"].high}
    assert [s.motion for s in motion_steps(1, motions=("fist", "flat"))] == ["flat", "fist"]
    # A glove without DIJ sensors gets the nominal angles of the sensors it has.
    names = LAYOUTS["cyberglove_18"].names
    flat = motion_steps(1, sensors=names)[0]
    assert set(flat.angles) == set(names)
    labels = pd.concat([s.labels(pd.RangeIndex(s.n_frames), names) for s in motion_steps(1, sensors=names)])
    assert check_labels(labels.reset_index(drop=True)) is not None


def test_motion_step_lives_in_the_protocol_and_io_re_exports_it():
    assert glove_estimators.io.MotionStep is MotionStep
    step = MotionStep("contact", 10, finger="ring")
    assert step.step is protocol_step("contact", finger="ring")
    with pytest.raises(ValueError, match="unknown motion 'wave'"):
        MotionStep("wave", 5)


def test_unknown_steps_are_refused_naming_the_motions():
    with pytest.raises(ValueError, match=r"the protocol has no step 'zero_left thumb_index'; its motions are flat"):
        protocol_step("zero_left", pair="thumb_index")
    assert how_to_record("fist") == f"the protocol step 'fist' ({protocol_step('fist').instruction()})"


def test_the_user_guide_table_is_generated_from_the_definition():
    rows = describe_protocol()
    assert [row[0].split("``")[1] for row in rows] == list(dict.fromkeys(s.motion for s in PROTOCOL))
    by_motion = {row[0].split("``")[1]: row for row in rows}
    assert protocol_step("wrist_down").instruction() in by_motion["wrist_down"][1]
    assert "Needed by IsosurfaceAbductionCalibrator" in by_motion["zero_both"][4]
    assert "the wedge angle" in by_motion["wedge_left"][3]
    assert "Held still: ``middle_mpj``" in by_motion["zero_left"][2]
    assert all(len(row) == 5 and all(row) for row in rows)
    user_guide = (Path(__file__).parents[2] / "docs" / "user_guide.rst").read_text(encoding="utf-8")
    assert ".. protocol-table::" in user_guide
