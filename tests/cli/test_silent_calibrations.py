"""No silently wrong calibration from the CLI: rezero takes the flat posture only, fit refuses failed steps.

``rezero`` took the median of every frame it was given, so the session the
calibration was fitted on gave 13-23 degrees of "drift" and a shifted file,
with exit status 0. It now takes a labelled recording's flat frames, refuses
a recording that moves and has no labels, and records in the file when and
from what it re-zeroed. ``fit`` refuses a recording whose ``record`` checks
failed unless told ``--accept-failed-checks``, naming the steps.
"""

import datetime
import importlib.util

import numpy as np
import pytest

from glove_estimators import comparison_pipelines, load, save
from glove_estimators.calibrators import rezero
from glove_estimators.cli import main
from glove_estimators.cli._commands import MAX_FLAT_SPREAD_FRACTION
from glove_estimators.cli._record import protocol_steps
from glove_estimators.recordings import read_recording, write_recording

FAILURE = 1
SHIFT = 5.0  # counts: the glove sits differently after it is put on again
needs_pyarrow = pytest.mark.skipif(importlib.util.find_spec("pyarrow") is None, reason="needs the parquet extra")


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=5, n_repetitions=2)


@pytest.fixture(scope="module")
def calibration(session, tmp_path_factory):
    X, y = session
    train = ~y["motion"].str.startswith("wedge").to_numpy()
    return save(comparison_pipelines()["linear"].fit(X[train], y[train]), tmp_path_factory.mktemp("cal") / "c.skops")


def run(argv, capsys):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def assert_one_error_line(err, command, words):
    assert "Traceback" not in err and "unexpected" not in err, err
    assert err.count("\n") == 1 and err.startswith(f"glove-calibrate {command}: error: "), err
    assert words in err, err


# --- rezero ------------------------------------------------------------------------------------------------------


def flat_rows(y):
    return (y["motion"] == "flat").to_numpy()


def shifted_flat(X, y):
    """The flat frames shifted by a re-donning, the other frames as they were."""
    X = X.copy()
    X.loc[flat_rows(y)] += SHIFT
    return X


def write(kind):
    """How a case's frames go to disk: a labelled recording, an unlabelled one, or a plain CSV."""
    def labelled(path, X, y):
        return write_recording(path, X, y)

    def unlabelled(path, X, y):
        return write_recording(path, X)

    def plain(path, X, y):
        X.to_csv(path)
        return path
    return {"labelled": labelled, "unlabelled": unlabelled, "plain": plain}[kind]


# (how it is written, the file name, the frames it holds, the frames rezero must take, their shift in counts)
TAKEN = [
    pytest.param("labelled", "s.csv", lambda X, y: (X, y), lambda X, y: X[flat_rows(y)], 0.0,
                 id="the-fits-own-session"),
    pytest.param("labelled", "s.csv", lambda X, y: (shifted_flat(X, y), y),
                 lambda X, y: shifted_flat(X, y)[flat_rows(y)], SHIFT, id="a-session-after-re-donning"),
    pytest.param("labelled", "s.parquet", lambda X, y: (shifted_flat(X, y), y),
                 lambda X, y: shifted_flat(X, y)[flat_rows(y)], SHIFT, id="a-parquet-session", marks=needs_pyarrow),
    pytest.param("unlabelled", "f.csv", lambda X, y: (X[flat_rows(y)] + SHIFT, None),
                 lambda X, y: X[flat_rows(y)] + SHIFT, SHIFT, id="the-flat-posture-alone"),
    pytest.param("plain", "f.csv", lambda X, y: (X[flat_rows(y)] + SHIFT, None),
                 lambda X, y: X[flat_rows(y)] + SHIFT, SHIFT, id="a-plain-csv-of-the-flat-posture"),
]


@pytest.mark.parametrize("kind, name, frames, taken, shift", TAKEN)
def test_rezero_takes_the_flat_posture_and_nothing_else(session, calibration, kind, name, frames, taken, shift,
                                                       tmp_path, capsys):
    X, y = session
    on_disk = write(kind)(tmp_path / name, *frames(X, y))
    status, out, err = run(["rezero", calibration, on_disk, "-o", tmp_path / "r.skops"], capsys)
    assert status == 0, err
    flat = taken(X, y)
    expected_pipeline, expected_drift = rezero(load(calibration), flat)
    assert expected_drift.round(2).to_string() in out
    np.testing.assert_array_equal(load(tmp_path / "r.skops").transform(flat), expected_pipeline.transform(flat))
    assert (f"the {len(flat)} frames labelled flat" if kind == "labelled" else f"all {len(flat)} frames") in out
    # The flex sensors' flat medians moved by the shift alone (the fit's own flat frames: not at all).
    flex = expected_drift.loc[expected_drift["step"] == "LinearFlexCalibrator", "drift"]
    np.testing.assert_allclose(flex.to_numpy(dtype=float), shift, atol=1.0)


