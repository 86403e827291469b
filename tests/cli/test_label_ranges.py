"""glove-calibrate refuses implausible angles: the record options at once, a recording's labels before any fit."""

import shutil

import pytest

from glove_estimators.cli import main
from glove_estimators.protocol import FINGER_SPREAD_LABELS
from glove_estimators.recordings import write_recording

USAGE, FAILURE = 2, 1
HIGH = f"at most {FINGER_SPREAD_LABELS[1]:g} degrees"

# (case id, record options, words the one-line message must hold)
RECORD_OPTIONS = [
    ("wedge-huge", ["--wedge-deg", "1e6"], ["--wedge-deg", "1e+06", "wedge angle", HIGH]),
    ("wedge-full-turn", ["--wedge-deg", "360"], ["--wedge-deg", "360 is no plausible wedge angle", HIGH]),
    ("wedge-negative", ["--wedge-deg", "-25"], ["--wedge-deg", "-25", "above 0"]),
    ("wedge-inf", ["--wedge-deg", "inf"], ["--wedge-deg", "inf"]),
    ("wedge-nan", ["--wedge-deg", "nan"], ["--wedge-deg", "nan"]),
    ("wedge-text", ["--wedge-deg", "wide"], ["--wedge-deg", "'wide'"]),
    ("spread-huge", ["--spread-deg", "1e6"], ["--spread-deg", "1e+06 is no plausible measured spread", HIGH]),
    ("spread-negative", ["--spread-deg", "-25"], ["--spread-deg", "-25", "above 0"]),
    ("spread-one-of-three", ["--spread-deg", "28,360,27"], ["--spread-deg", "the middle_ring spread: 360", HIGH]),
    ("spread-inf-last", ["--spread-deg", "28,19,inf"], ["--spread-deg", "the ring_pinky spread: inf"]),
]


@pytest.mark.parametrize("options, words", [case[1:] for case in RECORD_OPTIONS], ids=[c[0] for c in RECORD_OPTIONS])
def test_record_refuses_an_implausible_angle_option_before_opening_the_glove(tmp_path, capsys, options, words):
    out = tmp_path / "s.csv"
    assert main(["record", "--emulate", "--yes", "-o", str(out), *options]) == USAGE
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("glove-calibrate record: error: argument ")
    for word in words:
        assert word in err
    assert not out.exists()


def test_fit_refuses_a_recording_whose_label_is_implausible_naming_its_line_and_column(simulated_session, tmp_path,
                                                                                       capsys):
    X, y = simulated_session(seed=1, n_repetitions=2)
    good = write_recording(tmp_path / "good.csv", X, y)
    lines = good.read_text(encoding="utf-8").splitlines()
    column = lines[0].split(",").index("nominal_ring_middle_abduction")
    row = int((y["motion"] == "spread").to_numpy().argmax())
    cells = lines[1 + row].split(",")
    cells[column] = "360"
    lines[1 + row] = ",".join(cells)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    shutil.copy(good.with_suffix(".json"), bad.with_suffix(".json"))
    assert main(["fit", str(bad), "-o", str(tmp_path / "c.skops")]) == FAILURE
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("glove-calibrate fit: error: ")
    assert f"bad.csv, line {row + 2} (data row {row + 1}), column 'nominal_ring_middle_abduction': nominal angle 360" \
        in err and "0..45 degrees" in err
    assert "unexpected" not in err and not (tmp_path / "c.skops").exists()
