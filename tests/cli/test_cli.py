"""Every glove-calibrate command, run for real: output checked, files checked (the demo in test_demo.py)."""

import re

import numpy as np
import pandas as pd
import pytest

from glove_estimators import load
from glove_estimators.cli import build_parser, main
from glove_estimators.recordings import read_recording, write_recording

COMMANDS = ["demo", "record", "fit", "apply", "stream", "rezero", "inspect", "convert"]


@pytest.mark.parametrize("command", [None] + COMMANDS)
def test_every_command_has_help(command, capsys):
    argv = ([command] if command else []) + ["--help"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "usage: glove-calibrate" in text
    if command is None:
        assert all(c in text for c in COMMANDS)


@pytest.fixture(scope="module")
def recording(simulated_session, tmp_path_factory):
    X, y = simulated_session(seed=5, n_repetitions=2)
    return write_recording(tmp_path_factory.mktemp("rec") / "session.csv", X, y)


def test_fit_with_grid_search_writes_an_inspectable_calibration(recording, tmp_path, capsys):
    output = tmp_path / "calib.skops"
    assert main(["fit", str(recording), "-o", str(output), "--grid-lut", "8,32", "--cv", "2"]) == 0
    text = capsys.readouterr().out
    assert "best lut_resolution:" in text and "cross-validated zero-abduction RMSE" in text
    pipeline, info = load(output, return_metadata=True)
    assert info["lut_resolution"] in (8, 32) and set(info["grid"]) == {"8", "32"}
    assert pipeline.steps[0][1].luts_.shape[1] == info["lut_resolution"]

    assert main(["inspect", str(output)]) == 0
    text = capsys.readouterr().out
    for field in ("method:", "IsosurfaceAbductionCalibrator sensors (3)", f"LUT size:      {info['lut_resolution']}",
                  "fitted at:", "versions:", "CV score:"):
        assert field in text, field


@pytest.fixture(scope="module")
def linear_calibration(recording, tmp_path_factory):
    output = tmp_path_factory.mktemp("lin") / "linear.skops"
    assert main(["fit", str(recording), "-o", str(output), "--method", "linear", "--cv", "2"]) == 0
    return output


def test_fit_shows_its_progress_in_a_few_lines(recording, tmp_path, capsys):
    assert main(["fit", str(recording), "-o", str(tmp_path / "c.skops"), "--grid-lut", "8,16", "--cv", "2"]) == 0
    lines = capsys.readouterr().err.splitlines()
    for stage, total in (("grid search", 4), ("cross-validation", 2)):
        shown = [line for line in lines if line.startswith(f"{stage}:")]
        assert 2 <= len(shown) <= 5 and shown[-1].startswith(f"{stage}: 100% ({total}/{total} fits"), lines
    assert any(line.startswith("fitted in ") for line in lines)
    # Fits in other processes cannot move a bar: a line as they start and one as they end.
    assert main(["fit", str(recording), "-o", str(tmp_path / "c.skops"), "--method", "linear", "--cv", "2",
                 "--jobs", "2"]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("cross-validation:")]
    assert lines[0] == "cross-validation: 2 fits on 2 jobs ..." and re.fullmatch(
        r"cross-validation: 2 fits in [\d.]+ s", lines[1]), lines


def test_apply_writes_the_calibrated_angles(recording, linear_calibration, tmp_path, capsys):
    output = tmp_path / "angles.csv"
    assert main(["apply", str(linear_calibration), str(recording), "-o", str(output), "--chunk", "5000"]) == 0
    assert "calibrated frames (deg)" in capsys.readouterr().out
    angles = pd.read_csv(output, index_col=0)
    X = read_recording(recording).X
    expected = load(linear_calibration).transform(X)
    assert list(angles.columns) == list(X.columns) and len(angles) == len(X)
    assert np.allclose(angles.to_numpy(), expected.to_numpy(), rtol=1e-5, atol=1e-4)

    radians = tmp_path / "angles_rad.csv"
    assert main(["apply", str(linear_calibration), str(recording), "-o", str(radians), "--units", "rad"]) == 0
    assert np.allclose(pd.read_csv(radians, index_col=0).to_numpy(), np.deg2rad(expected.to_numpy()), atol=1e-5)


def test_apply_refuses_a_vendor_log(shared_data, linear_calibration, tmp_path, capsys):
    log = next((shared_data / "cyberglove-dcu").glob("*.txt"))
    assert main(["apply", str(linear_calibration), str(log), "-o", str(tmp_path / "x.csv")]) == 1
    assert "vendor capture log" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_rezero_reports_the_drift_and_updates_the_file(recording, linear_calibration, tmp_path, capsys):
    rec = read_recording(recording)
    flat = rec.X[(rec.y["motion"] == "flat").to_numpy()] + 5.0
    flat_path = tmp_path / "flat.csv"
    flat.to_csv(flat_path)
    output = tmp_path / "rezeroed.skops"
    assert main(["rezero", str(linear_calibration), str(flat_path), "-o", str(output)]) == 0
    text = capsys.readouterr().out
    assert "drift" in text and "index_mpj" in text
    fixed = load(output)
    assert abs(fixed.transform(flat)["index_mpj"].median()) < 1e-6
    assert abs(load(linear_calibration).transform(flat)["index_mpj"].median()) > 1.0


def test_failures_exit_1_with_a_message(simulated_session, tmp_path, capsys):
    assert main(["inspect", str(tmp_path / "missing.skops")]) == 1
    assert "no such file" in capsys.readouterr().err
    unlabelled = tmp_path / "unlabelled.csv"
    X, _ = simulated_session(seed=0, n_repetitions=1)
    write_recording(unlabelled, X)
    assert main(["fit", str(unlabelled), "-o", str(tmp_path / "c.skops")]) == 1
    assert "has no labels" in capsys.readouterr().err


def test_bad_grid_values_are_refused_by_the_parser():
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args(["fit", "x.csv", "--grid-lut", "8,abc"])
    assert exit_info.value.code == 2