def moving(X, y):
    return X, None  # the whole session, every motion in it, without its labels


# (how it is written, the file name, the frames it holds, a phrase of the refusal)
REFUSED = [
    pytest.param("unlabelled", "m.csv", moving, "the glove moves in it", id="a-whole-session-without-labels"),
    pytest.param("plain", "m.csv", moving, "the glove moves in it", id="a-plain-csv-of-a-whole-session"),
    pytest.param("unlabelled", "m.parquet", moving, "the glove moves in it", id="a-parquet-session-without-labels",
                 marks=needs_pyarrow),
    pytest.param("labelled", "n.csv", lambda X, y: (X[~flat_rows(y)], y[~flat_rows(y)]),
                 "its labels hold no flat posture", id="labels-without-a-flat-posture"),
]


@pytest.mark.parametrize("kind, name, frames, words", REFUSED)
def test_rezero_refuses_what_holds_no_flat_posture(session, calibration, kind, name, frames, words, tmp_path, capsys):
    X, y = session
    on_disk = write(kind)(tmp_path / name, *frames(X, y))
    before = calibration.read_bytes()
    status, out, err = run(["rezero", calibration, on_disk], capsys)  # in place: the file must stay as it was
    assert status == FAILURE
    assert_one_error_line(err, "rezero", words)
    assert out == "" and calibration.read_bytes() == before


def test_a_flat_posture_that_moves_just_under_the_bound_is_taken(session, calibration, tmp_path, capsys):
    X, y = session
    flat = X[flat_rows(y)].copy()
    low, high = 1, 254  # the CyberGlove's counts
    bound = MAX_FLAT_SPREAD_FRACTION * (high - low)
    ramp = np.linspace(0, 1, len(flat))
    for spread, status in ((bound - 2, 0), (bound + 2, FAILURE)):
        moved = flat.assign(index_mpj=flat["index_mpj"].mean() + spread * ramp / 0.96)  # 2nd-98th percentile
        path = write_recording(tmp_path / f"flat-{status}.csv", moved)
        got, _, err = run(["rezero", calibration, path, "-o", tmp_path / "r.skops"], capsys)
        assert got == status, err


def test_the_file_records_each_rezeroing_and_inspect_shows_it(session, calibration, tmp_path, capsys):
    X, y = session
    status, out, _ = run(["inspect", calibration], capsys)
    assert status == 0 and "re-zeroed:       never: the offsets are the fit's" in out
    first = write_recording(tmp_path / "session.csv", shifted_flat(X, y), y)
    second = tmp_path / "flat.csv"
    (X[flat_rows(y)] - SHIFT).to_csv(second)
    output = tmp_path / "r.skops"
    started = datetime.datetime.now(datetime.timezone.utc)
    assert run(["rezero", calibration, first, "-o", output], capsys)[0] == 0
    assert run(["rezero", output, second], capsys)[0] == 0  # in place, the second time
    _, info = load(output, return_metadata=True)
    history = info["rezero_history"]
    assert [done["recording"] for done in history] == ["session.csv", "flat.csv"]
    assert [done["frames"] for done in history] == [int(flat_rows(y).sum())] * 2
    assert all(started <= datetime.datetime.fromisoformat(done["at"]) for done in history)
    assert info["rezeroed_at"] == history[-1]["at"]
    status, out, _ = run(["inspect", output], capsys)
    assert "re-zeroed:       2 time(s) since the fit" in out
    assert f"{history[0]['at']} from the {history[0]['frames']} frames labelled flat of session.csv" in out
    assert f"{history[1]['at']} from all {history[1]['frames']} frames (unlabelled, held still) of flat.csv" in out


# --- fit and the record checks ------------------------------------------------------------------------------------


