"""The hand model: static constraints and forward kinematics against poses computed by hand.

Expected positions are written out with trigonometry from the documented link
lengths and finger bases (the module's DEFAULT_* tables, or a geometry the test
passes in), never by calling the code under test.
"""

import math

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from glove_estimators.hand import (
    CYBERGLOVE_22, DEFAULT_FINGER_BASES, DEFAULT_LIMITS, DEFAULT_LINK_LENGTHS, DIJ_PER_PIJ, HAND_FINGERS,
    HandModel, HandPose,
)

FINGERS = ("index", "middle", "ring", "pinky")
ATOL = 1e-9

# A made-up geometry with round numbers, so that the expected joints are easy to write down.
ROUND_BASES = {"thumb": ((20.0, 30.0, -10.0), 30.0), "index": ((80.0, 20.0, 0.0), 0.0),
               "middle": ((85.0, 0.0, 0.0), 0.0), "ring": ((80.0, -20.0, 0.0), 0.0),
               "pinky": ((70.0, -40.0, 0.0), 0.0)}
ROUND_LINKS = {f: (40.0, 30.0, 20.0) for f in HAND_FINGERS}


def round_hand(**kwargs):
    return HandModel(link_lengths=ROUND_LINKS, finger_bases=ROUND_BASES, **kwargs)


def add(p, length, direction):
    return tuple(a + length * d for a, d in zip(p, direction, strict=True))


def finger_index(finger):
    return HAND_FINGERS.index(finger)


# -- static constraints ---------------------------------------------------------

def test_default_limits_cover_every_calibrated_angle_with_a_source():
    assert set(CYBERGLOVE_22.names) <= set(DEFAULT_LIMITS)
    for name, lim in DEFAULT_LIMITS.items():
        assert lim.low < lim.high, name
        assert lim.source, name


def test_default_limits_are_read_only():
    with pytest.raises(TypeError):
        DEFAULT_LIMITS["index_mpj"] = (0.0, 1.0)


def test_limit_reads_the_defaults():
    hand = HandModel()
    for name, lim in DEFAULT_LIMITS.items():
        assert hand.limit(name) == (lim.low, lim.high)
    assert hand.limit("index_mpj") == (0.0, 90.0)


def test_limits_are_overridable_per_user():
    user = HandModel(limits={"index_mpj": (-5, 100), "middle_index_abduction": (0.0, 24.0)})
    assert user.limit("index_mpj") == (-5.0, 100.0)
    assert all(isinstance(v, float) for v in user.limit("index_mpj"))
    assert user.limit("middle_index_abduction") == (0.0, 24.0)
    # Other angles and other users keep the defaults.
    assert user.limit("ring_mpj") == (DEFAULT_LIMITS["ring_mpj"].low, DEFAULT_LIMITS["ring_mpj"].high)
    assert HandModel().limit("index_mpj") == (DEFAULT_LIMITS["index_mpj"].low, DEFAULT_LIMITS["index_mpj"].high)
    assert DEFAULT_LIMITS["index_mpj"].high == 90.0


@pytest.mark.parametrize("limits, match", [
    ({"index_knuckle": (0.0, 90.0)}, "unknown joint angle 'index_knuckle'"),
    ({"index_mpj": (90.0, 0.0)}, "low < high"),
    ({"index_mpj": (45.0, 45.0)}, "low < high"),
    ({"index_mpj": (float("nan"), 90.0)}, "index_mpj"),
    ({"index_mpj": (0.0, float("inf"))}, "index_mpj"),
    ({"index_mpj": (-float("inf"), 90.0)}, "index_mpj"),
], ids=["unknown-angle", "reversed", "empty", "nan", "inf-high", "inf-low"])
def test_bad_limit_overrides_are_refused(limits, match):
    # A static constraint is the angle a two-point calibration maps a reading to:
    # it must be a finite, non-empty interval of a known angle.
    with pytest.raises(ValueError, match=match):
        HandModel(limits=limits)


