"""The coupling analysis of the paper's section 4 (Tables 1-3): hand-computed cases,
refusals, and the simulator landing in the paper's range."""

import math

import numpy as np
import pandas as pd
import pytest

from glove_estimators.evaluation import (
    PAPER_TABLES, coupling_statistics, coupling_table, paper_coupling_comparison, sensor_workspace,
)
from glove_estimators.recordings import LabelError
from glove_estimators.simulation import GloveSimulator

#: The simulator physics the paper-range checks below were measured on.
PHYSICS = "v2"

MPJ = ["index_mpj", "middle_mpj", "ring_mpj", "pinky_mpj"]
ABDUCTION = ["middle_index_abduction", "ring_middle_abduction", "pinky_ring_abduction"]
PAIR_OF = dict(zip(ABDUCTION, ["index_middle", "middle_ring", "ring_pinky"], strict=True))
FINGER_OF = dict(zip(MPJ, ["index", "middle", "ring", "pinky"], strict=True))
SEEDS = range(5)
# The motions the three experiments and their workspaces read.
COUPLING_MOTIONS = ("flat", "fist", "spread", "zero_left", "zero_both", "zero_right", "abduct_sweep", "hold_still")


# -- coupling_statistics and sensor_workspace by hand ------------------------------

def test_coupling_statistics_of_a_hand_computed_case():
    # Readings 3, 7, 5, 9, 1 in a workspace of 20 counts: max - min = 8, mean 5,
    # squared deviations 4 + 4 + 0 + 16 + 16 = 40 over 5 samples (population sd, as documented).
    stats = coupling_statistics([3.0, 7.0, 5.0, 9.0, 1.0], workspace=20.0)
    assert set(stats) == {"ws", "tv", "tv_%", "sd", "sd_%"}
    assert stats["ws"] == 20.0
    assert stats["tv"] == pytest.approx(8.0)
    assert stats["tv_%"] == pytest.approx(40.0)
    assert stats["sd"] == pytest.approx(math.sqrt(8.0))
    assert stats["sd_%"] == pytest.approx(100 * math.sqrt(8.0) / 20.0)


def test_constant_readings_have_no_coupling():
    stats = coupling_statistics(np.full(50, 117.0), workspace=130.0)
    assert stats["tv"] == 0.0 and stats["sd"] == 0.0 and stats["tv_%"] == 0.0 and stats["sd_%"] == 0.0


def labels(motions, pairs=None, fingers=None):
    n = len(motions)
    return pd.DataFrame({"motion": motions, "pair": pairs or [""] * n, "finger": fingers or [""] * n,
                         "repetition": np.zeros(n, dtype=np.int64)})


def test_sensor_workspace_of_a_hand_computed_case():
    # Flat readings 50, 52, 51 (median 51), fist 180, 178, 179 (median 179), spread 100, 98, 99 (median 99).
    y = labels(["flat"] * 3 + ["fist"] * 3 + ["spread"] * 3)
    X = pd.DataFrame({"index_mpj": [50, 52, 51, 180, 178, 179, 60, 61, 62.0],
                      "middle_index_abduction": [200, 202, 201, 200, 200, 200, 100, 98, 99.0]})
    assert sensor_workspace(X, y, "index_mpj", "flex") == pytest.approx(128.0)
    assert sensor_workspace(X, y, "middle_index_abduction", "abduction") == pytest.approx(102.0)


# -- coupling_table on a hand-made recording -------------------------------------

@pytest.fixture(scope="module")
def hand_made():
    """A tiny recording whose tables are easy to work out by hand.

    Every flex sensor reads 100 flat and 100 + 10 (k + 2) in the fist (k = 0..3,
    index..pinky); every abduction sensor 200 flat and 200 - 20 (k + 2) spread.
    The experiment's own rows read 100 + k * [0, 4, 1, -3] (flex) or
    200 + k * [0, -6, 2] (abduction); rows of other experiments, fingers and
    pairs read wild values that would show if they were pooled in.
    """
    rows, values = [], []

    def add(motion, readings, pair="", finger=""):
        for i in range(len(next(iter(readings.values())))):
            rows.append((motion, pair, finger))
            values.append({s: v[i] for s, v in readings.items()})

    base = {s: 100.0 for s in MPJ} | {s: 200.0 for s in ABDUCTION}
    add("flat", {s: [v] * 3 for s, v in base.items()})
    add("fist", {s: [100.0 + 10 * (k + 2)] * 3 for k, s in enumerate(MPJ)} | {s: [150.0] * 3 for s in ABDUCTION})
    add("spread", {s: [100.0] * 3 for s in MPJ} | {s: [200.0 - 20 * (k + 2)] * 3 for k, s in enumerate(ABDUCTION)})
    add("abduct_sweep", {s: [100.0 + k * d for d in (0, 4, 1, -3)] for k, s in enumerate(MPJ)}
        | {s: [0.0, 255.0, 0.0, 255.0] for s in ABDUCTION})
    for k, sensor in enumerate(MPJ):
        readings = {s: [0.0, 255.0, 0.0, 255.0] for s in MPJ + ABDUCTION}
        readings[sensor] = [100.0 + k * d for d in (0, 4, 1, -3)]
        add("hold_still", readings, finger=FINGER_OF[sensor])
    for k, sensor in enumerate(ABDUCTION):
        for motion, d in zip(("zero_left", "zero_both", "zero_right"), (0, -6, 2), strict=True):
            readings = {s: [0.0, 255.0] for s in MPJ + ABDUCTION}
            readings[sensor] = [200.0 + k * d] * 2
            add(motion, readings, pair=PAIR_OF[sensor])
    y = labels(*map(list, zip(*rows, strict=True)))
    X = pd.DataFrame(values)[MPJ + ABDUCTION]
    return X, y


