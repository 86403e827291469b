"""Physics "v5": a hand the library does not know, as the test bench of a calibration (issue 17).

Each user has a :class:`ForeignHand`, with kinematics and ranges of its own; the thumb sensors cross-couple
with terms of their own; the thumb, palm-arch and wrist sensors run either way per glove; and the user
records the paper's protocol without the optional thumb and wrist postures.
"""

import dataclasses

import numpy as np
import pandas as pd
import pytest

from glove_estimators import HandModel
from glove_estimators.hand import DEFAULT_FINGER_BASES, DEFAULT_LIMITS, DEFAULT_LINK_LENGTHS, FINGERS, HAND_FINGERS
from glove_estimators.protocol import CONTACT_MOTIONS, TRUE_PREFIX
from glove_estimators.simulation import (
    DEFAULT_PHYSICS, FOREIGN_RANGES, PHYSICS, ForeignHand, ForeignHandSpreads, GloveSimulator, draw_foreign_hand,
)

from .test_thumb_physics import DG5_16_WITH_PALM_ARCH, session_digest

V5 = PHYSICS["v5"]

#: Chosen at the freeze, before any model was tuned on v5 (also on the docs' method page). Results on v5 are
#: published on the report seeds, where nothing is chosen; a model's defaults may be chosen on the tuning seeds.
REPORT_SEEDS = (500, 501, 502, 503, 504)
TUNING_SEEDS = tuple(range(600, 610))
THUMB = ("thumb_rotation", "thumb_abduction", "thumb_mpj", "thumb_ij")
THUMB_AND_WRIST = ("thumb_out", "thumb_across", "wrist_down", "wrist_sideways")


def truth(y):
    return pd.DataFrame({c[len(TRUE_PREFIX):]: y[c] for c in y.columns if c.startswith(TRUE_PREFIX)})


def rows_of(y, motion, finger):
    return ((y["motion"] == motion) & (y["finger"] == finger)).to_numpy()


def _rotated_y(yaw_deg):
    yaw = np.deg2rad(yaw_deg)
    return (-np.sin(yaw), np.cos(yaw), 0.0)


def library_geometry(**changes) -> ForeignHand:
    """A foreign hand with the library's default geometry and untilted axes, to compare the two kinematics."""
    fields = dict(
        link_lengths=dict(DEFAULT_LINK_LENGTHS), finger_bases={f: DEFAULT_FINGER_BASES[f] for f in FINGERS},
        finger_flex_tilts={f: 0.0 for f in FINGERS}, middle_share=0.0, arch_pivot=(0.0, 0.0, 0.0),
        arch_axis=(1.0, 0.0, 0.0), arch_ring_share=0.5, dij_per_pij=2.0 / 3.0,
        thumb_cmc=DEFAULT_FINGER_BASES["thumb"][0], thumb_base_yaw=DEFAULT_FINGER_BASES["thumb"][1],
        thumb_abduction_axis=(0.0, 0.0, 1.0), thumb_rotation_axis=_rotated_y(DEFAULT_FINGER_BASES["thumb"][1]),
        thumb_mpj_axis=(0.0, 0.0, 1.0), thumb_ij_axis=(0.0, 0.0, 1.0), thumb_twist_per_rotation=0.0,
        limits={a: (lim.low, lim.high) for a, lim in DEFAULT_LIMITS.items()})
    fields.update(changes)
    return ForeignHand(**fields)


def random_angles(n=60, seed=1):
    rng = np.random.default_rng(seed)
    return {a: rng.uniform(lim.low, lim.high, n) for a, lim in DEFAULT_LIMITS.items()}


# -- the registry ---------------------------------------------------------------------------

def test_v5_is_registered_and_v4_stays_the_default():
    assert DEFAULT_PHYSICS == "v4"
    assert V5.foreign_hand == ForeignHandSpreads() and V5.touching_contacts and V5.pinch_steps
    assert not V5.thumb_and_wrist_steps and PHYSICS["v4"].thumb_and_wrist_steps
    assert PHYSICS["v4"].foreign_hand is None and not PHYSICS["v4"].drawn_directions
    # v5's couplings are its own, not v4's three.
    assert V5.thumb_abduction_per_rotation == V5.thumb_rotation_per_abduction == V5.thumb_rotation_per_mpj == 0.0
    assert len(V5.thumb_couplings) >= 5