def test_unknown_angle_has_no_limit():
    with pytest.raises(KeyError, match="index_knuckle"):
        HandModel().limit("index_knuckle")


def test_bad_handedness_is_refused():
    with pytest.raises(ValueError, match="handedness"):
        HandModel(handedness="both")


# -- forward kinematics: fingers ----------------------------------------------

def test_pose_shape():
    pose = HandModel().forward_kinematics(pd.DataFrame({"index_mpj": [0.0, 45.0, 90.0]}))
    assert pose.joints.shape == (3, 5, 4, 3)
    assert pose.fingertips.shape == (3, 5, 3)
    assert pose.thumb_tip_distances().shape == (3, 4)


@pytest.mark.parametrize("finger", FINGERS)
def test_straight_finger_with_default_geometry(finger):
    # Zero flexion and abduction: the three links lie end to end along the base yaw, in the palm plane.
    (x, y, z), yaw_deg = DEFAULT_FINGER_BASES[finger]
    l1, l2, l3 = DEFAULT_LINK_LENGTHS[finger]
    direction = (math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg)), 0.0)
    j1 = add((x, y, z), l1, direction)
    j2 = add(j1, l2, direction)
    tip = add(j2, l3, direction)
    pose = HandModel().forward_kinematics({f"{finger}_mpj": 0.0})
    np.testing.assert_allclose(pose.joints[0, finger_index(finger)], [(x, y, z), j1, j2, tip], atol=ATOL)


def test_straight_index_tip_by_the_numbers():
    # Index base (84, 24, 0) mm at 4 degrees, links 46.6 + 27.2 + 18.4 = 92.2 mm.
    tip = (84.0 + 92.2 * math.cos(math.radians(4.0)), 24.0 + 92.2 * math.sin(math.radians(4.0)), 0.0)
    pose = HandModel().forward_kinematics({"index_mpj": [0.0]})
    np.testing.assert_allclose(pose.fingertips[0, 1], tip, atol=1e-9)
    assert np.linalg.norm(pose.fingertips[0, 1] - pose.joints[0, 1, 0]) == pytest.approx(92.2)


@pytest.mark.parametrize("finger", FINGERS)
def test_mpj_at_90_degrees_points_the_finger_into_the_palm(finger):
    # +z is out of the back of the hand, so a 90-degree MPJ with straight PIJ/DIJ points the finger along -z.
    base, _ = ROUND_BASES[finger]
    j1 = add(base, 40.0, (0.0, 0.0, -1.0))
    j2 = add(j1, 30.0, (0.0, 0.0, -1.0))
    tip = add(j2, 20.0, (0.0, 0.0, -1.0))
    angles = {f"{finger}_mpj": [90.0], f"{finger}_pij": [0.0], f"{finger}_dij": [0.0]}
    pose = round_hand().forward_kinematics(angles)
    np.testing.assert_allclose(pose.joints[0, finger_index(finger)], [base, j1, j2, tip], atol=ATOL)
    # The other fingers stay straight.
    other = "middle" if finger != "middle" else "index"
    straight_tip = add(ROUND_BASES[other][0], 90.0, (1.0, 0.0, 0.0))
    np.testing.assert_allclose(pose.fingertips[0, finger_index(other)], straight_tip, atol=ATOL)


def test_90_degree_mpj_with_default_geometry_drops_the_whole_finger_below_its_base():
    (x, y, z), _ = DEFAULT_FINGER_BASES["index"]
    length = sum(DEFAULT_LINK_LENGTHS["index"])
    pose = HandModel().forward_kinematics({"index_mpj": 90.0, "index_pij": 0.0, "index_dij": 0.0})
    np.testing.assert_allclose(pose.fingertips[0, 1], (x, y, z - length), atol=ATOL)


