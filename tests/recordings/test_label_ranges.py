"""Recording files refuse implausible nominal angles, on writing and on reading, naming the line and the column."""

import shutil

import numpy as np
import pytest

from glove_estimators import RecordingError, read_recording, write_recording
from glove_estimators.protocol import NOMINAL_ANGLE_RANGES, select


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=2, n_repetitions=1)


@pytest.fixture(scope="module")
def written(tmp_path_factory, session):
    return write_recording(tmp_path_factory.mktemp("good") / "good.csv", *session)


# (case id, sensor, the posture whose first row gets the value, the value as the CSV holds it)
CASES = [
    ("spread-full-turn", "ring_middle_abduction", "spread", "360"),
    ("spread-negative", "middle_index_abduction", "spread", "-25"),
    ("spread-inf", "pinky_ring_abduction", "spread", "inf"),
    ("fist-huge", "index_mpj", "fist", "1e6"),
    ("wrist-minus-a-turn", "wrist_pitch", "wrist_down", "-360"),
]


@pytest.mark.parametrize("sensor, motion, text", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_reading_refuses_an_implausible_label_at_its_line_and_column(tmp_path, session, written, sensor, motion,
                                                                     text):
    lines = written.read_text(encoding="utf-8").splitlines()
    column = f"nominal_{sensor}"
    position = lines[0].split(",").index(column)
    row = int(np.flatnonzero(select(session[1], motion))[0])
    cells = lines[1 + row].split(",")
    cells[position] = text
    lines[1 + row] = ",".join(cells)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    shutil.copy(written.with_suffix(".json"), bad.with_suffix(".json"))
    bounds = NOMINAL_ANGLE_RANGES[sensor]
    with pytest.raises(RecordingError) as caught:
        read_recording(bad)
    message = str(caught.value)
    assert message.startswith(f"{bad}, line {row + 2} (data row {row + 1}), column '{column}': nominal angle ")
    assert f"(motion '{motion}') is outside the plausible range {bounds.low:g}..{bounds.high:g} degrees" in message
    assert (caught.value.line, caught.value.column) == (row + 2, column)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
@pytest.mark.parametrize("value", [360.0, -25.0, np.inf, "twenty"], ids=["full-turn", "negative", "inf", "text"])
def test_writing_refuses_an_implausible_or_text_label_and_writes_nothing(tmp_path, session, suffix, value):
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    X, y = session
    y = y.copy()
    if isinstance(value, str):
        y["ring_middle_abduction"] = y["ring_middle_abduction"].astype(object)
    rows = select(y, "spread")
    y.loc[rows, "ring_middle_abduction"] = value
    row = int(np.flatnonzero(rows)[0])
    path = tmp_path / f"out{suffix}"
    with pytest.raises(RecordingError, match=rf"cannot write .*: y\.iloc\[{row}\], column 'ring_middle_abduction': "):
        write_recording(path, X, y)
    assert not list(tmp_path.iterdir())