@pytest.mark.parametrize("experiment", ["abduction", "free_fingers"])
def test_flex_tables_of_the_hand_made_recording(hand_made, experiment):
    X, y = hand_made
    table = coupling_table(X, y, experiment)
    assert list(table.index) == MPJ
    assert list(table.columns) == ["ws", "tv", "tv_%", "sd", "sd_%"]
    for k, sensor in enumerate(MPJ):
        ws = 10.0 * (k + 2)
        # k * [0, 4, 1, -3]: range 7k; mean 0.5k; squared deviations (0.25 + 12.25 + 0.25 + 12.25) k^2 / 4.
        tv, sd = 7.0 * k, k * math.sqrt(25.0 / 4.0)
        assert table.loc[sensor, "ws"] == pytest.approx(ws)
        assert table.loc[sensor, "tv"] == pytest.approx(tv)
        assert table.loc[sensor, "tv_%"] == pytest.approx(100 * tv / ws)
        assert table.loc[sensor, "sd"] == pytest.approx(sd)
        assert table.loc[sensor, "sd_%"] == pytest.approx(100 * sd / ws)


def test_abduction_table_of_the_hand_made_recording(hand_made):
    X, y = hand_made
    table = coupling_table(X, y, "neighbour_flex")
    assert list(table.index) == ABDUCTION
    for k, sensor in enumerate(ABDUCTION):
        ws = 20.0 * (k + 2)
        # Pooled over zero_left/both/right: 200 + k * {0, -6, 2}, two samples each.
        # Range 8k; mean 200 - 4k/3; squared deviations 2 (16/9 + 196/9 + 100/9) k^2 over 6 samples.
        tv, sd = 8.0 * k, k * math.sqrt(2 * (16 + 196 + 100) / 9 / 6)
        assert table.loc[sensor, "ws"] == pytest.approx(ws)
        assert table.loc[sensor, "tv"] == pytest.approx(tv)
        assert table.loc[sensor, "tv_%"] == pytest.approx(100 * tv / ws)
        assert table.loc[sensor, "sd"] == pytest.approx(sd)
        assert table.loc[sensor, "sd_%"] == pytest.approx(100 * sd / ws)


# -- refusals --------------------------------------------------------------------

@pytest.fixture(scope="module")
def postures_only():
    return GloveSimulator("cyberglove_18", seed=0).record_session(n_repetitions=1, include=("flat", "fist", "spread"))


@pytest.mark.parametrize("experiment, needs", [
    ("abduction", "abduct_sweep"),
    ("free_fingers", "hold_still of the index"),
    ("neighbour_flex", "zero_"),
])
def test_a_recording_without_the_experiments_motions_is_refused(postures_only, experiment, needs):
    X, y = postures_only
    with pytest.raises(ValueError, match=needs):
        coupling_table(X, y, experiment)


def test_a_recording_without_the_workspace_posture_is_refused():
    X, y = GloveSimulator("cyberglove_18", seed=0).record_session(
        n_repetitions=1, include=("flat", "fist", "zero_left", "zero_both", "zero_right"))
    with pytest.raises(ValueError, match="'spread' posture"):
        coupling_table(X, y, "neighbour_flex")
    X, y = GloveSimulator("cyberglove_18", seed=0).record_session(n_repetitions=1, include=COUPLING_MOTIONS)
    keep = (y["motion"] != "hold_still") | (y["finger"] != "ring")
    with pytest.raises(ValueError, match="hold_still of the ring"):
        coupling_table(X[keep.to_numpy()], y[keep], "free_fingers")


