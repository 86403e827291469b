"""record and stream open the glove --layout names (stream: the calibration's by default), and --port auto."""

import numpy as np
import pandas as pd

from glove_estimators import comparison_pipelines, save
from glove_estimators.cli import main
from glove_estimators.cli._record import _open_source
from glove_estimators.hand import LAYOUTS
from glove_estimators.io import CyberGloveSource, DG5Source, GloveEmulator
from glove_estimators.recordings import read_recording
from glove_estimators.simulation import GloveSimulator

def test_the_layout_choices_are_the_built_in_layouts(capsys):
    assert main(["record", "--emulate", "--layout", "cyberglove_99", "--yes"]) == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'cyberglove_99'" in err
    assert all(repr(name) in err for name in LAYOUTS)


def test_stream_opens_the_glove_of_the_calibration_files_layout(tmp_path, capsys):
    X, y = GloveSimulator("cyberglove_18", seed=0, sample_rate_hz=100.0).record_session(n_repetitions=1)
    path = save(comparison_pipelines(lut_resolution=16)["linear"].fit(X, y), tmp_path / "c18.skops")
    out = tmp_path / "live.csv"
    # No --layout: the calibration was fitted for 18 sensors, so the emulated glove has 18.
    assert main(["stream", str(path), "--emulate", "--frames", "10", "-o", str(out), "--time-scale", "5"]) == 0
    assert len(pd.read_csv(out)) == 10
    assert "emulated cyberglove_18 glove" in capsys.readouterr().err


def test_a_cyberglove_without_a_layout_is_asked_its_sensor_count():
    with GloveEmulator("cyberglove_18", time_scale=10) as glove, _open_source(glove.url, None, 100.0) as source:
        assert isinstance(source, CyberGloveSource) and source.layout.name == "cyberglove_18"
        assert source.read(3).shape == (3, 18)


def test_the_layout_names_the_source_class():
    with GloveEmulator("5dt_16", time_scale=10) as glove, _open_source(glove.url, "5dt_16", 100.0) as source:
        assert isinstance(source, DG5Source) and source.read(2).shape == (2, 16)
    with GloveEmulator("cyberglove_22", time_scale=10) as glove, \
            _open_source(glove.url, "cyberglove_22", 50.0) as source:
        assert isinstance(source, CyberGloveSource) and source.rate_hz == 50.0


def test_port_auto_without_a_glove_is_one_line_naming_the_candidates(tmp_path, capsys):
    # This machine has no glove on a serial port: auto finds none and says so, listing what it tried.
    status = main(["record", "--port", "auto", "--yes", "-o", str(tmp_path / "s.csv")])
    err = capsys.readouterr().err.strip()
    assert status == 1 and len(err.splitlines()) == 1 and "glove-calibrate record: error:" in err


def test_record_and_stream_a_cyberglove3_end_to_end(tmp_path, capsys):
    out = tmp_path / "s3.csv"
    assert main(["record", "--emulate", "--layout", "cyberglove3_22", "--repetitions", "1", "--yes",
                 "--time-scale", "20", "-o", str(out)]) == 0
    recording = read_recording(out)
    assert recording.metadata["layout"] == "cyberglove3_22" and recording.X.to_numpy().max() > 254
    path = save(comparison_pipelines(lut_resolution=16)["isosurface"].fit(recording.X, recording.y),
                tmp_path / "c3.skops")
    live = tmp_path / "live.csv"
    assert main(["stream", str(path), "--emulate", "--frames", "20", "-o", str(live), "--time-scale", "5"]) == 0
    frame = pd.read_csv(live)
    assert len(frame) == 20 and np.isfinite(frame.to_numpy()).all()
    assert "emulated cyberglove3_22 glove" in capsys.readouterr().err