def test_flexion_accumulates_along_the_chain():
    # MPJ 30, PIJ 60, DIJ 90: the links point at 30, 90 and 180 degrees of flexion.
    pose = round_hand().forward_kinematics({"middle_mpj": 30.0, "middle_pij": 60.0, "middle_dij": 90.0})
    base = ROUND_BASES["middle"][0]
    j1 = add(base, 40.0, (math.cos(math.radians(30)), 0.0, -math.sin(math.radians(30))))
    j2 = add(j1, 30.0, (0.0, 0.0, -1.0))
    tip = add(j2, 20.0, (-1.0, 0.0, 0.0))
    np.testing.assert_allclose(pose.joints[0, 2], [base, j1, j2, tip], atol=ATOL)


def test_missing_dij_follows_its_pij():
    # An 18-sensor glove has no DIJ: the model bends it by DIJ_PER_PIJ (2/3) of the PIJ.
    assert DIJ_PER_PIJ == pytest.approx(2.0 / 3.0)
    pose = round_hand().forward_kinematics({"ring_mpj": 0.0, "ring_pij": 45.0})
    base = ROUND_BASES["ring"][0]
    j1 = add(base, 40.0, (1.0, 0.0, 0.0))
    j2 = add(j1, 30.0, (math.cos(math.radians(45)), 0.0, -math.sin(math.radians(45))))
    tip = add(j2, 20.0, (math.cos(math.radians(75)), 0.0, -math.sin(math.radians(75))))
    np.testing.assert_allclose(pose.joints[0, 3], [base, j1, j2, tip], atol=ATOL)


def test_known_abduction_turns_the_index_towards_the_thumb():
    # 20 degrees of middle-index spread on the default hand: the index yaws from 4 to 24 degrees.
    (x, y, z), yaw_deg = DEFAULT_FINGER_BASES["index"]
    length = sum(DEFAULT_LINK_LENGTHS["index"])
    yaw = math.radians(yaw_deg + 20.0)
    pose = HandModel().forward_kinematics({"middle_index_abduction": 20.0})
    np.testing.assert_allclose(pose.fingertips[0, 1], (x + length * math.cos(yaw), y + length * math.sin(yaw), z),
                               atol=ATOL)
    # The middle finger has no abduction of its own.
    (mx, my, mz), myaw = DEFAULT_FINGER_BASES["middle"]
    mlength = sum(DEFAULT_LINK_LENGTHS["middle"])
    np.testing.assert_allclose(
        pose.fingertips[0, 2],
        (mx + mlength * math.cos(math.radians(myaw)), my + mlength * math.sin(math.radians(myaw)), mz), atol=ATOL)


def test_known_abductions_spread_ring_and_pinky_away_from_the_middle():
    # Ring-middle 10 and pinky-ring 15: the ring turns ulnar (-y) by 10, the pinky by 10 + 15.
    pose = round_hand().forward_kinematics({"ring_middle_abduction": 10.0, "pinky_ring_abduction": 15.0})
    ring_base, pinky_base = ROUND_BASES["ring"][0], ROUND_BASES["pinky"][0]
    ring_tip = add(ring_base, 90.0, (math.cos(math.radians(-10)), math.sin(math.radians(-10)), 0.0))
    pinky_tip = add(pinky_base, 90.0, (math.cos(math.radians(-25)), math.sin(math.radians(-25)), 0.0))
    np.testing.assert_allclose(pose.fingertips[0, 3], ring_tip, atol=ATOL)
    np.testing.assert_allclose(pose.fingertips[0, 4], pinky_tip, atol=ATOL)
    np.testing.assert_allclose(pose.fingertips[0, 1], add(ROUND_BASES["index"][0], 90.0, (1, 0, 0)), atol=ATOL)


def test_the_angle_between_straight_fingers_grows_by_the_abduction():
    def angle_between(pose, a, b):
        u = pose.fingertips[0, a] - pose.joints[0, a, 0]
        v = pose.fingertips[0, b] - pose.joints[0, b, 0]
        return math.degrees(math.acos(np.dot(u, v) / np.linalg.norm(u) / np.linalg.norm(v)))

    hand = HandModel()
    flat = hand.forward_kinematics({"middle_index_abduction": 0.0})
    spread = hand.forward_kinematics({"middle_index_abduction": 17.0})
    assert angle_between(spread, 1, 2) - angle_between(flat, 1, 2) == pytest.approx(17.0)