# -- frozen ------------------------------------------------------------------------------------

@pytest.mark.parametrize(("layout", "digest"), [
    ("cyberglove_22", "60c2594fa95dde45"), ("cyberglove_18", "04e1ed5c3a48bb79"),
    (DG5_16_WITH_PALM_ARCH, "af5b544bb790bb54"),
], ids=["cyberglove_22", "cyberglove_18", "5dt_16_with_palm_arch"])
def test_physics_v5_is_frozen(layout, digest):
    # Pinned at the freeze: every number reported on v5 was measured on these sessions' physics. The freeze
    # came before the 5DT's channel 14 became the thumb rotation: its glove of then keeps its digest (the
    # 5DT of now is pinned with the other physics in test_thumb_physics).
    assert session_digest(layout, "v5") == digest


def test_the_report_and_tuning_seeds_are_apart():
    assert len(REPORT_SEEDS) == 5 and not set(REPORT_SEEDS) & set(TUNING_SEEDS)


# -- the kinematics, against analytic cases -------------------------------------------------------

@pytest.mark.parametrize("handedness", ["right", "left"])
def test_at_the_library_geometry_the_foreign_kinematics_are_the_library_ones(handedness):
    # Written apart from HandModel, the foreign kinematics meet it where their geometries agree (no arch).
    angles = random_angles()
    angles["palm_arch"] = np.zeros(60)
    foreign = library_geometry(handedness=handedness).forward_kinematics(angles).joints
    library = HandModel(handedness=handedness).forward_kinematics(angles).joints
    np.testing.assert_allclose(foreign, library, atol=1e-9)


def test_the_metacarpal_pronates_as_the_thumb_rotates():
    # A pronation of k degrees per degree of rotation is the library hand's twist of -k (its twist turns the
    # metacarpal the positive way about its base-to-tip axis; a right thumb pronates the negative way).
    angles = random_angles()
    for k in (0.35, 0.65):
        foreign = library_geometry(thumb_twist_per_rotation=k).forward_kinematics(angles).joints[:, 0]
        library = HandModel(thumb_twist_per_rotation=-k).forward_kinematics(angles).joints[:, 0]
        np.testing.assert_allclose(foreign, library, atol=1e-9)


def test_the_palm_arch_flexes_the_ring_and_little_metacarpals_about_its_axis():
    # About an axis along x through (0, -10, 0), the knuckles turn by the arch (the ring by its share):
    # a knuckle at y below the axis moves palmwards (-z) by (y + 10) sin(angle).
    hand = library_geometry(arch_pivot=(0.0, -10.0, 0.0), arch_axis=(1.0, 0.0, 0.0), arch_ring_share=0.4)
    arch = np.array([0.0, 20.0, 30.0])
    knuckles = hand.forward_kinematics({"palm_arch": arch}).joints[:, 1:, 0]  # (3, 4 fingers, xyz)
    for k, finger in enumerate(FINGERS):
        (x, y, z), share = DEFAULT_FINGER_BASES[finger][0], {"ring": 0.4, "pinky": 1.0}.get(finger, 0.0)
        turn = np.deg2rad(share * arch)
        np.testing.assert_allclose(knuckles[:, k, 0], x)
        np.testing.assert_allclose(knuckles[:, k, 1], -10.0 + (y + 10.0) * np.cos(turn), atol=1e-9)
        np.testing.assert_allclose(knuckles[:, k, 2], (y + 10.0) * np.sin(turn), atol=1e-9)
    assert knuckles[2, 3, 2] < -5.0  # the little finger's knuckle drops with 30 degrees of arch


