"""glove-calibrate inspect on every kind of file a user has, told apart by content, not by name."""

import json
import shutil

import numpy as np
import pytest

from glove_estimators import comparison_pipelines, save
from glove_estimators.cli import main
from glove_estimators.recordings import write_recording


def inspect(path, capsys):
    status = main(["inspect", str(path)])
    out, err = capsys.readouterr()
    return status, out, err


def field(text, name):
    """The value of the ``name:`` line of inspect's output."""
    line = next(line for line in text.splitlines() if line.startswith(name + ":"))
    return line[len(name) + 1:].strip()


def table_rows(text, header_word):
    """The rows of the indented table under the line that holds ``header_word``, as {first cell: other cells}."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if header_word in line and not line.startswith("  "))
    rows = {}
    for line in lines[start + 2:]:  # after the column headers
        if not line.startswith("  "):
            break
        cells = line.split()
        rows[cells[0]] = cells[1:]
    return rows


@pytest.fixture(scope="module")
def session(simulated_session, tmp_path_factory):
    X, y = simulated_session(seed=2, n_repetitions=3)
    return X, y, write_recording(tmp_path_factory.mktemp("inspect") / "session.csv", X, y)


def test_a_recording_is_described_from_its_csv_or_its_sidecar(session, capsys):
    X, y, path = session
    for given in (path, path.with_suffix(".json")):
        status, out, err = inspect(given, capsys)
        assert status == 0, err
        assert "recording" in field(out, "kind")
        assert field(out, "layout").startswith(X.attrs["layout"])
        assert field(out, f"sensors ({X.shape[1]})") == ", ".join(X.columns)
        assert field(out, "frames") == str(len(X))
        rate = X.attrs["sample_rate_hz"]
        assert field(out, "duration") == f"{X.index[-1] - X.index[0]:.2f} s (first to last sample)"
        assert field(out, "sample rate").startswith(f"{rate:g} Hz (recorded)")
        assert field(out, "gaps").startswith("none")
        assert field(out, "repetitions") == "3 (0, 1, 2)"


def test_a_recording_counts_each_motion_and_gives_each_sensor_range(session, capsys):
    X, y, path = session
    _, out, _ = inspect(path, capsys)
    motions = table_rows(out, "motions:")
    assert list(motions) == list(dict.fromkeys(y["motion"]))  # the protocol's order
    for motion, (repetitions, performed, frames) in motions.items():
        rows = y[y["motion"] == motion]
        assert int(repetitions) == rows["repetition"].nunique()
        assert int(performed) == len(rows.drop_duplicates(["pair", "finger", "repetition"]))
        assert int(frames) == len(rows)
    ranges = table_rows(out, "per-sensor range")
    assert set(ranges) == set(X.columns)
    for sensor, (low, high) in ranges.items():
        assert float(low) == X[sensor].min() and float(high) == X[sensor].max()


def test_an_unlabelled_recording_and_a_plain_csv_of_counts(session, tmp_path, capsys):
    X, _, _ = session
    unlabelled = write_recording(tmp_path / "free.csv", X.iloc[:500])
    status, out, _ = inspect(unlabelled, capsys)
    assert status == 0 and field(out, "frames") == "500"
    assert field(out, "motions").startswith("none")

    plain = tmp_path / "counts.csv"
    X.iloc[:300].to_csv(plain)
    status, out, _ = inspect(plain, capsys)
    assert status == 0
    assert "no sidecar" in field(out, "kind") and field(out, "frames") == "300"
    assert field(out, "sample rate").startswith(f"{1 / np.median(np.diff(X.index[:300])):.1f} Hz")


def test_a_gap_in_a_recording_is_reported(session, tmp_path, capsys):
    X, y, _ = session
    keep = np.ones(len(X), dtype=bool)
    keep[1000:1003] = False  # three samples lost at 10 s
    path = write_recording(tmp_path / "gappy.csv", X[keep], y[keep])
    _, out, _ = inspect(path, capsys)
    assert field(out, "gaps").startswith("1 steps longer than 1.5 x the median, about 3 samples missing")
    assert "after sample 1000" in field(out, "gaps")


def test_a_calibration_is_described_whatever_its_name(session, tmp_path, capsys):
    X, y, _ = session
    path = save(comparison_pipelines(lut_resolution=16)["isosurface"].fit(X, y), tmp_path / "user.skops",
                metadata={"cv_score": -1.25, "cv_scorer": "neg_zero_abduction_rmse"})
    renamed = tmp_path / "user-calibration.bin"
    shutil.copy(path, renamed)
    for given in (path, renamed):
        status, out, err = inspect(given, capsys)
        assert status == 0, err
        assert field(out, "kind").startswith("calibration file")
        assert "LUT size:      16 x 16" in out
        assert field(out, "CV score").startswith("-1.250")


def test_a_parquet_recording(session, tmp_path, capsys):
    X, y, _ = session
    path = tmp_path / "session.parquet"
    write_recording(path, X.iloc[:400], y.iloc[:400])
    status, out, err = inspect(path, capsys)
    assert status == 0, err
    assert "Parquet" in field(out, "kind") and field(out, "frames") == "400"


def _logs(shared_data):
    logs = sorted((shared_data / "cyberglove-dcu").glob("*.txt"))
    assert logs, "the shared data folder holds no vendor logs"
    return logs


def _times_of(path):
    """The sample times in seconds, read from the date fields without the library."""
    times = []
    for line in path.read_text().splitlines():
        fields = line.split()
        if fields:
            hour, minute, seconds = int(fields[3]), int(fields[4]), float(fields[5])
            times.append(3600 * hour + 60 * minute + seconds)
    return np.array(times)


def test_the_real_vendor_logs_are_described_with_their_rate_and_gaps(shared_data, capsys):
    for path in _logs(shared_data):
        status, out, err = inspect(path, capsys)
        assert status == 0, err
        assert "vendor ASCII capture log" in field(out, "kind")
        times = _times_of(path)
        assert field(out, "frames") == str(len(times))
        assert field(out, "duration") == f"{times[-1] - times[0]:.2f} s (first to last sample)"
        # The data's README: about 62.5 Hz, a 16 ms median step.
        assert field(out, "sample rate").startswith("62.5 Hz (median step 16.0 ms)")
        steps = np.diff(times)
        n_gaps = int(np.sum(steps > 1.5 * np.median(steps)))
        assert n_gaps > 0  # both logs miss samples now and then
        assert field(out, "gaps").startswith(f"{n_gaps} steps longer than 1.5 x the median")
        assert field(out, "motions").startswith("none")
        joints = table_rows(out, "per-joint range")
        assert len(joints) == 23 and joints["index_dij"][-1] == "derived"


def test_a_vendor_log_is_told_by_its_content_not_its_name(shared_data, tmp_path, capsys):
    log = min(_logs(shared_data), key=lambda p: p.stat().st_size)
    renamed = tmp_path / "capture.csv"
    shutil.copy(log, renamed)
    _, by_name, _ = inspect(log, capsys)
    status, by_content, err = inspect(renamed, capsys)
    assert status == 0, err
    assert by_content.replace(str(renamed), str(log)) == by_name


@pytest.mark.parametrize("name, content", [
    ("notes.txt", b"just some notes\nabout the session\n"),
    ("binary.dat", bytes(range(256)) * 16),
    ("settings.json", json.dumps({"user": "ada"}).encode()),
    ("empty.csv", b""),
    ("labels.csv", b"time_s,motion,pair\n0.0,flat,\n"),
    ("truncated.txt", b"2014 11 28 09 13 17.31300 1 -0.68112  0.014"),
])
def test_a_file_of_no_known_kind_gets_one_line_naming_what_inspect_reads(name, content, tmp_path, capsys):
    path = tmp_path / name
    path.write_bytes(content)
    status, out, err = inspect(path, capsys)
    assert status == 1 and out == ""
    assert err.count("\n") == 1 and err.startswith("glove-calibrate inspect: error: ") and "Traceback" not in err
    assert name in err
    if not name.endswith(".json"):  # a JSON file is handed to the recording reader, which names the sidecar format
        assert "calibration file" in err and "recording" in err and "vendor ASCII capture log" in err


def test_a_damaged_calibration_or_recording_gets_one_line(session, tmp_path, capsys):
    _, _, path = session
    broken = tmp_path / "broken.skops"
    broken.write_bytes(b"PK\x03\x04" + bytes(200))
    cut = tmp_path / "cut.csv"
    cut.write_bytes(path.read_bytes()[:30_000])
    shutil.copy(path.with_suffix(".json"), cut.with_suffix(".json"))
    for bad in (broken, cut, tmp_path):
        status, out, err = inspect(bad, capsys)
        assert status == 1 and out == ""
        assert err.count("\n") == 1 and err.startswith("glove-calibrate inspect: error: ")


def test_a_vendor_log_cut_short_gets_one_line(shared_data, tmp_path, capsys):
    log = min(_logs(shared_data), key=lambda p: p.stat().st_size)
    cut = tmp_path / "cut.txt"
    cut.write_bytes(log.read_bytes()[:-40])  # the last line now ends inside a number
    status, out, err = inspect(cut, capsys)
    assert status == 1 and out == ""
    assert err.count("\n") == 1 and err.startswith("glove-calibrate inspect: error: ") and "cut.txt" in err


def test_a_csv_of_twelve_bit_counts_reads_as_the_cyberglove_iii(simulated_session, tmp_path, capsys):
    X, _ = simulated_session("cyberglove3_22", seed=1, n_repetitions=1)
    path = tmp_path / "counts.csv"
    X.iloc[:300].to_csv(path)
    status, out, err = inspect(path, capsys)
    assert status == 0, err
    assert "cyberglove3_22" in field(out, "layout")


def test_a_cyberglove3_recording_reports_the_frames_its_line_dropped(simulated_session, tmp_path, capsys):
    """record numbers the frames it received, so the gaps cannot show a drop: inspect says what the line lost."""
    from glove_estimators.cli._record import guided_recording, protocol_steps
    from glove_estimators.io import CyberGlove3Source, FaultConfig, GloveEmulator

    steps = protocol_steps(1, motions=("flat", "fist", "spread"))
    frames, _ = simulated_session(layout="cyberglove3_22", seed=1, n_repetitions=1)
    with GloveEmulator("cyberglove3_22", frames=frames, time_scale=20, faults=FaultConfig(drop_rate=0.05),
                       seed=3) as glove, CyberGlove3Source(glove.url) as source:
        X, y = guided_recording(source, steps, quiet=True)
        line_total = source.counters.records_dropped
    dropped = X.attrs["frames_dropped"]
    assert 0 < dropped <= line_total  # inside the recorded steps; the discards between steps are not counted
    X.index = np.arange(len(X)) / 100.0
    y.index = X.index
    path = write_recording(tmp_path / "cg3.csv", X, y, metadata={"layout": "cyberglove3_22",
                                                                 "frames_dropped": dropped})
    _, out, _ = inspect(path, capsys)
    assert field(out, "gaps").startswith("none")
    assert field(out, "frames dropped").startswith(f"{dropped}, lost on the serial line while recording")
    assert "frames_dropped=" not in out  # said once, in words
