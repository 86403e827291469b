"""``fit`` refuses what the calibration cannot be fitted on, in the calibrator's own words, whichever path fails.

The grid search (``--grid-lut``) and the cross-validation fit the same
pipeline on the same folds; a fold the calibrator refuses must end the
command with the calibrator's message on one line, not sklearn's "All the N
fits failed" with a flattened traceback, serially and with ``--jobs 2``.
"""

import pytest
from sklearn.model_selection import cross_validate

from glove_estimators import comparison_pipelines
from glove_estimators.calibrators import CalibrationError
from glove_estimators.cli import main
from glove_estimators.cli._commands import CV_SCORER
from glove_estimators.evaluation import FoldError, RepetitionSplit, get_scorer
from glove_estimators.recordings import write_recording

FAILURE = 1


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=3, n_repetitions=2)


def without(motions, pair=None):
    """Drop the rows of these motions (of one pair only, if given)."""
    def keep(y):
        drop = y["motion"].isin(motions).to_numpy()
        if pair is not None:
            drop = drop & (y["pair"] == pair).to_numpy()
        return ~drop
    return keep


def contacts_only_in_repetition(repetition):
    def keep(y):
        return ~(y["motion"].isin(["contact", "pinch"]) & (y["repetition"] != repetition)).to_numpy()
    return keep


# (case, method, which rows the recording keeps)
REFUSALS = [
    ("thumb-without-contacts", "thumb", without(["contact", "pinch"])),
    ("thumb-contacts-in-one-repetition", "thumb", contacts_only_in_repetition(0)),
    ("isosurface-without-a-pairs-zero-trajectories", "isosurface",
     without(["zero_left", "zero_both", "zero_right"], pair="ring_pinky")),
]


def calibrator_message(X, y, method):
    """What cross-validating the pipeline in Python says: the calibrator's (or the splitter's) own refusal."""
    pipeline = comparison_pipelines(lut_resolution=8, include_thumb=True)[method]
    with pytest.raises((CalibrationError, FoldError)) as refused:
        cross_validate(pipeline, X, y, cv=RepetitionSplit(n_splits=2), scoring=get_scorer(CV_SCORER),
                       error_score="raise")
    return str(refused.value)


# Each refusal down each path, serially; and the first down the grid search in worker processes, whose errors
# come back pickled.
RUNS = [(case, path, None) for case in REFUSALS for path in ("grid", "cv")] + [(REFUSALS[0], "grid", 2)]


@pytest.mark.parametrize("method, keep, path, jobs", [(case[1], case[2], path, jobs) for case, path, jobs in RUNS],
                         ids=[f"{case[0]}-{path}-{'jobs-2' if jobs else 'serial'}" for case, path, jobs in RUNS])
def test_a_refused_fold_ends_fit_with_the_calibrators_message(session, method, keep, path, jobs, tmp_path, capsys):
    X, y = session
    rows = keep(y)
    recording = write_recording(tmp_path / "session.csv", X[rows], y[rows])
    argv = ["fit", str(recording), "-o", str(tmp_path / "c.skops"), "--method", method, "--cv", "2",
            "--protocol", "paper"]
    argv += ["--grid-lut", "8,16"] if path == "grid" else []
    argv += ["--jobs", str(jobs)] if jobs else []
    status = main(argv)
    out, err = capsys.readouterr()
    expected = calibrator_message(X[rows], y[rows], method)
    assert status == FAILURE, err
    assert "Traceback" not in err and "fits failed" not in err and "unexpected" not in err, err
    # Progress lines come first on stderr ("grid search over ..."); the error is the one last line.
    *progress, last = err.splitlines()
    assert last == f"glove-calibrate fit: error: {expected}"
    assert not any("error" in line for line in progress), progress
    assert out == "" and not (tmp_path / "c.skops").exists()
