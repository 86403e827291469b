"""Angles are never taken for counts: what a file holds is written into it, and every reader knows it.

``apply`` writes its angles as a recording whose metadata says ``units``
(degrees or radians); ``inspect`` says so, and ``apply``, ``rezero`` and
``fit`` refuse it. A plain CSV says nothing, so its values are read as counts,
and where they cannot be counts (below 0, not whole) the commands say that it
may hold angles. A count outside the glove's range gets the CLI's words, not
the library's (``out_of_range='clip'``) nor "unexpected ReadingError".
"""

import importlib.util
import re

import numpy as np
import pytest

from glove_estimators import comparison_pipelines, load, save
from glove_estimators.cli import main
from glove_estimators.recordings import read_recording, write_recording

FAILURE = 1
needs_pyarrow = pytest.mark.skipif(importlib.util.find_spec("pyarrow") is None, reason="needs the parquet extra")
#: What a CLI message must not hold: a Python keyword argument, or the hint that the error was not foreseen.
PYTHON_WORDS = re.compile(r"\b\w+=['\"\w{]|unexpected \w+Error")


@pytest.fixture(scope="module")
def files(simulated_session, tmp_path_factory):
    folder = tmp_path_factory.mktemp("angles")
    X, y = simulated_session(seed=5, n_repetitions=2)
    train = ~y["motion"].str.startswith("wedge").to_numpy()
    calibration = save(comparison_pipelines()["linear"].fit(X[train], y[train]), folder / "linear.skops")
    angles = load(calibration).transform(X)
    flat = X[(y["motion"] == "flat").to_numpy()]
    spike = flat.copy()
    spike.iloc[3, spike.columns.get_loc("index_mpj")] = 300  # a count no 8-bit glove sends
    paths = {"folder": folder, "X": X, "y": y, "calibration": calibration,
             "session": write_recording(folder / "session.csv", X, y)}
    for name, frame in (("old_apply_output", angles),  # what apply wrote before: a plain CSV of angles
                        ("angles_in_count_range", angles.clip(1, 254).round(3)),
                        ("counts_with_a_spike", X.assign(index_mpj=X["index_mpj"].where(X.index != X.index[7], 300))),
                        ("flat_with_a_spike", spike)):
        paths[name] = folder / f"{name}.csv"
        frame.to_csv(paths[name], float_format="%.6g")
    return paths


def run(argv, capsys):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def assert_cli_words(line):
    assert PYTHON_WORDS.search(line) is None, line
    assert "Traceback" not in line


# --- apply writes what its file holds -----------------------------------------------------------------------------


@pytest.mark.parametrize("units", ["deg", "rad"])
@pytest.mark.parametrize("suffix", [".csv", pytest.param(".parquet", marks=needs_pyarrow)])
def test_apply_writes_angles_that_say_so(files, units, suffix, tmp_path, capsys):
    output = tmp_path / f"angles{suffix}"
    status, _, err = run(["apply", files["calibration"], files["session"], "-o", output, "--units", units], capsys)
    assert status == 0, err
    recording = read_recording(output)
    assert recording.metadata["units"] == units and recording.metadata["calibration"] == "linear.skops"
    assert recording.metadata["layout"] == "cyberglove_22" and recording.y is None
    expected = load(files["calibration"]).transform(files["X"])
    np.testing.assert_array_equal(recording.X, np.deg2rad(expected) if units == "rad" else expected)
    status, out, _ = run(["inspect", output], capsys)
    words = {"deg": "calibrated angles in degrees", "rad": "calibrated angles in radians"}[units]
    assert status == 0 and f"{words}, calibrated with linear.skops)" in out
    assert f"per-sensor range ({'degrees' if units == 'deg' else 'radians'}):" in out
    assert "outside the glove's counts" not in out and "raw counts" not in out


# --- every reader refuses angles where counts are needed --------------------------------------------------------


READERS = {
    "apply": "apply {calibration} {angles} -o {folder}/again.csv",
    "rezero": "rezero {calibration} {angles} -o {folder}/r.skops",
    "fit": "fit {angles} -o {folder}/c.skops --cv 2",
}


@pytest.mark.parametrize("suffix", [".csv", pytest.param(".parquet", marks=needs_pyarrow)])
@pytest.mark.parametrize("command", sorted(READERS))
def test_a_recording_of_angles_is_refused_where_counts_are_needed(files, command, suffix, capsys):
    angles = files["folder"] / f"angles-{command}{suffix}"
    assert run(["apply", files["calibration"], files["session"], "-o", angles], capsys)[0] == 0
    status, out, err = run(READERS[command].format(angles=angles, **files).split(), capsys)
    assert status == FAILURE
    assert err.count("\n") == 1 and err.startswith(f"glove-calibrate {command}: error: "), err
    assert f"{angles} holds calibrated angles in degrees, calibrated with linear.skops, not raw counts" in err
    assert_cli_words(err)
    assert out == "" and not any((files["folder"] / n).exists() for n in ("again.csv", "r.skops", "c.skops"))


# --- files that do not say what they hold ----------------------------------------------------------------------