def test_a_flexing_finger_converges_towards_the_thumb_side_by_its_tilt():
    # Flexed 90 degrees at the MPJ with a flexion axis tilted by b, the straight finger points along
    # (0, sin b, -cos b) from its knuckle (yaw 0 here).
    tilt = 8.0
    bases = {f: (DEFAULT_FINGER_BASES[f][0], 0.0) for f in FINGERS}
    hand = library_geometry(finger_bases=bases, finger_flex_tilts={f: tilt for f in FINGERS})
    joints = hand.forward_kinematics({"pinky_mpj": [90.0]}).joints[0, 4]
    direction = np.array([0.0, np.sin(np.deg2rad(tilt)), -np.cos(np.deg2rad(tilt))])
    np.testing.assert_allclose(joints[3] - joints[0], direction * sum(DEFAULT_LINK_LENGTHS["pinky"]), atol=1e-9)


def test_a_missing_dij_follows_its_pij_by_the_hands_own_ratio():
    hand = library_geometry(dij_per_pij=0.6)
    given = hand.forward_kinematics({"index_pij": [50.0], "index_dij": [30.0]}).fingertips
    missing = hand.forward_kinematics({"index_pij": [50.0]}).fingertips
    np.testing.assert_allclose(given, missing, atol=1e-12)


def test_the_gap_without_the_other_fingers_is_the_full_kinematics_gap():
    hand = draw_foreign_hand(np.random.default_rng(3), "left")
    angles = random_angles(seed=4)
    tips = hand.forward_kinematics(angles).fingertips
    for k, finger in enumerate(FINGERS, start=1):
        np.testing.assert_allclose(hand.thumb_tip_gap(angles, finger), tips[:, 0] - tips[:, k], atol=1e-12)


# -- the drawn hands ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def drawn_hands():
    rng = np.random.default_rng(2024)
    return [draw_foreign_hand(rng) for _ in range(200)]


def _angle_deg(a, b):
    return np.degrees(np.arccos(np.clip(np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0)))


def test_the_thumb_base_and_axes_spread_as_far_as_the_physics_says(drawn_hands):
    library = library_geometry()
    offsets = np.array([np.subtract(h.thumb_cmc, library.thumb_cmc) for h in drawn_hands])
    assert np.abs(offsets).max() <= 8.0 + 1e-9 and np.abs(offsets).max(axis=0).min() > 7.0  # every axis, to +/-8
    for axis in ("thumb_abduction_axis", "thumb_rotation_axis"):
        tilts = np.array([_angle_deg(getattr(h, axis), getattr(library, axis)) for h in drawn_hands])
        assert tilts.max() <= 15.0 + 1e-6 and tilts.max() > 13.0 and np.median(tilts) > 4.0, axis


def test_each_link_length_is_drawn_on_its_own(drawn_hands):
    factors = np.array([[np.asarray(h.link_lengths[f]) / DEFAULT_LINK_LENGTHS[f] for f in HAND_FINGERS]
                        for h in drawn_hands]).reshape(len(drawn_hands), 15)
    assert np.abs(factors - 1).max() <= 0.1 + 1e-3 and np.abs(factors - 1).max() > 0.09
    # Not one scale: within every hand the 15 factors differ (uniform in +/-10 % has a spread of 5.8 %).
    assert factors.std(axis=1).min() > 0.02
    correlation = np.corrcoef(factors.T)[np.triu_indices(15, 1)]
    assert np.abs(correlation).max() < 0.3  # drawn independently of each other


def test_each_users_ranges_lie_within_the_published_spread(drawn_hands):
    assert set(FOREIGN_RANGES) == set(DEFAULT_LIMITS)  # a range for every joint the hand has
    for hand in drawn_hands:
        for joint, published in FOREIGN_RANGES.items():
            low, high = hand.limit(joint)
            assert low == published.low and published.high_least <= high <= published.high_most, joint
    rotation = [h.limit("thumb_rotation")[1] for h in drawn_hands]
    assert min(rotation) >= 80.0 and max(rotation) <= 90.0 and np.ptp(rotation) > 8.0
    # The library's own limits stay as they were: the foreign ranges live in the physics alone.
    assert DEFAULT_LIMITS["thumb_rotation"].high == 60.0 and DEFAULT_LIMITS["thumb_ij"].high == 80.0


