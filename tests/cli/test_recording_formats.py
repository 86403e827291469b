"""CSV and Parquet through every command that reads or writes a recording, told apart by the suffix.

Each reading command gives the same result on the two formats of one
recording, and each bad Parquet file gets, in the command's one error line,
the message :func:`~glove_estimators.read_recording` gives for it.
"""

import importlib.util
import sys

import numpy as np
import pandas as pd
import pytest

from glove_estimators import comparison_pipelines, load, save
from glove_estimators.cli import main
from glove_estimators.recordings import RecordingError, read_recording, write_recording

pytestmark = pytest.mark.skipif(importlib.util.find_spec("pyarrow") is None, reason="needs the parquet extra")
USAGE, FAILURE = 2, 1


@pytest.fixture(scope="module")
def files(simulated_session, tmp_path_factory):
    folder = tmp_path_factory.mktemp("formats")
    X, y = simulated_session(seed=5, n_repetitions=2)
    train = ~y["motion"].str.startswith("wedge").to_numpy()
    paths = {
        "folder": folder,
        "csv": write_recording(folder / "session.csv", X, y),
        "parquet": write_recording(folder / "session.parquet", X, y),
        "linear": save(comparison_pipelines()["linear"].fit(X[train], y[train]), folder / "linear.skops"),
    }
    good = paths["parquet"].read_bytes()
    bad = {
        "no_metadata": lambda path: X.to_parquet(path),  # a Parquet file, but not a recording
        "garbage": lambda path: path.write_bytes(bytes(range(256)) * 8),
        "truncated": lambda path: path.write_bytes(good[: len(good) // 2]),
        "empty": lambda path: path.write_bytes(b""),
    }
    for name, make in bad.items():
        paths[name] = folder / f"{name}.parquet"
        make(paths[name])
    return paths


def run(argv, capsys):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def assert_one_error_line(err, command):
    assert "Traceback" not in err and "unexpected" not in err, err
    assert err.count("\n") == 1 and err.startswith(f"glove-calibrate {command}: error: "), err


# --- the same answer from either format -------------------------------------------------------------------------


@pytest.mark.parametrize("source", ["csv", "parquet"])
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_apply_reads_and_writes_either_format(files, source, suffix, tmp_path, capsys):
    output = tmp_path / f"angles{suffix}"
    status, out, err = run(["apply", files["linear"], files[source], "-o", output], capsys)
    assert status == 0, err
    assert out.endswith(f"written to {output}\n")
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == (["angles.parquet"] if suffix == ".parquet" else ["angles.csv", "angles.json"])
    if suffix == ".parquet":
        assert output.read_bytes()[:4] == b"PAR1"  # Parquet, not CSV text under a Parquet name
    angles = read_recording(output).X
    expected = load(files["linear"]).transform(read_recording(files["csv"]).X)
    pd.testing.assert_frame_equal(angles, expected, check_exact=True, check_like=False, check_flags=False,
                                  check_index_type=True)


@pytest.mark.parametrize("argv, outputs", [
    ("fit {recording} -o {out}/c.skops --method linear --cv 2", ["c.skops"]),
    ("rezero {linear} {recording} -o {out}/r.skops", ["r.skops"]),
    ("inspect {recording}", []),
], ids=["fit", "rezero", "inspect"])
def test_a_reading_command_answers_the_same_on_either_format(files, argv, outputs, tmp_path, capsys):
    answers = {}
    for source in ("csv", "parquet"):
        out_folder = tmp_path / source
        out_folder.mkdir()
        tokens = argv.format(recording=files[source], linear=files["linear"], out=out_folder).split()
        status, out, err = run(tokens, capsys)
        assert status == 0, err
        # The lines that name the file and its format differ; everything else must not, once the
        # recording's own name is set aside.
        lines = [line.replace(files[source].name, "<recording>") for line in out.splitlines()
                 if not line.startswith(("file:", "kind:", "calibration written", "re-zeroed calibration written"))]
        answers[source] = lines, [out_folder / name for name in outputs]
    assert answers["csv"][0] == answers["parquet"][0]
    X = read_recording(files["csv"]).X
    for from_csv, from_parquet in zip(answers["csv"][1], answers["parquet"][1], strict=True):
        np.testing.assert_array_equal(load(from_csv).transform(X), load(from_parquet).transform(X))


def test_record_writes_a_parquet_recording(tmp_path, capsys):
    output = tmp_path / "session.parquet"
    status, out, err = run(["record", "--emulate", "--repetitions", "1", "--yes", "--time-scale", "100",
                            "--hold-seconds", "0.3", "--motion-seconds", "0.6", "-o", output], capsys)
    assert status == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["session.parquet"]
    recording = read_recording(output)
    assert recording.y is not None and recording.metadata["layout"] == "cyberglove_22"
    assert set(recording.y["motion"]) >= {"flat", "fist", "spread", "zero_left", "wedge_both"}


# --- the reader's errors, one line ------------------------------------------------------------------------------


READERS = {
    "fit": "fit {bad} -o {folder}/c.skops --cv 2",
    "apply": "apply {linear} {bad} -o {folder}/a.csv",
    "rezero": "rezero {linear} {bad} -o {folder}/r.skops",
    "inspect": "inspect {bad}",
}


@pytest.mark.parametrize("bad", ["no_metadata", "garbage", "truncated", "empty"])
@pytest.mark.parametrize("command", sorted(READERS))
def test_a_bad_parquet_file_gets_the_readers_message(files, command, bad, capsys):
    with pytest.raises(RecordingError) as expected:
        read_recording(files[bad])
    tokens = READERS[command].format(bad=files[bad], **{k: v for k, v in files.items() if k != "bad"}).split()
    status, out, err = run(tokens, capsys)
    assert status == FAILURE, err
    assert_one_error_line(err, command)
    assert str(expected.value) in err
    assert out == ""
    assert not any((files["folder"] / name).exists() for name in ("a.csv", "a.json", "c.skops", "r.skops"))


@pytest.mark.parametrize("argv, words", [
    ("record --emulate --yes -o {folder}/session.txt", "a recording is a .csv file with a .json sidecar, or a "
                                                      ".parquet file"),
    ("apply {linear} {csv} -o {folder}/angles.txt", "a recording is a .csv file with a .json sidecar, or a "
                                                    ".parquet file"),
    ("apply {linear} {csv} -o {folder}/angles", "name it angles.csv"),
    ("stream {linear} --emulate -o {folder}/angles.parquet", "name it angles.csv"),
], ids=["record-txt", "apply-txt", "apply-no-suffix", "stream-parquet"])
def test_an_output_name_of_no_format_is_a_usage_error(files, argv, words, capsys):
    tokens = argv.format(**files).split()
    status, out, err = run(tokens, capsys)
    assert status == USAGE, err
    assert_one_error_line(err, tokens[0])
    assert words in err and out == ""


@pytest.mark.parametrize("argv", [
    "apply {linear} {csv} -o {folder}/x.parquet",
    "record --emulate --yes -o {folder}/x.parquet",
    "fit {parquet} -o {folder}/x.skops",
], ids=["apply-output", "record-output", "fit-input"])
def test_parquet_without_pyarrow_is_said_before_any_work(files, argv, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # as if the extra were not installed
    tokens = argv.format(**files).split()
    status, out, err = run(tokens, capsys)
    assert status == FAILURE
    assert_one_error_line(err, tokens[0])
    assert "pip install 'glove_estimators[parquet]'" in err
    assert out == "" and not (files["folder"] / "x.parquet").exists()