def test_unknown_experiment_missing_sensor_and_bad_labels_are_refused(hand_made):
    X, y = hand_made
    with pytest.raises(ValueError, match="experiment must be"):
        coupling_table(X, y, "table_4")
    with pytest.raises(ValueError, match="ring_mpj"):
        coupling_table(X.drop(columns="ring_mpj"), y, "abduction")
    with pytest.raises(LabelError):
        coupling_table(X.iloc[:-1], y, "abduction")


# -- the paper's tables, and the simulator landing in their range ------------------------

def test_paper_tables_are_the_papers_numbers():
    # Transcribed from the paper's Tables 1-3 (section 4).
    paper = {
        "abduction": [(135, 19, 14.0, 5.3, 3.8), (129, 12, 9.3, 2.7, 2.2), (118, 16, 13.6, 5.0, 4.2),
                      (123, 22, 17.9, 6.5, 5.3)],
        "free_fingers": [(135, 8, 5.9, 2.0, 1.5), (129, 13, 10.0, 2.4, 1.9), (118, 12, 10.1, 1.8, 1.5),
                         (123, 10, 8.1, 1.7, 1.4)],
        "neighbour_flex": [(170, 106, 62.4, 21.7, 12.8), (156, 194, 124.4, 51.6, 33.1),
                           (145, 215, 148.3, 51.5, 35.5)],
    }
    for experiment, rows in paper.items():
        table = PAPER_TABLES[experiment]
        assert list(table.index) == (ABDUCTION if experiment == "neighbour_flex" else MPJ)
        np.testing.assert_allclose(table[["ws", "tv", "tv_%", "sd", "sd_%"]].to_numpy(), rows)
        # The paper's own percentages are tv / ws (to its rounding).
        np.testing.assert_allclose(table["tv_%"], 100 * table["tv"] / table["ws"], atol=0.1)


@pytest.fixture(scope="module")
def simulated_tables():
    """The three tables on the simulator, per seed (22 sensors, 5 repetitions)."""
    out = {}
    for seed in SEEDS:
        X, y = GloveSimulator("cyberglove_22", seed=seed, physics=PHYSICS).record_session(include=COUPLING_MOTIONS)
        out[seed] = {e: coupling_table(X, y, e) for e in ("abduction", "free_fingers", "neighbour_flex")}
    return out


@pytest.mark.parametrize("seed", SEEDS)
def test_abduction_sensors_are_strongly_coupled_as_in_table_3(simulated_tables, seed):
    table = simulated_tables[seed]["neighbour_flex"]
    assert list(table.index) == ABDUCTION
    for sensor in ABDUCTION:
        assert 50.0 <= table.loc[sensor, "tv_%"] <= 200.0, (sensor, table.loc[sensor].to_dict())
        assert table.loc[sensor, "sd_%"] > 10.0, (sensor, table.loc[sensor].to_dict())


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("experiment", ["abduction", "free_fingers"])
def test_proximal_flex_sensors_are_nearly_independent_as_in_tables_1_and_2(simulated_tables, seed, experiment):
    table = simulated_tables[seed][experiment]
    assert list(table.index) == MPJ
    for sensor in MPJ:
        assert 0.0 < table.loc[sensor, "sd_%"] < 6.0, (sensor, table.loc[sensor].to_dict())


def test_the_index_middle_sensor_is_the_least_coupled_as_in_the_paper(simulated_tables):
    # Table 3: IM 62.4% against MR 124.4% and RP 148.3%.
    mean_tv = pd.concat([t["neighbour_flex"]["tv_%"] for t in simulated_tables.values()], axis=1).mean(axis=1)
    assert mean_tv["middle_index_abduction"] < mean_tv["ring_middle_abduction"]
    assert mean_tv["middle_index_abduction"] < mean_tv["pinky_ring_abduction"]


def test_paper_coupling_comparison_puts_both_side_by_side():
    X, y = GloveSimulator("cyberglove_18", seed=1).record_session(n_repetitions=1, include=COUPLING_MOTIONS)
    both = paper_coupling_comparison(X, y)
    assert list(both.index.names) == ["experiment", "sensor"]
    assert len(both) == 4 + 4 + 3
    assert {"tv_%", "sd_%", "paper_tv_%", "paper_sd_%"} <= set(both.columns)
    ours = coupling_table(X, y, "neighbour_flex")
    np.testing.assert_allclose(both.loc["neighbour_flex", "tv_%"].to_numpy(), ours["tv_%"].to_numpy())
    np.testing.assert_allclose(both.loc["neighbour_flex", "paper_tv_%"].to_numpy(), [62.4, 124.4, 148.3])
