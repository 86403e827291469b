"""glove-calibrate fit --protocol and record --spread-deg."""

import argparse

import numpy as np
import pytest

from glove_estimators import load
from glove_estimators.cli import main
from glove_estimators.cli._commands import UsageError, resolve_protocol, training_rows
from glove_estimators.cli._record import spread_degrees
from glove_estimators.protocol import WEDGE_MOTIONS, motion_angles, select
from glove_estimators.recordings import read_recording, write_recording

SENSORS = ["middle_index_abduction", "ring_middle_abduction", "pinky_ring_abduction"]


@pytest.fixture(scope="module")
def recording(simulated_session, tmp_path_factory):
    X, y = simulated_session(seed=6, n_repetitions=2)
    y.loc[select(y, "spread"), SENSORS] = np.nan  # as record writes it without --spread-deg
    return write_recording(tmp_path_factory.mktemp("rec") / "session.csv", X, y)


def test_fit_uses_our_protocol_when_the_recording_holds_the_wedges(recording, tmp_path, capsys):
    output = tmp_path / "ours.skops"
    assert main(["fit", str(recording), "-o", str(output), "--cv", "2"]) == 0
    pipeline, info = load(output, return_metadata=True)
    assert info["protocol"] == "ours" and info["learned_wedge_deg"] == 25.0
    assert pipeline.steps[0][1].gain_sources_ == ["wedge"] * 3


def test_fit_paper_protocol_needs_the_measured_spread(recording, tmp_path, capsys):
    assert main(["fit", str(recording), "-o", str(tmp_path / "paper.skops"), "--protocol", "paper"]) != 0
    assert "spread" in capsys.readouterr().err


def test_protocol_resolution_and_training_rows(simulated_session):
    _, y = simulated_session(seed=1, n_repetitions=1, wedge_angles=(25.0, 12.5), physics="v3")
    assert resolve_protocol(y, "auto") == ("paper", None)
    with pytest.raises(UsageError, match="at one labelled angle"):
        resolve_protocol(y, "ours")
    one = ~(select(y, WEDGE_MOTIONS) & (motion_angles(y) == 12.5))
    assert resolve_protocol(y[one], "auto") == ("ours", 25.0)
    # Several angles: learned_wedge_deg chooses the one ours learns, and must be one the recording holds.
    assert resolve_protocol(y, "ours", learned_wedge_deg=12.5) == ("ours", 12.5)
    assert resolve_protocol(y, "auto", learned_wedge_deg=25) == ("ours", 25.0)
    with pytest.raises(UsageError, match="choose the one to learn with --learned-wedge-deg"):
        resolve_protocol(y, "ours")
    with pytest.raises(UsageError, match="at 30 degrees .found angles: 12.5, 25"):
        resolve_protocol(y, "ours", learned_wedge_deg=30)
    with pytest.raises(UsageError, match="the paper's learns none"):
        resolve_protocol(y, "paper", learned_wedge_deg=25)
    rows = training_rows(y, 25.0)
    assert set(motion_angles(y)[rows & select(y, WEDGE_MOTIONS)]) == {25.0}
    assert not y.loc[rows, "motion"].eq("zero_deep").any()
    assert not select(y[training_rows(y)], WEDGE_MOTIONS).any()


def test_spread_degrees_takes_one_or_three_angles():
    assert spread_degrees("20") == dict.fromkeys(SENSORS, 20.0)
    assert spread_degrees("28,19,27") == dict(zip(SENSORS, (28.0, 19.0, 27.0)))
    for bad in ("", "1,2", "x"):
        with pytest.raises(argparse.ArgumentTypeError, match="one positive angle"):
            spread_degrees(bad)
    with pytest.raises(argparse.ArgumentTypeError, match="-3 is no plausible measured spread: it must be above 0"):
        spread_degrees("-3")


def test_record_leaves_the_spread_unknown_unless_given(tmp_path, capsys):
    include = ["record", "--emulate", "--repetitions", "1", "--yes", "--time-scale", "50"]
    out = tmp_path / "s.csv"
    assert main(include + ["-o", str(out)]) == 0
    y = read_recording(out).y
    assert y.loc[select(y, "spread"), SENSORS].isna().all().all()
    out = tmp_path / "t.csv"
    assert main(include + ["--spread-deg", "28,19,27", "-o", str(out)]) == 0
    y = read_recording(out).y
    assert y.loc[select(y, "spread"), SENSORS].iloc[0].tolist() == [28.0, 19.0, 27.0]


def test_fit_learns_the_wedge_angle_it_is_told_and_tests_the_others(simulated_session, tmp_path, capsys):
    X, y = simulated_session(seed=6, n_repetitions=2, wedge_angles=(12.5, 25.0), physics="v2")
    y.loc[select(y, "spread"), SENSORS] = np.nan
    recording = write_recording(tmp_path / "two_angles.csv", X, y)
    output = tmp_path / "ours.skops"
    assert main(["fit", str(recording), "-o", str(output), "--cv", "2", "--learned-wedge-deg", "12.5"]) == 0
    pipeline, info = load(output, return_metadata=True)
    assert info["protocol"] == "ours" and info["learned_wedge_deg"] == 12.5
    assert list(pipeline.steps[0][1].wedge_angles_) == [12.5] * 3
    assert main(["fit", str(recording), "-o", str(output), "--protocol", "ours"]) == 2
    assert "--learned-wedge-deg" in capsys.readouterr().err