# -- forward kinematics: thumb ----------------------------------------------

def test_straight_thumb_lies_along_its_base_yaw():
    (x, y, z), yaw_deg = DEFAULT_FINGER_BASES["thumb"]
    l1, l2, l3 = DEFAULT_LINK_LENGTHS["thumb"]
    direction = (math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg)), 0.0)
    j1 = add((x, y, z), l1, direction)
    j2 = add(j1, l2, direction)
    tip = add(j2, l3, direction)
    pose = HandModel().forward_kinematics({"thumb_mpj": 0.0})
    np.testing.assert_allclose(pose.joints[0, 0], [(x, y, z), j1, j2, tip], atol=ATOL)


def test_thumb_flexion_turns_towards_the_ulnar_side_and_rotation_turns_it_palmwards():
    # Round geometry: thumb base (20, 30, -10), metacarpal at 30 degrees yaw.
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    base = ROUND_BASES["thumb"][0]
    j1 = add(base, 40.0, (c, s, 0.0))
    # 90 degrees of MPJ flexion in the palm plane turns the distal links by -90 degrees of yaw.
    j2 = add(j1, 30.0, (s, -c, 0.0))
    tip = add(j2, 20.0, (s, -c, 0.0))
    pose = round_hand().forward_kinematics({"thumb_mpj": 90.0})
    np.testing.assert_allclose(pose.joints[0, 0], [base, j1, j2, tip], atol=ATOL)
    # A 90-degree rotation tips the metacarpal straight down into the palm (-z); the flexion
    # still turns the distal links across the palm, towards -y.
    rolled = round_hand().forward_kinematics({"thumb_mpj": 90.0, "thumb_rotation": 90.0})
    k1 = add(base, 40.0, (0.0, 0.0, -1.0))
    k2 = add(k1, 30.0, (s, -c, 0.0))
    np.testing.assert_allclose(rolled.joints[0, 0], [base, k1, k2, add(k2, 20.0, (s, -c, 0.0))], atol=ATOL)
    # 45 degrees of rotation alone: the metacarpal leaves the palm plane at 45 degrees, palmwards.
    half = round_hand().forward_kinematics({"thumb_rotation": 45.0})
    r = math.sqrt(0.5)
    np.testing.assert_allclose(half.joints[0, 0, 1], add(base, 40.0, (r * c, r * s, -r)), atol=ATOL)


# -- mirroring and distances ---------------------------------------------------

def test_left_hand_is_the_right_hand_mirrored_in_y():
    rng = np.random.default_rng(7)
    angles = pd.DataFrame({name: rng.uniform(lim.low, lim.high, 25) for name, lim in DEFAULT_LIMITS.items()})
    right = HandModel(handedness="right").forward_kinematics(angles).joints
    left = HandModel(handedness="left").forward_kinematics(angles).joints
    np.testing.assert_allclose(left[..., 0], right[..., 0], atol=ATOL)
    np.testing.assert_allclose(left[..., 1], -right[..., 1], atol=ATOL)
    np.testing.assert_allclose(left[..., 2], right[..., 2], atol=ATOL)
    # Hand-computed: the left straight index tip is the right one with y negated.
    (x, y, z), yaw_deg = DEFAULT_FINGER_BASES["index"]
    length = sum(DEFAULT_LINK_LENGTHS["index"])
    tip = HandModel(handedness="left").forward_kinematics({"index_mpj": 0.0}).fingertips[0, 1]
    np.testing.assert_allclose(tip, (x + length * math.cos(math.radians(yaw_deg)),
                                     -(y + length * math.sin(math.radians(yaw_deg))), z), atol=ATOL)


def test_thumb_tip_distances_of_a_constructed_pose():
    joints = np.zeros((1, 5, 4, 3))
    tips = [(0, 0, 0), (3, 4, 0), (0, 0, 12), (1, 2, 2), (-6, 0, -8)]
    joints[0, :, -1, :] = tips
    np.testing.assert_allclose(HandPose(joints).thumb_tip_distances(), [[5.0, 12.0, 3.0, 10.0]])