def failed_step(number, motion, repetition, pair="", finger="", problems=("your index finger moved only 3 counts",)):
    return {"step": number, "motion": motion, "pair": pair, "finger": finger, "repetition": repetition,
            "problems": list(problems)}


FAILED = [failed_step(9, "zero_both", 0, pair="index_middle"), failed_step(17, "fist", 1),
          failed_step(30, "contact", 1, finger="ring", problems=("the glove sent 80 of 150 frames",))]

# (case, the recording's failed_checks, fit's extra options, exit status, phrases of the message or of stdout)
FIT_CASES = [
    ("three-failed-steps", FAILED, [], FAILURE,
     ["record's checks failed for 3 step(s)", "step 9 zero_both index_middle (repetition 0)",
      "step 17 fist (repetition 1)", "step 30 contact ring (repetition 1)", "--accept-failed-checks"]),
    ("three-failed-steps-accepted", FAILED, ["--accept-failed-checks"], 0, ["calibration written to"]),
    ("every-step-passed", [], [], 0, ["calibration written to"]),
    ("not-a-recording-of-record", None, [], 0, ["calibration written to"]),
    ("eleven-failed-steps", [failed_step(n, "flat", n % 2) for n in range(1, 12)], [], FAILURE,
     ["for 11 step(s)", "step 10 flat (repetition 0) and 1 more (glove-calibrate inspect lists them)"]),
    ("a-damaged-list", "yes", [], FAILURE, ["its metadata 'failed_checks' is not the list of steps"]),
    ("a-damaged-entry", [{"step": 9}], [], FAILURE, ["its metadata 'failed_checks' is not the list of steps"]),
]


@pytest.mark.parametrize("failed, options, status, words", [case[1:] for case in FIT_CASES],
                         ids=[case[0] for case in FIT_CASES])
def test_fit_refuses_failed_steps_unless_told(session, failed, options, status, words, tmp_path, capsys):
    X, y = session
    metadata = {} if failed is None else {"failed_checks": failed}
    recording = write_recording(tmp_path / "session.csv", X, y, metadata=metadata)
    output = tmp_path / "c.skops"
    got, out, err = run(["fit", recording, "-o", output, "--method", "linear", "--cv", "2", *options], capsys)
    assert got == status, err
    if status == FAILURE:
        assert_one_error_line(err.splitlines()[-1] + "\n", "fit", words[0])
        assert all(word in err for word in words), err
        assert not output.exists()
        return
    assert all(word in out for word in words)
    _, info = load(output, return_metadata=True)
    assert info.get("failed_checks_accepted") == (failed or None)
    inspected = run(["inspect", output], capsys)[1]
    assert ("record checks:   fitted with --accept-failed-checks" in inspected) == bool(failed)
    inspected = run(["inspect", recording], capsys)[1]
    if failed is None:
        assert "record checks" not in inspected
    elif not failed:
        assert "record checks:   every step passed" in inspected
    else:
        assert "3 step(s) kept although their check failed" in inspected
        assert "  step 30 contact ring (repetition 1): the glove sent 80 of 150 frames" in inspected


def test_record_writes_the_steps_it_kept_with_a_failed_check(tmp_path, monkeypatch, capsys):
    """End to end on the emulated glove: a declined redo is kept, written down, and fit refuses it."""
    monkeypatch.setattr("builtins.input", lambda prompt="": "n")
    output = tmp_path / "s.csv"
    status, out, err = run(["record", "--emulate", "--repetitions", "1", "--time-scale", "100", "--hold-seconds",
                            "0.3", "--motion-seconds", "0.6", "--emulate-mistake", "zero_both", "-o", output], capsys)
    assert status == 0, err
    failed = read_recording(output).metadata["failed_checks"]
    assert len(failed) == out.count("keeping it as it is") >= 1  # the short steps may fail besides the mistake
    number = next(n for n, step in enumerate(protocol_steps(1), start=1) if step.motion == "zero_both")
    assert (number, "zero_both", "index_middle", 0) in [(f["step"], f["motion"], f["pair"], f["repetition"])
                                                        for f in failed]
    assert all(f["problems"] and all(isinstance(p, str) for p in f["problems"]) for f in failed)
    status, _, err = run(["fit", output, "-o", tmp_path / "c.skops", "--method", "linear", "--cv", "2"], capsys)
    assert status == FAILURE and f"step {number} zero_both index_middle (repetition 0)" in err
