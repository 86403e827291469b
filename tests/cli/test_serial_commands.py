"""record and stream, end to end against the emulated glove on a real pseudo-terminal."""

import socket
import threading

import numpy as np
import pandas as pd
import pytest

from glove_estimators import comparison_pipelines, load, save
from glove_estimators.cli import main
from glove_estimators.cli._record import check_motion, protocol_steps
from glove_estimators.io import MotionStep
from glove_estimators.protocol import PROTOCOL
from glove_estimators.recordings import read_recording


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("record") / "session.csv"
    argv = ["record", "--emulate", "--repetitions", "1", "--yes", "--time-scale", "20",
            "--emulate-mistake", "zero_left", "-o", str(out)]
    return out, argv


def test_record_guides_checks_redoes_and_saves(recorded, capsys):
    out, argv = recorded
    assert main(argv) == 0
    text = capsys.readouterr().out
    steps = protocol_steps(1)
    # Plain-word instructions, one per motion, and the failed motion announced twice.
    assert "slowly bend only your index finger down and back, twice" in text
    number = next(k for k, step in enumerate(steps, start=1) if step.motion == "zero_left")
    assert text.count(f"[{number}/{len(steps)}] zero_left index_middle") == 2
    assert "check failed: your index finger moved only" in text
    recording = read_recording(out)
    assert len(recording.X) == sum(step.n_frames for step in steps)
    assert list(recording.y["motion"].unique()) == list(dict.fromkeys(step.motion for step in PROTOCOL))
    # The kept zero_left is the redone one: the index finger really bends there.
    zero_left = recording.X[((recording.y["motion"] == "zero_left") & (recording.y["pair"] == "index_middle"))
                            .to_numpy()]
    assert np.ptp(zero_left["index_mpj"]) > 50
    assert recording.metadata["layout"] == "cyberglove_22"


def test_a_declined_redo_keeps_the_failed_motion(tmp_path, monkeypatch, capsys):
    answers = iter(["n"])
    monkeypatch.setattr("builtins.input", lambda prompt="": next(answers))
    out = tmp_path / "s.csv"
    argv = ["record", "--emulate", "--repetitions", "1", "--time-scale", "20", "--emulate-mistake", "fist",
            "--emulate-mistake", "zero_both", "-o", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert text.count("check failed") == 1 and "keeping it as it is" in text
    recording = read_recording(out)
    both = recording.X[((recording.y["motion"] == "zero_both") & (recording.y["pair"] == "index_middle")).to_numpy()]
    assert np.ptp(both["index_mpj"]) < 10  # the flat hand that failed the check


def test_check_motion_names_each_problem():
    step = MotionStep("zero_right", 100, pair="middle_ring")
    X = pd.DataFrame({"middle_mpj": np.linspace(50, 150, 100), "ring_mpj": np.full(100, 60.0)})
    result = check_motion(step, X.iloc[:80], (1, 254), glove_errors=2)
    assert not result.ok
    text = " ".join(result.problems)
    assert "80 of 100 frames" in text and "2 error" in text and "ring finger moved only" in text
    assert "middle finger should stay still" not in text  # the moving finger did not move: no verdict on it
    good = pd.DataFrame({"middle_mpj": np.full(100, 60.0), "ring_mpj": np.linspace(50, 150, 100)})
    assert check_motion(step, good, (1, 254)).ok


@pytest.fixture(scope="module")
def calibration(recorded, tmp_path_factory):
    out, _ = recorded
    if not out.exists():
        pytest.skip("needs the recording made by test_record_guides_checks_redoes_and_saves")
    recording = read_recording(out)
    pipe = comparison_pipelines(lut_resolution=32)["isosurface"].fit(recording.X, recording.y)
    return save(pipe, tmp_path_factory.mktemp("calib") / "calib.skops")


def test_stream_writes_calibrated_csv_lines(calibration, tmp_path, capsys):
    out = tmp_path / "live.csv"
    assert main(["stream", str(calibration), "--emulate", "--frames", "50", "-o", str(out),
                 "--time-scale", "5"]) == 0
    frame = pd.read_csv(out)
    assert len(frame) == 50 and frame.columns[0] == "host_time"
    assert list(frame.columns[1:]) == list(load(calibration).get_feature_names_out())
    assert frame["host_time"].is_monotonic_increasing
    assert frame.iloc[:, 1:].abs().max().max() < 200  # degrees, not counts
    assert "stopped after 50 frames" in capsys.readouterr().err


def test_stream_in_radians_to_stdout(calibration, capsys):
    assert main(["stream", str(calibration), "--emulate", "--frames", "20", "--units", "rad",
                 "--time-scale", "5"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 21 and lines[0].startswith("host_time,")
    values = np.array([[float(v) for v in line.split(",")[1:]] for line in lines[1:]])
    assert np.abs(values).max() < 4.0


def test_stream_sends_one_udp_datagram_per_frame_after_a_header(calibration):
    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    receiver.bind(("127.0.0.1", 0))
    receiver.settimeout(20)
    port = receiver.getsockname()[1]
    received = []

    def listen():
        try:
            while sum(not datagram.startswith("#") for datagram in received) < 30:
                received.append(receiver.recv(65536).decode("ascii"))
        except OSError:
            pass

    listener = threading.Thread(target=listen)
    listener.start()
    assert main(["stream", str(calibration), "--emulate", "--frames", "30", "--udp", f"127.0.0.1:{port}",
                 "--time-scale", "5"]) == 0
    listener.join(timeout=20)
    receiver.close()
    frames = [datagram for datagram in received if not datagram.startswith("#")]
    assert received[0].startswith("#units=deg,seq,host_time,") and len(frames) == 30
    assert all(len(datagram.split(",")) == 2 + 22 for datagram in frames)


def test_stream_refuses_a_bad_udp_target_and_a_missing_port(calibration, capsys):
    assert main(["stream", str(calibration), "--emulate", "--udp", "nowhere"]) == 2
    assert "HOST:PORT" in capsys.readouterr().err
    assert main(["stream", str(calibration)]) == 2
    assert "--port" in capsys.readouterr().err


def test_record_from_a_port_that_does_not_exist_fails_cleanly(tmp_path, capsys):
    assert main(["record", "--port", "/dev/does-not-exist", "--yes", "-o", str(tmp_path / "x.csv")]) == 1
    assert "error" in capsys.readouterr().err


def test_record_an_18_sensor_glove_labels_only_the_sensors_it_has(tmp_path, capsys):
    # The protocol names every joint of the hand; a glove without DIJ sensors records the others.
    out = tmp_path / "s18.csv"
    argv = ["record", "--emulate", "--layout", "cyberglove_18", "--repetitions", "1", "--yes", "--time-scale", "20",
            "-o", str(out)]
    assert main(argv) == 0
    recording = read_recording(out)
    assert "index_dij" not in recording.y.columns
    flat = recording.y[(recording.y["motion"] == "flat").to_numpy()]
    assert (flat[list(recording.X.columns)] == 0.0).all().all()
    wrist = recording.y[(recording.y["motion"] == "wrist_down").to_numpy()]
    assert (wrist["wrist_pitch"] == 80.0).all() and wrist["index_mpj"].isna().all()