def test_thumb_tip_distances_of_the_flat_hand():
    def straight_tip(finger):
        (x, y, z), yaw_deg = DEFAULT_FINGER_BASES[finger]
        length = sum(DEFAULT_LINK_LENGTHS[finger])
        return np.array([x + length * math.cos(math.radians(yaw_deg)), y + length * math.sin(math.radians(yaw_deg)), z])

    thumb = straight_tip("thumb")
    expected = [math.dist(thumb, straight_tip(f)) for f in FINGERS]
    pose = HandModel().forward_kinematics({"thumb_mpj": [0.0, 0.0]})
    np.testing.assert_allclose(pose.thumb_tip_distances(), [expected, expected], atol=1e-9)
    # Mirroring does not change distances.
    left = HandModel(handedness="left").forward_kinematics({"thumb_mpj": [0.0]})
    np.testing.assert_allclose(left.thumb_tip_distances()[0], expected, atol=1e-9)


def test_mapping_and_dataframe_inputs_agree():
    angles = {"index_mpj": [10.0, 50.0], "thumb_rotation": [5.0, 30.0], "palm_arch": [0.0, 20.0]}
    from_mapping = HandModel().forward_kinematics(angles).joints
    from_frame = HandModel().forward_kinematics(pd.DataFrame(angles)).joints
    np.testing.assert_array_equal(from_mapping, from_frame)


@pytest.mark.parametrize("factor", [0.8, 1.0, 1.23])
def test_a_scaled_hand_is_the_same_hand_factor_times_as_large(factor):
    rng = np.random.default_rng(5)
    angles = {name: rng.uniform(low, high, 20) for name, (low, high) in
              ((n, HandModel().limit(n)) for n in ("thumb_rotation", "thumb_mpj", "thumb_ij", "thumb_abduction",
                                                    "index_mpj", "ring_pij", "middle_index_abduction", "palm_arch"))}
    for handedness in ("right", "left"):
        hand = HandModel(handedness=handedness)
        joints = hand.forward_kinematics(angles).joints
        assert_allclose(hand.scaled(factor).forward_kinematics(angles).joints, factor * joints, atol=1e-9)
        assert hand.scaled(factor).handedness == handedness
    with pytest.raises(ValueError, match="positive"):
        HandModel().scaled(0.0)


def test_a_hand_scaled_without_its_palm_keeps_the_finger_bases_and_grows_each_chain_from_them():
    angles = {"thumb_rotation": [40.0], "thumb_mpj": [20.0], "index_mpj": [30.0], "ring_pij": [50.0]}
    joints = HandModel().forward_kinematics(angles).joints
    scaled = HandModel().scaled(1.2, palm=False).forward_kinematics(angles).joints
    bases = joints[:, :, :1]
    assert_allclose(scaled[:, :, :1], bases, atol=1e-12)
    assert_allclose(scaled - bases, 1.2 * (joints - bases), atol=1e-9)


@pytest.mark.parametrize("handedness", ["right", "left"])
@pytest.mark.parametrize("with_dij", [True, False])
def test_the_thumb_tip_gap_is_forward_kinematics_to_the_bit(handedness, with_dij):
    # The touch solver's inner loop computes two chains instead of five; the simulator's sessions are pinned by
    # digest, so the numbers must be the full model's exactly.
    rng = np.random.default_rng(7)
    names = [n for n in CYBERGLOVE_22.names if with_dij or not n.endswith("_dij")]
    angles = {n: rng.uniform(-20.0, 80.0, 500) for n in names}
    hand = HandModel(handedness=handedness)
    tips = hand.forward_kinematics(angles).fingertips
    for k, finger in enumerate(FINGERS, start=1):
        assert_array_equal(hand.thumb_tip_gap(angles, finger), tips[:, 0] - tips[:, k])
