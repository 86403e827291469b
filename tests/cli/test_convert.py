"""glove-calibrate convert: other programs' files to and from the library's .skops, on the real files."""

import numpy as np
import pandas as pd
import pytest

from glove_estimators import CYBERGLOVE_22, import_calibration, load
from glove_estimators.cli import main

COUNTS = pd.DataFrame(np.repeat(np.arange(1.0, 255.0, 3.0)[:, None], 22, axis=1), columns=CYBERGLOVE_22.names)
TWO_POINT = ["shadow_cyberglove.cal", "shadow_right_cyberglove.yaml", "kit_GloveCalibrationRight.cal"]


@pytest.fixture
def files(shared_data):
    return shared_data / "calibration-files"


def angles(calibration):
    return calibration.transform(COUNTS).to_numpy()


@pytest.mark.filterwarnings("ignore::glove_estimators.CalibrationWarning")
@pytest.mark.parametrize("name", TWO_POINT)
@pytest.mark.parametrize("fmt, suffix", [("shadow-xml", ".cal"), ("shadow-yaml", ".yaml"), ("kit", ".cal")])
def test_a_two_point_file_converts_to_skops_and_on_to_every_format(files, tmp_path, capsys, name, fmt, suffix):
    skops = tmp_path / "user.skops"
    assert main(["convert", str(files / name), str(skops)]) == 0
    assert f"wrote {skops} (skops)" in capsys.readouterr().out
    loaded, info = load(skops, return_metadata=True)
    original = import_calibration(files / name)
    np.testing.assert_array_equal(angles(loaded), angles(original))
    assert info["converted_from"] == str(files / name)
    assert loaded.metadata_["joints"] == original.metadata_["joints"]
    assert loaded.metadata_["sha256"] == original.metadata_["sha256"]
    out = tmp_path / f"out{suffix}"
    assert main(["convert", str(skops), str(out), "--to", fmt]) == 0
    np.testing.assert_allclose(angles(import_calibration(out, format=fmt)), angles(original), rtol=0, atol=1e-9)


@pytest.mark.filterwarnings("ignore::glove_estimators.CalibrationWarning")
def test_graspit_converts_to_skops_and_back(files, tmp_path):
    source = files / "graspit_calibration_best_aa.txt"
    assert main(["convert", str(source), str(tmp_path / "g.skops")]) == 0
    assert main(["convert", str(tmp_path / "g.skops"), str(tmp_path / "g.txt"), "--to", "graspit"]) == 0
    np.testing.assert_allclose(angles(import_calibration(tmp_path / "g.txt")), angles(import_calibration(source)),
                               rtol=0, atol=1e-9)


def test_the_uncalibrated_sensors_are_named(files, tmp_path, capsys):
    assert main(["convert", str(files / "shadow_right_cyberglove.yaml"), str(tmp_path / "k.cal"), "--to", "kit"]) == 0
    captured = capsys.readouterr()
    assert "uncalibrated, as in the input: index_dij, pinky_dij, palm_arch" in captured.out
    assert "glove-calibrate convert: warning:" in captured.err and "index_dij" in captured.err


@pytest.mark.parametrize("argv, status, words", [
    (["convert", "{graspit}", "{tmp}/g.cal", "--to", "kit"], 1, "cross-coupled map is no set of two-point lines"),
    (["convert", "{kit}", "{tmp}/k.cal"], 2, "name OUT's format with --to"),
    (["convert", "{kit}", "{tmp}/k.xml", "--layout", "cyberglove3_22"], 2, "reads the 8-bit counts"),
    (["convert", "{tmp}/absent.cal", "{tmp}/k.xml"], 1, "no such calibration file"),
    (["convert", "{kit}", "{tmp}/no/such/folder/k.xml"], 1, ""),
    (["convert", "{kit}", "{tmp}/k.xml", "--from", "graspit"], 1, "line 1: the first line is not the header"),
])
def test_a_conversion_that_cannot_be_done_is_one_line(files, tmp_path, capsys, argv, status, words):
    names = {"graspit": files / "graspit_calibration_best_aa.txt", "kit": files / "kit_GloveCalibrationRight.cal",
             "tmp": tmp_path}
    assert main([a.format(**names) for a in argv]) == status
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("glove-calibrate convert: error: ") and words in err[-1]


def test_the_isosurface_is_refused_with_what_to_write_instead(simulated_session, tmp_path, capsys):
    from glove_estimators import comparison_pipelines, save, simulate_session

    X, y = simulated_session(seed=2, n_repetitions=1)
    path = save(comparison_pipelines(lut_resolution=16)["isosurface"].fit(X, y), tmp_path / "iso.skops")
    assert main(["convert", str(path), str(tmp_path / "iso.xml")]) == 1
    err = capsys.readouterr().err
    assert "S0" in err and "comparison_pipelines()['linear']" in err and not (tmp_path / "iso.xml").exists()
