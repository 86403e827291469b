"""stream's outputs against real receivers on this machine: UDP datagrams on 127.0.0.1, an LSL inlet."""

import socket
import uuid

import numpy as np
import pytest

from glove_estimators import comparison_pipelines, save
from glove_estimators.cli import main
from glove_estimators.cli import _stream
from glove_estimators.simulation import GloveSimulator
from tests.io.lsl_consumer import matching_rows, receive, run_in_thread

#: Upper bound only, for a loaded machine.
RECEIVE_TIMEOUT_S = 60.0


@pytest.fixture(scope="module")
def calibration(tmp_path_factory):
    """A calibration file, and the counts the emulated user of ``stream --emulate`` plays (its free motion)."""
    # The session EmulatedUser records for --seed 0 --rate 100: its free motion is what stream plays.
    X, y = GloveSimulator("cyberglove_22", seed=0, sample_rate_hz=100.0).record_session(n_repetitions=1,
                                                                                        wedge_deg=25.0)
    pipeline = comparison_pipelines(lut_resolution=16)["isosurface"].fit(X, y)
    path = save(pipeline, tmp_path_factory.mktemp("calibration") / "ada.skops",
                metadata={"user": "ada", "method": "isosurface", "fitted_at": "2026-12-16T04:00:00+00:00"})
    free = X[(y["motion"] == "free").to_numpy()]
    flat = X[((y["motion"] == "flat") & (y["repetition"] == 0)).to_numpy()]
    return path, pipeline, np.asarray(pipeline.transform(free)), np.asarray(pipeline.transform(flat))


def _receive_datagrams(receiver, n_frames):
    datagrams = []
    try:
        while sum(not d.startswith("#") for d in datagrams) < n_frames:
            datagrams.append(receiver.recv(65536).decode("ascii"))
    except OSError:
        pass
    return datagrams


def test_udp_sends_a_header_then_numbered_frames_with_the_transform_values(calibration):
    path, pipeline, expected, flat = calibration
    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    receiver.bind(("127.0.0.1", 0))
    receiver.settimeout(RECEIVE_TIMEOUT_S)
    listening = run_in_thread(_receive_datagrams, receiver, 40)
    try:
        assert main(["stream", str(path), "--emulate", "--frames", "40", "--udp",
                     f"127.0.0.1:{receiver.getsockname()[1]}", "--time-scale", "5"]) == 0
        datagrams = listening()
    finally:
        receiver.close()
    header = ["#units=deg", "seq", "host_time", *pipeline.get_feature_names_out()]
    assert datagrams[0].split(",") == header  # the receiver knows the columns before the first value
    assert {d for d in datagrams if d.startswith("#")} == {",".join(header)}
    frames = [d.split(",") for d in datagrams if not d.startswith("#")]
    assert [int(frame[0]) for frame in frames] == list(range(40))  # consecutive: nothing lost
    values = np.array([[float(v) for v in frame[2:]] for frame in frames])

    def distances(rows):  # the datagrams carry 4 decimals: the nearest row of the transform is the one sent
        return np.abs(values[:, None, :] - rows[None, :, :]).max(axis=2)

    # The emulated user holds the hand flat until the stream starts, so a few flat frames may come first.
    first_free = int(np.argmax(distances(flat).min(axis=1) > 5e-5))
    assert first_free < 10
    values = values[first_free:]
    assert distances(expected).min(axis=1).max() <= 5e-5
    rows = distances(expected).argmin(axis=1)
    assert np.all(np.diff(rows) % len(expected) == 1)


def test_the_udp_header_is_sent_again_every_second(monkeypatch):
    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    receiver.bind(("127.0.0.1", 0))
    receiver.settimeout(RECEIVE_TIMEOUT_S)
    now = iter([100.0, 100.5, 100.99, 101.0, 101.2, 102.5])
    monkeypatch.setattr(_stream.time, "monotonic", lambda: next(now))
    sink = _stream.UdpSink("127.0.0.1", receiver.getsockname()[1], columns=["a", "b"], units="rad")
    try:
        for k in range(6):
            sink.write_frame(float(k), [k, -k])
        got = [receiver.recv(65536).decode("ascii") for _ in range(6 + 3)]
    finally:
        sink.close()
        receiver.close()
    header = "#units=rad,seq,host_time,a,b"
    assert got == [header, "0,0.000000,0.0000,0.0000", "1,1.000000,1.0000,-1.0000", "2,2.000000,2.0000,-2.0000",
                   header, "3,3.000000,3.0000,-3.0000", "4,4.000000,4.0000,-4.0000",
                   header, "5,5.000000,5.0000,-5.0000"]


def test_stream_lsl_delivers_every_frame_to_a_listening_inlet(calibration, capsys):
    pytest.importorskip("pylsl")
    path, pipeline, expected, flat = calibration
    name = f"glove-cli-{uuid.uuid4().hex[:8]}"
    streamed = run_in_thread(main, ["stream", str(path), "--emulate", "--lsl", name, "--frames", "40",
                                    "--lsl-wait", "120", "--time-scale", "2", "--units", "rad"])
    samples, _, info = receive(name, 40)
    assert streamed() == 0
    assert samples.shape == (40, 22)
    assert [channel["label"] for channel in info["channels"]] == list(pipeline.get_feature_names_out())
    assert {channel["unit"] for channel in info["channels"]} == {"radians"}
    assert info["type"] == "MoCap" and info["nominal_srate"] == 100.0
    calibration_info = info["calibration"]
    assert (calibration_info["user"], calibration_info["method"], calibration_info["fitted_at"]) == (
        "ada", "isosurface", "2026-12-16T04:00:00+00:00")
    assert calibration_info["layout"] == "cyberglove_22"
    # As over UDP, a few frames of the flat hand held before the stream started may come first.
    held = (samples[:, None, :] == np.deg2rad(flat)[None, :, :]).all(axis=2).any(axis=1)
    first_free = int(np.argmax(~held))
    assert first_free < 10
    matching_rows(samples[first_free:], np.deg2rad(expected))
    err = capsys.readouterr().err
    assert "a consumer is listening" in err and "stopped after 40 frames" in err


def test_lsl_options_that_do_not_go_together_are_usage_errors(calibration, capsys):
    path = str(calibration[0])
    assert main(["stream", path, "--emulate", "--lsl-wait", "3"]) == 2
    assert "use it with --lsl NAME" in capsys.readouterr().err
    assert main(["stream", path, "--emulate", "--lsl", "x", "--udp", "127.0.0.1:9"]) == 2
    assert "not allowed with argument" in capsys.readouterr().err
    assert main(["stream", path, "--emulate", "--lsl", "x", "--lsl-wait", "-1"]) == 2
    assert "expected a number >= 0 of seconds" in capsys.readouterr().err