def test_every_range_names_its_source():
    for joint, published in FOREIGN_RANGES.items():
        assert len(published.source) > 30, joint
    assert "Coert" in FOREIGN_RANGES["thumb_rotation"].source
    assert all("Barakat" in FOREIGN_RANGES[j].source for j in ("thumb_abduction", "thumb_mpj", "thumb_ij"))


def test_a_foreign_hand_refuses_a_joint_it_has_no_range_for(drawn_hands):
    with pytest.raises(KeyError, match="no range for 'elbow'"):
        drawn_hands[0].limit("elbow")


# -- sessions ---------------------------------------------------------------------------------

SEEDS = range(3)
LAYOUTS = ("cyberglove_22", "5dt_16")


@pytest.fixture(scope="module")
def sessions():
    out = {}
    for layout in LAYOUTS:
        for hand in ("right", "left"):
            for seed in SEEDS:
                sim = GloveSimulator(layout, hand, seed=seed, physics="v5")
                motions = ("flat", "fist", "free") + CONTACT_MOTIONS
                out[layout, hand, seed] = sim, sim.record_session(n_repetitions=1, include=motions)
    return out


def test_each_user_has_a_foreign_hand_of_their_own(sessions):
    hands = {seed: sessions["cyberglove_22", "right", seed][0].hand for seed in SEEDS}
    assert all(isinstance(h, ForeignHand) for h in hands.values()) and len({repr(h) for h in hands.values()}) == 3
    # The same seed is the same user whatever the glove.
    assert sessions["5dt_16", "right", 1][0].hand == hands[1]
    assert sessions["cyberglove_22", "left", 1][0].hand.handedness == "left"


@pytest.mark.parametrize("layout", LAYOUTS)
def test_every_contact_and_pinch_frame_touches_in_the_users_own_hand(sessions, layout):
    for hand in ("right", "left"):
        for seed in SEEDS:
            sim, (_, y) = sessions[layout, hand, seed]
            distances = sim.hand.forward_kinematics(truth(y)).thumb_tip_distances()
            for k, finger in enumerate(FINGERS):
                for motion in CONTACT_MOTIONS:
                    rows = rows_of(y, motion, finger)
                    assert rows.sum() > 100
                    assert distances[rows, k].max() <= 0.05, (layout, hand, seed, motion, finger)


def test_the_user_moves_within_their_own_ranges_and_past_the_librarys(sessions):
    reached = {a: 0.0 for a in THUMB}
    for (layout, hand, seed), (sim, (_, y)) in sessions.items():
        angles = truth(y)
        touching = y["motion"].isin(CONTACT_MOTIONS).to_numpy()
        for joint in angles.columns:
            low, high = sim.hand.limit(joint)
            if "abduction" in joint and joint != "thumb_abduction":
                low -= 3.0  # finger spreads may cross zero a little (adduction)
            # A contact is solved within the ranges; a fist may press up to 5 degrees past them (as in v4).
            assert angles.loc[touching, joint].between(low, high).all(), (layout, hand, seed, joint)
            assert angles[joint].between(low, high + 5.0).all(), (layout, hand, seed, joint)
        for a in THUMB:
            reached[a] = max(reached[a], angles[a].max())
    # The thumb rotates past the library's 60 degrees: the ranges are the foreign hand's.
    assert reached["thumb_rotation"] > 75.0 and reached["thumb_ij"] > DEFAULT_LIMITS["thumb_ij"].high


def test_the_5dt_measures_the_foreign_thumbs_rotation(sessions):
    sim, (X, y) = sessions["5dt_16", "right", 0]
    assert "thumb_rotation" in X.columns and TRUE_PREFIX + "thumb_rotation" in y.columns
    assert sim.donning["direction"]["thumb_rotation"] in (-1, 1)  # one of the drawn directions


