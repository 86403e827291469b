"""The thumb calibration through the command line: fit, inspect, apply and rezero a ``--method thumb`` file."""

import contextlib
import io

import numpy as np
import pytest

from glove_estimators import load
from glove_estimators.cli import main
from glove_estimators.protocol import CONTACT_MOTIONS
from glove_estimators.recordings import read_recording, write_recording


@pytest.fixture(scope="module")
def session(simulated_session, tmp_path_factory):
    X, y = simulated_session(seed=11, n_repetitions=2)
    return write_recording(tmp_path_factory.mktemp("thumb") / "session.csv", X, y)


@pytest.fixture(scope="module")
def fitted(session, tmp_path_factory):
    """``fit --method thumb`` and ``fit --method isosurface`` on the same recording; ``printed[method]`` holds what
    each printed on stdout (one fit per method serves every test that reads it)."""
    outputs = {"printed": {}}
    for method in ("thumb", "isosurface"):
        output = tmp_path_factory.mktemp(method) / "calibration.skops"
        with contextlib.redirect_stdout(io.StringIO()) as printed:
            assert main(["fit", str(session), "-o", str(output), "--method", method, "--cv", "2"]) == 0
        outputs[method] = output
        outputs["printed"][method] = printed.getvalue()
    return outputs


def test_fit_thumb_reports_the_cross_validated_contact_gap(fitted):
    thumb, thumb_info = load(fitted["thumb"], return_metadata=True)
    _, two_point_info = load(fitted["isosurface"], return_metadata=True)
    assert [type(step).__name__ for _, step in thumb.steps][-1] == "ThumbContactCalibrator"
    assert thumb_info["method"] == "thumb"
    # The thumb step changes the thumb only: the abduction score is the isosurface's, the gap closes.
    assert thumb_info["cv_score"] == pytest.approx(two_point_info["cv_score"], rel=1e-9)
    assert thumb_info["cv_contact_gap_mm"] < two_point_info["cv_contact_gap_mm"] / 2


def test_fit_prints_the_gap_and_inspect_shows_the_thumb_step(fitted, capsys):
    printed = fitted["printed"]["thumb"]
    assert "cross-validated contact gap" in printed and " mm" in printed
    assert main(["inspect", str(fitted["thumb"])]) == 0
    text = capsys.readouterr().out
    for field in ("ThumbContactCalibrator sensors (4): thumb_rotation, thumb_mpj, thumb_ij, thumb_abduction",
                  "contact gaps on the training contacts", "pinky", "hand scale:", "CV contact gap:"):
        assert field in text, field


def test_grid_search_works_with_the_thumb_pipeline(session, tmp_path):
    output = tmp_path / "grid.skops"
    assert main(["fit", str(session), "-o", str(output), "--method", "thumb", "--grid-lut", "8,16", "--cv", "2"]) == 0
    pipeline, info = load(output, return_metadata=True)
    assert info["lut_resolution"] in (8, 16)
    assert pipeline.steps[0][1].luts_.shape[1] == info["lut_resolution"]


def test_fit_thumb_without_contacts_says_what_to_record(session, tmp_path, capsys):
    recording = read_recording(session)
    keep = ~recording.y["motion"].isin(CONTACT_MOTIONS).to_numpy()
    cut = write_recording(tmp_path / "no_contacts.csv", recording.X[keep], recording.y[keep])
    output = tmp_path / "c.skops"
    assert main(["fit", str(cut), "-o", str(output), "--method", "thumb", "--cv", "2"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    error = err.strip().splitlines()[-1]  # the lines before it are progress
    assert error.startswith("glove-calibrate fit: error: ")
    assert "contact" in error and "record" in error
    assert not output.exists()


def test_rezero_of_a_thumb_calibration_moves_the_zero_and_keeps_the_thumb_map(session, fitted, tmp_path, capsys):
    recording = read_recording(session)
    flat = recording.X[(recording.y["motion"] == "flat").to_numpy()] + 5.0
    flat_path = tmp_path / "flat.csv"
    flat.to_csv(flat_path)
    output = tmp_path / "rezeroed.skops"
    assert main(["rezero", str(fitted["thumb"]), str(flat_path), "-o", str(output)]) == 0
    assert "drift" in capsys.readouterr().out
    before, after = load(fitted["thumb"]), load(output)
    assert abs(after.transform(flat)["index_mpj"].median()) < 1e-6
    assert abs(before.transform(flat)["index_mpj"].median()) > 1.0
    np.testing.assert_array_equal(after.steps[-1][1].coef_, before.steps[-1][1].coef_)
    np.testing.assert_array_equal(after.steps[-1][1].intercept_, before.steps[-1][1].intercept_)