# (case, argv, exit status, phrases stderr must hold, phrases it must not)
PLAIN = [
    ("old-apply-output", "apply {calibration} {old_apply_output} -o {folder}/a.csv", FAILURE,
     ["old_apply_output.csv, data row 1 (index 0.0), column 'thumb_rotation': ", "is outside the count range "
      "1..254 of the cyberglove_22 layout", "of its values are negative, which no glove's count is: it may hold "
      "calibrated angles", "or pass --out-of-range clip to clip them to the range"], []),
    ("old-apply-output-clipped", "apply {calibration} {old_apply_output} -o {folder}/a.csv --out-of-range clip", 0,
     ["warning: LinearFlexCalibrator clipped", "it may hold calibrated angles"], ["error"]),
    ("angles-within-the-count-range", "apply {calibration} {angles_in_count_range} -o {folder}/a.csv", 0,
     ["warning: ", "was read as raw counts, but its values are not all whole numbers"], ["error"]),
    ("a-spike-in-counts", "apply {calibration} {counts_with_a_spike} -o {folder}/a.csv", FAILURE,
     ["counts_with_a_spike.csv, data row 8 (index 0.07), column 'index_mpj': 300 is outside the count range "
      "1..254", "a fault of the glove, its cable or the recording", "--out-of-range clip"], ["calibrated angles"]),
    ("a-spike-in-counts-clipped", "apply {calibration} {counts_with_a_spike} -o {folder}/a.csv --out-of-range clip",
     0, ["clipped 1 reading(s)"], ["error", "calibrated angles"]),
    ("a-spike-in-the-flat-posture", "rezero {calibration} {flat_with_a_spike} -o {folder}/r.skops", FAILURE,
     ["flat_with_a_spike.csv, data row 4", "column 'index_mpj': 300 is outside the count range 1..254",
      "drop those samples"], ["--out-of-range", "calibrated angles"]),
]


@pytest.mark.parametrize("argv, status, present, absent", [case[1:] for case in PLAIN], ids=[c[0] for c in PLAIN])
def test_a_plain_csv_is_read_as_counts_and_doubted_where_it_cannot_be(files, argv, status, present, absent, capsys):
    tokens = argv.format(**files).split()
    got, out, err = run(tokens, capsys)
    assert got == status, err
    said = [line for line in err.splitlines() if line.startswith("glove-calibrate ")]  # not the progress lines
    for line in said:
        assert line.startswith((f"glove-calibrate {tokens[0]}: warning: ", f"glove-calibrate {tokens[0]}: error: "))
        assert_cli_words(line)
    assert all(any(words in line for line in said) for words in present), err
    assert not any(words in line for line in said for words in absent), err
    if status == FAILURE:
        assert len(said) == 1 and said[0] == err.splitlines()[-1] and out == ""


@pytest.mark.parametrize("name, words", [
    ("old_apply_output", "read as raw counts, but some of its values are negative"),
    ("angles_in_count_range", "read as raw counts, but its values are not all whole numbers"),
    ("counts_with_a_spike", "raw counts, as its whole numbers suggest"),
], ids=["negative", "not-whole", "counts"])
def test_inspect_says_what_a_plain_csv_may_hold(files, name, words, capsys):
    status, out, _ = run(["inspect", files[name]], capsys)
    kind = next(line for line in out.splitlines() if line.startswith("kind:"))
    assert status == 0 and "does not say what it holds" in kind and words in kind


# --- the counts of another glove -----------------------------------------------------------------------------------


OTHER_GLOVES = {"cyberglove3_22": "CyberGlove III, 22 sensors", "cyberglove_18": "CyberGlove I/II, 18 sensors"}


@pytest.fixture(scope="module")
def other_gloves(simulated_session):
    return {layout: simulated_session(layout=layout, seed=1, n_repetitions=1) for layout in OTHER_GLOVES}


@pytest.mark.parametrize("layout", sorted(OTHER_GLOVES))
@pytest.mark.parametrize("command", ["apply", "rezero"])
@pytest.mark.parametrize("written", ["recording", "plain"])
def test_the_counts_of_another_glove_are_refused_in_the_clis_words(files, other_gloves, layout, command, written,
                                                                   tmp_path, capsys):
    """Not 'outside the count range ... a fault of the glove' nor sklearn's missing feature names."""
    X, y = other_gloves[layout]
    model = OTHER_GLOVES[layout]
    flat = (y["motion"] == "flat").to_numpy()
    path = tmp_path / "other.csv"
    if written == "recording":
        write_recording(path, X, y)
    else:
        X[flat].to_csv(path)
    output = tmp_path / ("a.csv" if command == "apply" else "r.skops")
    status, out, err = run([command, files["calibration"], path, "-o", output], capsys)
    assert status == FAILURE
    assert err == (f"glove-calibrate {command}: error: {path} holds the counts of a {model} ({layout}), but "
                   f"{files['calibration']} was fitted for a CyberGlove I/II, 22 sensors (cyberglove_22): calibrate it "
                   f"with a calibration fitted on a recording of this glove (glove-calibrate fit)\n")
    assert out == "" and not output.exists()