def test_the_counts_follow_each_sensors_own_direction(sessions):
    sim, (_, y) = sessions["cyberglove_22", "right", 0]
    base = {a: np.zeros(2) for a in truth(y).columns}
    for sensor in sim.layout.sensors:
        if sensor.neighbours is not None:
            continue
        moved = dict(base, **{sensor.name: np.array([0.0, 20.0])})
        counts = sim.noise_free_counts(moved)[sensor.name].to_numpy()
        assert np.sign(counts[1] - counts[0]) == sim.donning["direction"][sensor.name], sensor.name


def test_the_unlabelled_sensors_directions_are_drawn_per_glove():
    # The direction draw does not depend on the hand: the library's default hand keeps this test quick.
    quick = dataclasses.replace(V5, foreign_hand=None)
    layout_directions = {s.name: s.direction for s in GloveSimulator("cyberglove_22", physics="v4").layout.sensors}
    drawn = {name: set() for name in V5.drawn_directions}
    for seed in range(24):
        directions = GloveSimulator("cyberglove_22", seed=seed, physics=quick).donning["direction"]
        for name, direction in directions.items():
            if name in drawn:
                drawn[name].add(direction)
            else:
                assert direction == layout_directions[name], name  # the labelled sensors keep the layout's
    assert all(found == {-1, 1} for found in drawn.values()), drawn


def test_the_thumb_couplings_are_recovered_from_the_noise_free_counts(sessions):
    # Regressed on the true thumb angles, each thumb sensor's noise-free counts give its own gain and this
    # glove's draw of each coupling of v5 (counts per degree in its own direction), and nothing else.
    gloves = []
    for seed in SEEDS:
        sim, (_, y) = sessions["cyberglove_22", "right", seed]
        angles = {a: truth(y)[a].to_numpy() for a in truth(y).columns}
        counts = sim.noise_free_counts(angles)
        design = np.column_stack([np.ones(len(y))] + [angles[a] for a in THUMB])
        drawn = {(sensor, joint): c for sensor, joint, c in sim.donning["thumb_couplings"]}
        for sensor in THUMB:
            slopes, *_ = np.linalg.lstsq(design, counts[sensor].to_numpy() / sim.count_scale
                                         * sim.donning["direction"][sensor], rcond=None)
            for joint, slope in zip(THUMB, slopes[1:], strict=True):
                expected = sim.donning["gain"][sensor] if joint == sensor else drawn.get((sensor, joint), 0.0)
                assert slope == pytest.approx(expected, abs=1e-6), (seed, sensor, joint)
        gloves.append(drawn)
    nominal = {(sensor, joint): c for sensor, joint, c in V5.thumb_couplings}
    assert set(gloves[0]) == set(nominal)
    for key, c in nominal.items():
        values = [g[key] for g in gloves]
        assert np.ptp(values) > 0.01 and all(np.sign(v) == np.sign(c) for v in values), key


def test_v5_records_the_papers_protocol_without_the_thumb_and_wrist_postures():
    quick = dataclasses.replace(V5, foreign_hand=None, touching_contacts=False)
    sim = GloveSimulator("cyberglove_22", seed=1, physics=quick)
    motions = ("flat", "fist") + THUMB_AND_WRIST
    _, y = sim.record_session(n_repetitions=1, include=motions)
    assert set(y["motion"]) == {"flat", "fist"}
    _, y = sim.record_session(n_repetitions=1, include=motions, thumb_and_wrist_steps=True)
    assert set(y["motion"]) == set(motions)


def test_the_optional_postures_reach_most_of_the_users_own_range():
    sim = GloveSimulator("cyberglove_22", seed=1, physics="v5")
    _, y = sim.record_session(n_repetitions=1, include=("thumb_across", "wrist_down"), thumb_and_wrist_steps=True)
    for motion, joint in (("thumb_across", "thumb_rotation"), ("wrist_down", "wrist_pitch")):
        held = y.loc[y["motion"] == motion, TRUE_PREFIX + joint].median()
        assert 0.8 * sim.hand.limit(joint)[1] < held <= sim.hand.limit(joint)[1], (motion, held)
