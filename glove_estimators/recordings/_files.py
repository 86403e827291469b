"""Recordings on disk: one CSV of the samples, one JSON sidecar that describes it.

A recording is ``X`` (raw counts, one column per sensor), optionally ``y``
(the labels, see glove_estimators.check_labels) and metadata. On disk it is two files side
by side, ``<name>.csv`` and ``<name>.json``.

The CSV has one header line, then one line per sample. Its columns are, in
order:

- the index: the sample time (``time_s``, seconds, for a float index) or the
  sample number (``sample``, for an integer index), or the index's own name;
- the sensors, in layout order, holding the counts;
- y's columns in y's order. A nominal-angle column, which y names by the bare
  sensor name, is written ``nominal_<sensor>`` so that it cannot be taken for
  a sensor column. ``true_<sensor>`` and the label columns keep their names.

A float is written as the shortest decimal that reads back to the same
float64 (Python's ``repr``); a float32 is written as its exact float64 value.
NaN is an empty field. Fields holding a comma, a quote or a line break are
quoted as RFC 4180 says.

The sidecar is a JSON object with the keys ``format``
(``"glove_estimators recording"``), ``schema_version`` (1), ``data_file``
(the CSV's file name), ``n_rows``, ``metadata`` (``layout``, ``handedness``,
``sample_rate_hz`` and whatever the user added) and ``columns``: one entry per
CSV column in CSV order with its ``name``, its ``part`` (``"index"``, ``"X"``
or ``"y"``), its ``dtype`` and, where the frame's name differs from the CSV's,
``frame_name``. The index entry also says whether it was a ``range``; a
categorical entry lists its ``categories`` and whether they are ``ordered``.
The reader restores every dtype from it and checks the CSV against it.

A ``.parquet`` recording is one file: the same columns under the same names,
each in the Arrow type of its dtype (float16 as float32, text and categories
as strings), and the sidecar's JSON in the file's key-value metadata under
``glove_estimators.recording``. It reads back with the same values and dtypes
as the CSV.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import math
import os
import warnings
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from .._extras import import_extra
from ..hand._layouts import FINGERS, LAYOUTS, PAIRS, get_layout, layout_for_columns
from ..protocol._labels import LABEL_COLUMNS, MOTIONS, LabelError, check_labels

SCHEMA_VERSION = 1
FORMAT_NAME = "glove_estimators recording"
#: The prefix of a nominal-angle column in the CSV; y itself names it by the bare sensor name.
NOMINAL_PREFIX = "nominal_"

_QUOTE_TRIGGERS = frozenset(',"\r\n')


class RecordingError(ValueError):
    """A recording cannot be written or read.

    The message names the file, the row and the column to blame where there
    is one, and says how to fix the problem when it can. The same facts are in
    the attributes ``path``, ``line`` (the 1-based line of the file, a CSV's
    header being line 1; None when no line is to blame), ``row`` (the 1-based
    data row; None when no row is to blame) and ``column``.
    """

    def __init__(self, message, *, path=None, line=None, column=None, row=None):
        super().__init__(message)
        self.path = path
        self.line = line
        self.column = column
        self.row = row


class Recording(NamedTuple):
    """A recording as :func:`read_recording` returns it.

    Attributes
    ----------
    X : pandas.DataFrame
        The raw counts: the sensor columns only, in layout order, indexed by
        sample time (or number). ``X.attrs`` holds a copy of ``metadata``.
    y : pandas.DataFrame or None
        The labels, with the same index as ``X``; None when none were written.
    metadata : dict
        ``layout`` (a layout name), ``handedness`` (``"right"`` or
        ``"left"``), ``sample_rate_hz`` (float or None) and whatever else
        was written.
    """

    X: pd.DataFrame
    y: pd.DataFrame | None
    metadata: dict


def recording_paths(path) -> tuple[Path, Path]:
    """The CSV and sidecar paths of a recording, from either of the two.

    Examples
    --------
    >>> [p.name for p in recording_paths("session.csv")]
    ['session.csv', 'session.json']
    >>> [p.name for p in recording_paths("session.json")]
    ['session.csv', 'session.json']
    """
    path = Path(path)
    if path.suffix.lower() not in (".csv", ".json"):
        raise RecordingError(f"{path}: a recording is a .csv file with a .json sidecar, or a .parquet file; "
                             f"name it {path.name}.csv (or {path.name}.parquet)", path=path)
    return path.with_suffix(".csv"), path.with_suffix(".json")


def write_recording(path, X, y=None, metadata=None) -> Path:
    """Write a recording as a CSV with a JSON sidecar beside it.

    Reading it back with :func:`read_recording` gives the same values, bit for
    bit, with the same dtypes.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV (``<name>.csv``) or the sidecar (``<name>.json``); both are
        written. Or ``<name>.parquet``: one Parquet file that holds the
        sidecar in its key-value metadata (``parquet`` extra, pyarrow). Existing
        files are replaced.
    X : pandas.DataFrame
        Raw counts, one column per sensor of one glove layout (any order; they
        are written in layout order), with a numeric index that rises strictly:
        the sample times in seconds, or sample numbers. Counts may be integers
        or floats; NaN and infinity are refused.
    y : pandas.DataFrame, optional
        Labels following the label contract (:func:`check_labels`), with the
        same index as ``X``. Missing values in a string column are written as
        the empty string, which the contract reads the same way.
    metadata : dict, optional
        Merged over ``X.attrs``. ``layout`` names the glove layout; without it
        the layout whose sensors are exactly X's columns is taken, and where
        two have those sensors (the CyberGlove I/II's ``cyberglove_22`` and
        the CyberGlove III's ``cyberglove3_22``) the counts choose, as in
        :func:`~glove_estimators.hand.layout_for_columns`.
        ``handedness`` defaults to the layout's, and ``sample_rate_hz`` to the
        median rate of a float time index. Everything must be JSON: strings,
        numbers, booleans, None, lists and dicts (tuples come back as lists).

    Returns
    -------
    pathlib.Path
        The CSV (or Parquet file) written.

    Raises
    ------
    RecordingError
        When the data would not read back: a column missing or not a sensor,
        NaN in a sensor column, timestamps unsorted or duplicated, labels
        breaking the contract, a dtype the format cannot hold, metadata that
        is not JSON. The message names the row (``X.iloc[i]``) and the column.

    See Also
    --------
    read_recording : read it back.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np, pandas as pd
    >>> from glove_estimators import get_layout
    >>> sensors = get_layout("cyberglove_18").names
    >>> X = pd.DataFrame(np.arange(36).reshape(2, 18) + 1, columns=sensors,
    ...                  index=pd.Index([0.0, 0.01], name="time_s"))
    >>> y = pd.DataFrame({"motion": ["flat", "fist"], "pair": ["", ""], "finger": ["", ""],
    ...                   "repetition": [0, 0], "index_mpj": [0.0, 90.0]}, index=X.index)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     csv_path = write_recording(os.path.join(folder, "session.csv"), X, y)
    ...     header = csv_path.read_text().splitlines()[0]
    ...     recording = read_recording(csv_path)
    >>> header.split(",")[:3], header.split(",")[-1]
    (['time_s', 'thumb_rotation', 'thumb_mpj'], 'nominal_index_mpj')
    >>> recording.X.equals(X), recording.y.equals(y)
    (True, True)
    >>> recording.metadata
    {'layout': 'cyberglove_18', 'handedness': 'right', 'sample_rate_hz': 100.0}
    """
    parquet = _is_parquet(path)
    data_path, sidecar_path = (Path(path), None) if parquet else recording_paths(path)
    if parquet:
        _import_pyarrow()  # before the checks, so that a missing extra is the first thing said
    place = _FramePlace(data_path)
    given_attrs = dict(getattr(X, "attrs", {}))
    X, layout_name = _checked_counts(X, metadata, place)
    recorded = _recording_metadata(X, given_attrs, layout_name, metadata, place)
    columns = [_index_column(X.index, place)]
    columns += [({"name": sensor, "part": "X", **_dtype_spec(X[sensor], place, sensor)}, X[sensor])
                for sensor in X.columns]
    if y is not None:
        columns += list(_label_columns(y, X, layout_name, place))
    specs = [spec for spec, _ in columns]
    _check_distinct_names(specs, place)

    sidecar = {
        "format": FORMAT_NAME,
        "schema_version": SCHEMA_VERSION,
        "data_file": data_path.name,
        "n_rows": len(X),
        "metadata": recorded,
    }
    # One line per column keeps a sidecar of dozens of columns readable.
    sidecar_text = (json.dumps(sidecar, indent=2, allow_nan=False)[:-2] + ',\n  "columns": [\n'
                    + ",\n".join("    " + json.dumps(spec) for spec in specs) + "\n  ]\n}\n")
    if parquet:
        _write_parquet(data_path, sidecar_text, columns)
        return data_path
    texts = [_encode(series, spec) for spec, series in columns]
    lines = [",".join(_quoted(spec["name"]) for spec in specs)]
    lines += [",".join(fields) for fields in zip(*texts)]
    _replace_file(data_path, "\n".join(lines) + "\n")
    _replace_file(sidecar_path, sidecar_text)
    return data_path


def read_recording(path) -> Recording:
    """Read a recording written by :func:`write_recording`.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV or its sidecar, or a ``.parquet`` file (which needs the
        ``parquet`` extra, pyarrow).

    Returns
    -------
    Recording
        ``(X, y, metadata)``, with the dtypes written; ``X.attrs`` holds the
        metadata.

    Raises
    ------
    RecordingError
        When the sidecar is missing, not UTF-8, not JSON or damaged (a key
        missing, a value of the wrong type, a dtype no recording holds), a
        column is missing or appears twice (in the header, against the
        sidecar, or in the sidecar, against the layout), a file is not UTF-8
        text, a value does not parse or does not fit its dtype (``1e400`` in a
        float column, ``2**63`` in an int64 one), a sensor column holds NaN,
        the timestamps are unsorted or duplicated, a label is unknown, a line
        has too few or too many fields or the file ends early. The message
        names the file, the CSV line (the header is line 1) with its data row
        (the row alone in a Parquet file), and the column.

    See Also
    --------
    write_recording : the format, and the Examples.

    Notes
    -----
    A CSV is parsed by pandas' C parser in the sidecar's dtypes, with the
    values Python's ``float`` and ``int`` would give. Only when that finds
    something wrong is the file read again one value at a time, to name the
    line and the column of the first problem.
    """
    if _is_parquet(path):
        return _read_parquet(Path(path))
    csv_path, sidecar_path = recording_paths(path)
    sidecar = _read_sidecar(csv_path, sidecar_path)
    layout = _sidecar_layout(sidecar, sidecar_path)
    specs = sidecar["columns"]
    try:
        return _assemble(_read_csv_fast(csv_path, specs, sidecar["n_rows"]), sidecar, layout, _FastPlace())
    except _Diagnose:
        # The row-by-row reader finds the problem and names its line, or reads what the fast one would not vouch for.
        return _read_csv_rows(csv_path, sidecar, layout)


def _read_csv_rows(csv_path, sidecar, layout):
    """The recording read one value at a time in Python: slow, but it knows the line of every value."""
    specs = sidecar["columns"]
    texts, lines = _read_csv_fields(csv_path, [spec["name"] for spec in specs], sidecar["n_rows"])
    place = _FilePlace(csv_path, lines)
    values = {spec["name"]: _decode(texts.pop(spec["name"]), spec, place) for spec in specs}
    return _assemble(values, sidecar, layout, place)


def _assemble(values, sidecar, layout, place):
    """The recording from its decoded columns (by file name), after the checks every reader makes."""
    specs, metadata = sidecar["columns"], sidecar["metadata"]
    index_spec = specs[0]
    index = pd.Index(values[index_spec["name"]], name=index_spec.get("frame_name"))
    _check_times(index.to_numpy(), place, index_spec["name"])
    if index_spec.get("range"):
        index = _as_range_index(index)
    X = _frame({sensor: values[sensor] for sensor in layout.names}, index)
    _check_counts_finite(X, place)
    label_specs = [spec for spec in specs if spec["part"] == "y"]
    y = None
    if label_specs:
        y = _frame({spec.get("frame_name", spec["name"]): values[spec["name"]] for spec in label_specs}, index.copy())
        _check_label_values(y, place, {spec.get("frame_name", spec["name"]): spec["name"] for spec in label_specs})
    X.attrs = copy.deepcopy(metadata)
    return Recording(X, y, metadata)


# --- where a problem is -----------------------------------------------------


class _FilePlace:
    """Names places in a CSV being read: the file, its line, the data row and the column."""

    def __init__(self, path, lines):
        self.path = path
        self.lines = lines

    def error(self, problem, row=None, column=None):
        where = str(self.path)
        line = None
        if row is not None:
            line = self.lines[row] if self.lines is not None else None
            where += f", line {line} (data row {row + 1})" if line is not None else f", data row {row + 1}"
        if column is not None:
            where += f", column {column!r}"
        return RecordingError(f"{where}: {problem}", path=self.path, line=line, column=column,
                              row=None if row is None else row + 1)


class _Diagnose(Exception):
    """The fast reader met something it does not vouch for: the row-by-row reader decides."""


class _FastPlace:
    """Where the fast reader finds a problem it hands the file to the row-by-row reader, which names it."""

    def error(self, problem, row=None, column=None):
        return _Diagnose(problem)


class _FramePlace:
    """Names places in the frames being written: ``X.iloc[row]`` and the column."""

    def __init__(self, path, frame="X"):
        self.path = path
        self.frame = frame

    def error(self, problem, row=None, column=None):
        where = f"cannot write {self.path}: {self.frame}"
        if row is not None:
            where += f".iloc[{row}]"
        if column is not None:
            where += f", column {column!r}"
        return RecordingError(f"{where}: {problem}", path=self.path, column=column)

    def of(self, frame):
        return _FramePlace(self.path, frame)


# --- checks shared by the writer and the reader -----------------------------


def _check_times(times, place, column):
    """The index must rise strictly: sorted, no duplicates, no NaN."""
    if times.dtype.kind == "f" and np.isnan(times).any():
        row = int(np.flatnonzero(np.isnan(times))[0])
        raise place.error("missing timestamp; every sample needs its time", row, column)
    bad = np.flatnonzero(~(times[1:] > times[:-1]))
    if bad.size:
        row = int(bad[0]) + 1
        before, now = times[row - 1].item(), times[row].item()
        problem = (f"timestamp {now!r} duplicates the row before" if now == before
                   else f"timestamp {now!r} is earlier than the row before ({before!r}): the rows are not in time order")
        raise place.error(f"{problem}; sort the samples by time and drop the duplicates "
                          f"(X = X[~X.index.duplicated()].sort_index(), and y likewise)", row, column)


def _check_counts_finite(X, place):
    for sensor in X.columns:
        values = X[sensor].to_numpy()
        if values.dtype.kind == "f" and not np.isfinite(values).all():
            row = int(np.flatnonzero(~np.isfinite(values))[0])
            shown = "NaN" if np.isnan(values[row]) else repr(values[row].item())
            raise place.error(f"{shown} in a sensor column; X holds raw counts and has no missing values: "
                              f"drop the sample or fill the gap (labels may hold NaN, counts may not)", row, sensor)


_LABEL_VALUES = {"motion": MOTIONS, "pair": PAIRS + ("",), "finger": FINGERS + ("",)}


def _check_label_values(y, place, csv_names=None):
    """check_labels, with the failing row and column located for the message."""
    csv_names = csv_names or {}
    missing = [column for column in LABEL_COLUMNS if column not in y.columns]
    if missing:
        raise place.error(f"the label column {missing[0]!r} is missing; y needs {', '.join(LABEL_COLUMNS)}",
                          column=missing[0])
    try:
        check_labels(y)
    except LabelError as err:
        for column, allowed in _LABEL_VALUES.items():
            values = y[column].fillna("").astype(str)
            bad = np.flatnonzero(~values.isin(allowed).to_numpy())
            if bad.size:
                row = int(bad[0])
                raise place.error(f"unknown {column} {values.iloc[row]!r}; it must be one of "
                                  f"{', '.join(repr(a) for a in allowed)}", row, csv_names.get(column, column)) from None
        repetition = y["repetition"]
        column = csv_names.get("repetition", "repetition")
        if not pd.api.types.is_integer_dtype(repetition):
            raise place.error(f"repetition must have an integer dtype, not {repetition.dtype}; convert it with "
                              f"y['repetition'].astype('int64')", column=column) from None
        negative = np.flatnonzero(repetition.to_numpy() < 0)
        if negative.size:
            row = int(negative[0])
            raise place.error(f"repetition {repetition.iloc[row].item()!r} is negative; repetitions count from 0",
                              row, column) from None
        raise place.error(str(err)) from None


# --- writing ------------------------------------------------------------------


def _checked_counts(X, metadata, place):
    """X with its sensors in layout order, and the layout's name."""
    if not isinstance(X, pd.DataFrame):
        raise place.error(f"X must be a pandas DataFrame of raw counts, one column per sensor, got {type(X).__name__}")
    if not all(isinstance(column, str) for column in X.columns) or X.columns.has_duplicates:
        raise place.error(f"X's columns must be distinct sensor names, got {list(X.columns)!r}")
    named = (metadata or {}).get("layout", X.attrs.get("layout"))
    if named is None:
        matching = [lay for lay in LAYOUTS.values() if set(lay.names) == set(X.columns)]
        if not matching:
            raise place.error(f"X's columns are the sensors of no glove layout ({', '.join(LAYOUTS)}); "
                              f"pass metadata={{'layout': ...}} to be told which columns are missing or extra")
        layout = matching[0]
    else:
        try:
            layout = get_layout(named)
        except ValueError as err:
            raise place.error(f"metadata 'layout': {err}") from None
        if LAYOUTS.get(layout.name) != layout.with_handedness("right"):
            raise place.error(f"layout {layout.name!r} is not a built-in layout, so a file cannot name it; "
                              f"use one of {', '.join(LAYOUTS)}")
        missing = [sensor for sensor in layout.names if sensor not in X.columns]
        if missing:
            raise place.error(f"X lacks the sensor column(s) {', '.join(missing)} of layout {layout.name!r}",
                              column=missing[0])
        extra = [column for column in X.columns if column not in layout]
        if extra:
            raise place.error(f"{extra[0]!r} is not a sensor of layout {layout.name!r}; X holds sensor counts only: "
                              f"put labels in y and metadata in metadata=", column=extra[0])
    X = X[list(layout.names)]
    for sensor in X.columns:
        if X[sensor].dtype.kind not in "iuf" or not isinstance(X[sensor].dtype, np.dtype):
            raise place.error(f"a sensor column holds counts, as integers or floats, not {X[sensor].dtype}",
                              column=sensor)
    _check_counts_finite(X, place)
    if named is None:  # the CyberGlove II and III share their names: the counts tell them apart
        layout = layout_for_columns(X.columns, counts=X.to_numpy(dtype=np.float64))
    return X, layout.name


def _recording_metadata(X, given_attrs, layout_name, metadata, place):
    recorded = {**given_attrs, **(metadata or {})}
    named = recorded.get("layout")
    recorded["layout"] = layout_name
    if hasattr(named, "handedness"):
        recorded.setdefault("handedness", named.handedness)
    recorded.setdefault("handedness", get_layout(layout_name).handedness)
    if recorded["handedness"] not in ("right", "left"):
        raise place.error(f"metadata 'handedness' must be 'right' or 'left', got {recorded['handedness']!r}")
    rate = recorded.get("sample_rate_hz")
    if rate is None and X.index.dtype.kind == "f" and len(X) > 1:
        rate = float(1.0 / np.median(np.diff(X.index.to_numpy())))
    if rate is not None:
        if isinstance(rate, bool) or not isinstance(rate, (int, float, np.number)) or not 0 < rate < math.inf:
            raise place.error(f"metadata 'sample_rate_hz' must be a positive number or None, got {rate!r}")
        rate = float(rate)
    recorded["sample_rate_hz"] = rate
    try:
        return json.loads(json.dumps(recorded, allow_nan=False, default=_json_number))
    except (TypeError, ValueError) as err:
        raise place.error(f"the metadata cannot be stored as JSON ({err}); keep to strings, finite numbers, "
                          f"booleans, None, lists and dicts with string keys") from None


def _json_number(value):
    if isinstance(value, (np.integer, np.floating, np.bool_)):
        return value.item()
    raise TypeError(f"{type(value).__name__} {value!r} is not JSON")


def _index_column(index, place):
    if isinstance(index, pd.MultiIndex) or index.dtype.kind not in "iuf" or not isinstance(index.dtype, np.dtype):
        raise place.error(f"X's index must hold the sample times in seconds (floats) or the sample numbers "
                          f"(integers), not {index.dtype}; for a DatetimeIndex use "
                          f"X.index = (X.index - X.index[0]).total_seconds() and keep the start in metadata")
    name = index.name
    if name is not None and not isinstance(name, str):
        raise place.error(f"X's index name must be a string or None, got {name!r}")
    column = name or ("time_s" if index.dtype.kind == "f" else "sample")
    series = pd.Series(index.to_numpy(), name=column)
    spec = {"name": column, "part": "index", **_dtype_spec(series, place, column),
            "frame_name": name, "range": isinstance(index, pd.RangeIndex)}
    _check_times(series.to_numpy(), place, column)
    return spec, series


def _label_columns(y, X, layout_name, place):
    """(spec, column) for each column of y, nominal angles renamed."""
    place_y = place.of("y")
    if not isinstance(y, pd.DataFrame):
        raise place_y.error(f"y must be a pandas DataFrame of labels, got {type(y).__name__}")
    if not all(isinstance(column, str) for column in y.columns) or y.columns.has_duplicates:
        raise place_y.error(f"y's columns must be distinct strings, got {list(y.columns)!r}")
    if len(y) != len(X):
        raise place_y.error(f"y has {len(y)} rows but X has {len(X)}; pass the labels of the same samples")
    differs = np.flatnonzero(y.index.to_numpy() != X.index.to_numpy())
    if differs.size:
        row = int(differs[0])
        raise place_y.error(f"y's index {y.index[row]!r} differs from X's {X.index[row]!r}; "
                            f"y must have X's index", row)
    _check_label_values(y, place_y)
    sensors = get_layout(layout_name)
    for column in y.columns:
        csv_name = NOMINAL_PREFIX + column if column in sensors else column
        spec = {"name": csv_name, "part": "y", **_dtype_spec(y[column], place_y, column)}
        if csv_name != column:
            spec["frame_name"] = column
        yield spec, y[column]


def _check_distinct_names(specs, place):
    seen = {}
    for spec in specs:
        if spec["name"] in seen:
            raise place.of(spec["part"]).error(
                f"its CSV column {spec['name']!r} would clash with one of {seen[spec['name']]}; rename one of them",
                column=spec.get("frame_name") or spec["name"])
        seen[spec["name"]] = spec["part"]


def _dtype_spec(series, place, column):
    """The sidecar's description of a column's dtype; refuses what the CSV cannot hold exactly."""
    dtype = series.dtype
    if isinstance(dtype, pd.CategoricalDtype):
        categories = list(dtype.categories)
        if not all(isinstance(c, str) for c in categories):
            raise place.error("a categorical column must have string categories", column=column)
        if "" in categories and series.isna().any():
            raise place.error("'' is a category and values are missing: the CSV cannot tell them apart",
                              int(np.flatnonzero(series.isna().to_numpy())[0]), column)
        return {"dtype": "category", "categories": categories, "ordered": bool(dtype.ordered)}
    if isinstance(dtype, pd.StringDtype):
        return {"dtype": str(dtype)}  # pandas holds strings and missing values only
    if dtype == object:
        not_text = np.flatnonzero([not isinstance(v, str) and not _is_missing(v) for v in series.to_numpy()])
        if not_text.size:
            row = int(not_text[0])
            raise place.error(f"{series.iloc[row]!r} in a text column; text columns hold strings only", row, column)
        return {"dtype": str(dtype)}
    if isinstance(dtype, np.dtype) and (dtype.kind in "biu" or (dtype.kind == "f" and dtype.itemsize <= 8)):
        return {"dtype": dtype.name}
    raise place.error(f"dtype {dtype} cannot be stored; use int64, float64, float32, bool, str or category",
                      column=column)


def _encode(series, spec):
    """The CSV text of each value of a column."""
    dtype = spec["dtype"]
    if dtype.startswith("float"):
        return ["" if value != value else repr(value) for value in series.to_numpy(dtype=np.float64).tolist()]
    if dtype.startswith(("int", "uint")):
        return [str(value) for value in series.to_numpy().tolist()]
    if dtype == "bool":
        return ["True" if value else "False" for value in series.to_numpy().tolist()]
    return [_quoted(value) if isinstance(value, str) else "" for value in series.astype(object).tolist()]


def _is_missing(value):
    return value is None or value is pd.NA or (isinstance(value, float) and value != value)


def _quoted(text):
    if _QUOTE_TRIGGERS.isdisjoint(text):
        return text
    return '"' + text.replace('"', '""') + '"'


def _replace_file(path, text):
    """Write ``text`` to ``path`` through a temporary file, so a crash leaves the old file whole."""
    partial = path.with_name(path.name + ".partial")
    with open(partial, "w", encoding="utf-8", newline="") as file:
        file.write(text)
    os.replace(partial, path)


# --- reading ------------------------------------------------------------------


def _read_sidecar(csv_path, sidecar_path):
    if not sidecar_path.is_file():
        raise RecordingError(
            f"{csv_path}: no sidecar {sidecar_path.name} beside it. A recording is a CSV with a JSON sidecar "
            f"that holds its metadata and dtypes; write both with write_recording", path=sidecar_path)
    text = _utf8_text(_read_bytes(sidecar_path), sidecar_path, "sidecar")
    try:
        sidecar = json.loads(text)
    except json.JSONDecodeError as err:
        raise RecordingError(f"{sidecar_path}, line {err.lineno}: not valid JSON ({err.msg})",
                             path=sidecar_path, line=err.lineno) from None
    except RecursionError:
        raise RecordingError(f"{sidecar_path}: not a recording sidecar (nested too deeply to read)",
                             path=sidecar_path) from None
    return _check_sidecar(sidecar, sidecar_path, text)


def _read_bytes(path):
    try:
        return path.read_bytes()
    except OSError as err:
        raise RecordingError(f"{path}: cannot read it ({err.strerror or err}); check its permissions",
                             path=path) from None


def _utf8_text(data, path, what, header=None):
    """``data`` decoded as UTF-8; else a RecordingError naming the line (and the CSV column) of the first bad byte."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        start_of_line = data.rfind(b"\n", 0, err.start) + 1
        column = None
        if header is not None and line > 1:
            before = data[start_of_line:err.start].decode("utf-8", "replace")
            position = len(next(csv.reader([before]), [""])) - 1
            column = header[position] if position < len(header) else None
        where = f"{path}, line {line}" + (f", column {column!r}" if column is not None else "")
        raise RecordingError(f"{where}: byte 0x{data[err.start]:02x} is not UTF-8 text; a recording's {what} is "
                             f"UTF-8. Is it a binary file, or was it saved in another encoding? Save it as UTF-8, or "
                             f"write the recording again", path=path, line=line, column=column) from None


_INTEGER_DTYPES = frozenset(f"{kind}{bits}" for kind in ("int", "uint") for bits in (8, 16, 32, 64))
_COUNT_DTYPES = _INTEGER_DTYPES | {"float16", "float32", "float64"}


def _check_sidecar(sidecar, path, text=None):
    """The sidecar (or a Parquet file's metadata) if well formed; else a RecordingError naming the key or column."""
    def damaged(problem, spec=None):
        column = None if spec is None else spec.get("name")
        line = _spec_line(text, column) if isinstance(column, str) else None
        where = f"{path}" + (f", line {line}" if line else "") + (f", column {column!r}" if column is not None else "")
        return RecordingError(f"{where}: damaged sidecar: {problem}; write the recording again",
                              path=path, line=line, column=column)

    if not isinstance(sidecar, dict) or sidecar.get("format") != FORMAT_NAME:
        raise RecordingError(f"{path}: not a recording sidecar (its 'format' should be {FORMAT_NAME!r})", path=path)
    version = sidecar.get("schema_version")
    if version != SCHEMA_VERSION:
        raise RecordingError(f"{path}: schema_version {version!r}; this glove_estimators reads version "
                             f"{SCHEMA_VERSION}, upgrade it to read newer files", path=path)
    for key in ("n_rows", "metadata", "columns"):
        if key not in sidecar:
            raise damaged(f"it lacks the key {key!r}: it needs n_rows, metadata and columns")
    n_rows, metadata, columns = sidecar["n_rows"], sidecar["metadata"], sidecar["columns"]
    if isinstance(n_rows, bool) or not isinstance(n_rows, int) or n_rows < 0:
        raise damaged(f"'n_rows' must be a whole number >= 0, not {n_rows!r}")
    if not isinstance(metadata, dict):
        raise damaged(f"'metadata' must be an object, not {type(metadata).__name__}")
    if metadata.get("handedness") not in ("right", "left"):
        raise damaged(f"metadata 'handedness' must be 'right' or 'left', not {metadata.get('handedness')!r}")
    rate = metadata.get("sample_rate_hz")
    if rate is not None and (isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0 < rate < math.inf):
        raise damaged(f"metadata 'sample_rate_hz' must be a positive number or null, not {rate!r}")
    if not isinstance(columns, list) or not columns:
        raise damaged("'columns' must be a list of the columns, the index column first")
    seen = set()
    for position, spec in enumerate(columns):
        if not isinstance(spec, dict) or not {"name", "part", "dtype"} <= spec.keys():
            raise damaged(f"column entry {position} must be an object with a name, a part and a dtype, not {spec!r}")
        name, part = spec["name"], spec["part"]
        if not isinstance(name, str):
            raise damaged(f"column entry {position} has the name {name!r}; a name is a string")
        if part not in (("index",) if position == 0 else ("X", "y")):
            raise damaged(f"its part is {part!r}; the first column is the 'index', the others 'X' or 'y'", spec)
        if name in seen:
            raise damaged(f"column {name!r} is listed twice, but columns come each with a distinct name", spec)
        seen.add(name)
        if not isinstance(spec.get("frame_name", ""), (str, type(None))):
            raise damaged(f"its frame_name must be a string or null, not {spec['frame_name']!r}", spec)
        problem = _dtype_problem(spec)
        if problem:
            raise damaged(problem, spec)
    return sidecar


def _dtype_problem(spec):
    """Why a column's recorded dtype is impossible for its part, or None."""
    dtype, part = spec["dtype"], spec["part"]
    if not isinstance(dtype, str):
        return f"its dtype must be a string such as 'int64', not {dtype!r}"
    if part in ("index", "X") and dtype not in _COUNT_DTYPES:
        held = "the sample times or numbers" if part == "index" else "counts"
        return f"its dtype is {dtype!r}, but the {'index' if part == 'index' else 'sensor column'} holds {held}: " \
               f"an integer or float dtype"
    if part == "index" and not isinstance(spec.get("range", False), bool):
        return f"its 'range' must be true or false, not {spec['range']!r}"
    if dtype in _COUNT_DTYPES or dtype in ("bool", "object"):
        return None
    if dtype == "category":
        categories = spec.get("categories")
        if not isinstance(categories, list) or not all(isinstance(c, str) for c in categories) \
                or len(set(categories)) != len(categories):
            return "a category column needs 'categories', a list of distinct strings"
        if not isinstance(spec.get("ordered", False), bool):
            return f"its 'ordered' must be true or false, not {spec['ordered']!r}"
        return None
    try:
        is_text = isinstance(pd.api.types.pandas_dtype(dtype), pd.StringDtype)
    except (TypeError, ValueError, ImportError):
        is_text = False
    if not is_text:
        return (f"its dtype {dtype!r} is none a recording holds: int8..int64, uint8..uint64, float16..float64, "
                f"bool, category, object or a pandas string dtype")
    return None


def _spec_line(text, name):
    """The line of the sidecar that describes column ``name`` (the writer puts one column on a line), or None."""
    if text is None:
        return None
    needle = f'"name": {json.dumps(name)}'
    return next((number for number, line in enumerate(text.splitlines(), start=1) if needle in line), None)


def _sidecar_layout(sidecar, sidecar_path):
    """The layout the sidecar names, after checking that its sensor columns are exactly the layout's."""
    try:
        layout = get_layout(sidecar["metadata"].get("layout"))
    except ValueError as err:
        raise RecordingError(f"{sidecar_path}: metadata 'layout': {err}", path=sidecar_path) from None
    listed = [spec["name"] for spec in sidecar["columns"] if spec["part"] == "X"]
    for sensor in layout.names:
        if sensor not in listed:
            raise RecordingError(f"{sidecar_path}: the sensor column {sensor!r} of layout {layout.name!r} is not "
                                 f"in the recording", path=sidecar_path, column=sensor)
    for name in listed:
        if name not in layout:
            raise RecordingError(f"{sidecar_path}: column {name!r} is listed as a sensor but layout "
                                 f"{layout.name!r} has no such sensor", path=sidecar_path, column=name)
    return layout


# pandas before 3.1 parses floats correctly rounded (as float() does) only with this converter.
_EXACT_FLOATS = {} if tuple(int(part) for part in pd.__version__.split(".")[:2]) >= (3, 1) else {
    "float_precision": "round_trip"}


def _read_csv_fast(csv_path, specs, n_rows):
    """The CSV's columns (by file name) through pandas' C parser, decoded as the sidecar says.

    Gives the values the row-by-row reader gives, or raises _Diagnose for
    anything it does not vouch for, from a short line to a value out of range.
    """
    try:
        data = csv_path.read_bytes()
    except OSError:
        raise _Diagnose("unreadable") from None
    if not data.endswith(b"\n"):
        raise _Diagnose("empty or cut short")
    try:
        with io.TextIOWrapper(io.BytesIO(data), encoding="utf-8", newline="") as text:
            header = next(csv.reader(text, strict=True))
    except (UnicodeDecodeError, csv.Error, StopIteration):
        raise _Diagnose("header") from None
    by_name = {spec["name"]: spec for spec in specs}
    if len(header) != len(by_name) or set(header) != set(by_name):
        raise _Diagnose("header")
    _check_field_counts(data, len(header), n_rows)
    floats = [name for name in header if by_name[name]["dtype"].startswith("float")]
    dtypes = {name: "float64" if name in floats else by_name[name]["dtype"]
              if by_name[name]["dtype"] in _INTEGER_DTYPES else object for name in header}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # pandas warns where it drops or guesses: never read silently
            frame = pd.read_csv(io.BytesIO(data), header=0, names=header, dtype=dtypes,
                                na_values={name: [""] for name in floats}, keep_default_na=False,
                                skip_blank_lines=False, index_col=False, encoding="utf-8", engine="c", **_EXACT_FLOATS)
    except (ValueError, TypeError, OverflowError, UnicodeError, Warning):
        raise _Diagnose("pandas") from None
    if len(frame) != n_rows:
        raise _Diagnose("rows")
    values = {name: _decode_fast(frame[name], by_name[name]) for name in header}
    infinite = [name for name in floats if np.isinf(values[name]).any()]
    if infinite:
        _check_infinity_words(data, header, infinite, values)
    return values


def _check_field_counts(data, n_fields, n_rows):
    """Raise _Diagnose unless every line of the CSV has ``n_fields`` fields and every quote is RFC 4180's.

    pandas fills a short line with empty fields, which a float column takes
    for NaN; counting the separators outside quotes catches it. pandas itself
    refuses a long line, so the total can only come out right if every line
    has its ``n_fields - 1`` commas.
    """
    if b'"' not in data:
        n_commas = data.count(b",")
    else:
        raw = np.frombuffer(data, np.uint8)
        quotes = np.flatnonzero(raw == ord('"'))
        if len(quotes) % 2:
            raise _Diagnose("quotes")
        opens, closes = quotes[0::2], quotes[1::2]
        escaped = closes[:-1] + 1 == opens[1:]  # '""' inside a quoted field
        starts = opens[np.concatenate([[True], ~escaped])]
        ends = closes[np.concatenate([~escaped, [True]])]
        before = raw[np.maximum(starts - 1, 0)]
        after = raw[np.minimum(ends + 1, len(raw) - 1)]
        separators = np.array([ord(","), ord("\n"), ord("\r")], np.uint8)
        if not (np.isin(before, separators) | (starts == 0)).all() or not np.isin(after, separators).all():
            raise _Diagnose("quotes")
        commas = np.flatnonzero(raw == ord(","))
        n_commas = int(np.count_nonzero(np.searchsorted(quotes, commas) % 2 == 0))
    if n_commas != (n_rows + 1) * (n_fields - 1):
        raise _Diagnose("field count")


def _decode_fast(series, spec):
    """One column from pandas in the sidecar's dtype; the same values as :func:`_decode`, or _Diagnose."""
    dtype = spec["dtype"]
    if dtype in _INTEGER_DTYPES:
        values = series.to_numpy()
        if values.dtype != dtype:
            raise _Diagnose(dtype)
        return values
    if dtype.startswith("float"):
        wide = series.to_numpy()
        if wide.dtype != np.float64:
            raise _Diagnose(dtype)
        if dtype == "float64":
            return wide
        with np.errstate(over="ignore"):
            narrow = wide.astype(dtype)
        if (np.isinf(narrow) & np.isfinite(wide)).any():
            raise _Diagnose("overflow")
        return narrow
    texts = series.to_numpy(dtype=object)
    if dtype == "bool":
        true = texts == "True"
        if not (true | (texts == "False")).all():
            raise _Diagnose("bool")
        return true
    if dtype == "category":
        categories = spec["categories"]
        values = pd.Categorical(texts, categories=categories, ordered=spec.get("ordered", False))
        unknown = values.codes == -1
        if "" not in categories:
            unknown &= texts != ""
        if unknown.any():
            raise _Diagnose("category")
        return values
    if dtype == "object":
        return texts
    return pd.array(texts, dtype=pd.api.types.pandas_dtype(dtype))


def _check_infinity_words(data, header, columns, values):
    """An infinite value must be written as one (``inf``); a number too large for a float (``1e400``) is refused."""
    texts = pd.read_csv(io.BytesIO(data), header=0, names=header, usecols=columns, dtype=object, na_filter=False,
                        skip_blank_lines=False, index_col=False, encoding="utf-8", engine="c")
    for column in columns:
        written = texts[column].to_numpy(dtype=object)[np.isinf(values[column])]
        if not all(text.strip().lstrip("+-").lower() in _INFINITY_WORDS for text in written):
            raise _Diagnose("overflow")


def _read_csv_fields(csv_path, expected, n_rows):
    """The CSV's text, column by column, and each data row's line number; checks its shape."""
    if not csv_path.is_file():
        raise RecordingError(f"{csv_path}: no such file; its sidecar is there but the data is not", path=csv_path)
    data = _read_bytes(csv_path)
    ends_in_newline = not data or data.endswith(b"\n")
    first_line = data.split(b"\n", 1)[0].decode("utf-8", "replace")
    text = _utf8_text(data, csv_path, "CSV", next(csv.reader([first_line]), []))
    with io.StringIO(text, newline="") as file:
        reader = csv.reader(file, strict=True)
        try:
            header = next(reader, None)
            if header is None:
                raise RecordingError(f"{csv_path}, line 1: empty file; the header line is missing", path=csv_path,
                                     line=1)
            columns = _header_positions(csv_path, header, expected)
            texts = [[] for _ in header]
            lines = []
            for fields in reader:
                if len(fields) != len(header):
                    line = reader.line_num
                    last = len(fields) < len(header) and next(reader, None) is None
                    _raise_bad_width(csv_path, line, len(lines), fields, header, last)
                for store, field in zip(texts, fields):
                    store.append(field)
                lines.append(reader.line_num)
        except csv.Error as err:
            raise RecordingError(f"{csv_path}, line {reader.line_num}: broken CSV ({err})",
                                 path=csv_path, line=reader.line_num) from None
    if not ends_in_newline:
        problem = ("the last line does not end in a line break: the file was cut short while being written. "
                   "Write the recording again, or delete the partial line and set n_rows in the sidecar")
        row = len(lines) - 1
        raise _FilePlace(csv_path, lines).error(problem, row if row >= 0 else None, header[-1])
    if len(lines) != n_rows:
        where = f"line {lines[-1]} (data row {len(lines)})" if lines else "the header (line 1)"
        problem = ("the file ends early: the sidecar records {n} rows but the data stops after {where}"
                   if len(lines) < n_rows else
                   "the file has {m} data rows but the sidecar records {n}: the files do not belong together")
        raise RecordingError(f"{csv_path}: " + problem.format(n=n_rows, m=len(lines), where=where) +
                             "; write the recording again", path=csv_path, line=lines[-1] if lines else 1)
    return {name: texts[columns[name]] for name in expected}, lines


def _header_positions(csv_path, header, expected):
    positions = {}
    for position, name in enumerate(header):
        if name in positions:
            raise RecordingError(f"{csv_path}, line 1 (header), column {name!r}: appears twice",
                                 path=csv_path, line=1, column=name)
        positions[name] = position
    for name in expected:
        if name not in positions:
            raise RecordingError(f"{csv_path}, line 1 (header), column {name!r}: missing; the sidecar lists it. "
                                 f"Restore the column or write the recording again", path=csv_path, line=1, column=name)
    for name in header:
        if name not in expected:
            raise RecordingError(f"{csv_path}, line 1 (header), column {name!r}: not in the sidecar; "
                                 f"a recording's columns are those its sidecar lists", path=csv_path, line=1,
                                 column=name)
    return positions


def _raise_bad_width(csv_path, line, row, fields, header, last):
    if len(fields) > len(header):
        problem = f"{len(fields)} fields where the header has {len(header)}"
        column = None
    else:
        column = header[len(fields)]
        problem = f"{len(fields)} fields where the header has {len(header)}: no value from this column on"
        if last:
            problem += ("; this is the last line, so the file was cut short while being written. Write the "
                        "recording again, or delete the partial line and set n_rows in the sidecar")
    raise RecordingError(f"{csv_path}, line {line} (data row {row + 1})" + (f", column {column!r}" if column else "")
                         + f": {problem}", path=csv_path, line=line, column=column)


def _decode(texts, spec, place):
    """A column's values from its CSV text, in the dtype the sidecar records."""
    dtype, column = spec["dtype"], spec["name"]
    if dtype.startswith("float") or dtype.startswith(("int", "uint")) or dtype == "bool":
        parse = (_parse_float if dtype.startswith("float") else
                 _parse_bool if dtype == "bool" else int)
        try:
            values = [parse(text) for text in texts]
        except ValueError:
            row, text = next((i, t) for i, t in enumerate(texts) if not _parses(parse, t))
            problem = "missing value" if text == "" else f"{text!r} is not {_KIND[dtype.rstrip('0123456789')]}"
            if parse is _parse_float and text and _parses(float, text):
                problem = f"{text!r} overflows {dtype}: its magnitude is above {np.finfo(dtype).max:.4g}"
            raise place.error(f"{problem} in a {dtype} column", row, column) from None
        if dtype.startswith(("int", "uint")):
            limits = np.iinfo(dtype)
            too_big = next((i for i, v in enumerate(values) if not limits.min <= v <= limits.max), None)
            if too_big is not None:
                raise place.error(f"{texts[too_big]} does not fit {dtype} ({limits.min}..{limits.max})",
                                  too_big, column)
        wide = np.array(values, dtype=np.float64 if dtype.startswith("float") else dtype)
        with np.errstate(over="ignore"):
            narrow = wide.astype(dtype)
        if dtype.startswith("float") and dtype != "float64":
            overflow = np.flatnonzero(np.isinf(narrow) & np.isfinite(wide))
            if overflow.size:
                row = int(overflow[0])
                raise place.error(f"{texts[row]} overflows {dtype}: its magnitude is above "
                                  f"{np.finfo(dtype).max:.4g}", row, column)
        return narrow
    if dtype == "category":
        categories = spec.get("categories", [])
        values = [None if text == "" and "" not in categories else text for text in texts]
        unknown = next((i for i, v in enumerate(values) if v is not None and v not in categories), None)
        if unknown is not None:
            raise place.error(f"{values[unknown]!r} is not one of the column's categories "
                              f"{', '.join(map(repr, categories))}", unknown, column)
        return pd.Categorical(values, categories=categories, ordered=spec.get("ordered", False))
    try:
        pandas_dtype = pd.api.types.pandas_dtype(dtype)
    except TypeError:
        raise place.error(f"the sidecar records dtype {dtype!r}, which this version cannot read", column=column) from None
    return pd.array(texts, dtype=pandas_dtype) if pandas_dtype != object else np.array(texts, dtype=object)


_KIND = {"float": "a number", "int": "an integer", "uint": "an integer", "bool": "True or False"}
_INFINITY_WORDS = frozenset(("inf", "infinity"))


def _parse_float(text):
    """float(text), NaN for an empty field; refuses a finite number too large for a float64 (``1e400``)."""
    if not text:
        return math.nan
    value = float(text)
    if math.isinf(value) and text.strip().lstrip("+-").lower() not in _INFINITY_WORDS:
        raise ValueError(text)
    return value


def _parse_bool(text):
    if text not in ("True", "False"):
        raise ValueError(text)
    return text == "True"


def _parses(parse, text):
    try:
        parse(text)
    except ValueError:
        return False
    return True


def _frame(columns, index):
    # An explicit object dtype, or pandas would infer its own string dtype for text.
    return pd.DataFrame({name: pd.Series(values, index=index, copy=False,
                                         dtype=object if getattr(values, "dtype", None) == object else None)
                         for name, values in columns.items()}, index=index)


def _as_range_index(index):
    values = index.to_numpy()
    if len(values) == 0:
        return pd.RangeIndex(0, name=index.name)
    step = int(values[1] - values[0]) if len(values) > 1 else 1
    candidate = pd.RangeIndex(int(values[0]), int(values[0]) + step * len(values), step, name=index.name)
    return candidate if np.array_equal(candidate.to_numpy(), values) else index


# --- Parquet ------------------------------------------------------------------

#: The key of a Parquet recording's key-value metadata that holds its sidecar, as JSON.
PARQUET_METADATA_KEY = "glove_estimators.recording"


def _is_parquet(path) -> bool:
    return Path(path).suffix.lower() == ".parquet"


def _import_pyarrow():
    pyarrow = import_extra("pyarrow", extra="parquet", purpose="Parquet recordings")
    return pyarrow, import_extra("pyarrow.parquet", extra="parquet", purpose="Parquet recordings")


def _arrow_type(pa, dtype):
    """The Arrow type a column of this sidecar dtype is stored as (float16 as float32, which holds it exactly)."""
    if dtype in _COUNT_DTYPES or dtype == "bool":
        return pa.float32() if dtype == "float16" else pa.from_numpy_dtype(np.dtype(dtype))
    return pa.string()


def _write_parquet(path, sidecar_text, columns):
    pa, pq = _import_pyarrow()
    arrays = []
    for spec, series in columns:
        dtype = spec["dtype"]
        if dtype == "category":
            values = [value if isinstance(value, str) else None for value in series.astype(object).tolist()]
        elif dtype in _COUNT_DTYPES or dtype == "bool":
            values = series.to_numpy().astype(_arrow_type(pa, dtype).to_pandas_dtype(), copy=False)
        else:  # text: a missing value is the empty string, as in the CSV
            values = [value if isinstance(value, str) else "" for value in series.astype(object).tolist()]
        arrays.append(pa.array(values, type=_arrow_type(pa, dtype)))
    table = pa.Table.from_arrays(arrays, names=[spec["name"] for spec, _ in columns])
    table = table.replace_schema_metadata({PARQUET_METADATA_KEY: sidecar_text})
    partial = path.with_name(path.name + ".partial")
    pq.write_table(table, partial)
    os.replace(partial, path)


def _read_parquet(path):
    pa, pq = _import_pyarrow()
    if not path.is_file():
        raise RecordingError(f"{path}: no such file", path=path)
    try:
        table = pq.ParquetFile(path).read()
    except (pa.ArrowException, OSError, ValueError) as err:
        raise RecordingError(f"{path}: not a readable Parquet file ({err}); write the recording again",
                             path=path) from None
    stored = (table.schema.metadata or {}).get(PARQUET_METADATA_KEY.encode())
    if stored is None:
        raise RecordingError(f"{path}: a Parquet file without a recording's metadata (key {PARQUET_METADATA_KEY!r}); "
                             f"write it with write_recording, or read it with pandas.read_parquet", path=path)
    text = _utf8_text(stored, path, "metadata")
    try:
        sidecar = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as err:
        raise RecordingError(f"{path}: its recording metadata is not valid JSON ({err})", path=path) from None
    sidecar = _check_sidecar(sidecar, path, text)
    layout = _sidecar_layout(sidecar, path)
    specs = sidecar["columns"]
    names = table.column_names
    for name in names:
        if names.count(name) > 1:
            raise RecordingError(f"{path}, column {name!r}: appears twice", path=path, column=name)
        if not any(spec["name"] == name for spec in specs):
            raise RecordingError(f"{path}, column {name!r}: not in the recording's metadata; a recording's "
                                 f"columns are those its metadata lists", path=path, column=name)
    for spec in specs:
        if spec["name"] not in names:
            raise RecordingError(f"{path}, column {spec['name']!r}: missing; the recording's metadata lists it",
                                 path=path, column=spec["name"])
    if table.num_rows != sidecar["n_rows"]:
        raise RecordingError(f"{path}: the file has {table.num_rows} rows but its metadata records "
                             f"{sidecar['n_rows']}; write the recording again", path=path)
    place = _FilePlace(path, None)
    values = {spec["name"]: _from_arrow(pa, table.column(spec["name"]), spec, place) for spec in specs}
    return _assemble(values, sidecar, layout, place)


def _from_arrow(pa, column, spec, place):
    """One Parquet column in the dtype its metadata records; the same values as the CSV reader's."""
    dtype, name = spec["dtype"], spec["name"]
    text = dtype not in _COUNT_DTYPES and dtype != "bool"
    if not (column.type == _arrow_type(pa, dtype) or text and column.type in (pa.string(), pa.large_string())):
        raise place.error(f"stored as {column.type}, but the recording's metadata says {dtype}: the file was "
                          f"changed after it was written; write the recording again", column=name)
    missing = column.is_null().to_numpy(zero_copy_only=False)
    if not text and missing.any():
        raise place.error(f"missing value (null) in a {dtype} column", int(np.flatnonzero(missing)[0]), name)
    values = column.to_numpy(zero_copy_only=False) if column.num_chunks != 1 else column.chunk(0).to_numpy(
        zero_copy_only=False)
    if dtype == "float16":
        narrow = values.astype(np.float16)
        inexact = np.flatnonzero((narrow.astype(np.float32) != values) & ~np.isnan(values))
        if inexact.size:
            row = int(inexact[0])
            raise place.error(f"{values[row].item()!r} does not fit float16", row, name)
        return narrow
    if not text:
        return values
    if dtype == "category":
        categories = spec["categories"]
        unknown = np.flatnonzero([value is not None and value not in categories for value in values])
        if unknown.size:
            row = int(unknown[0])
            raise place.error(f"{values[row]!r} is not one of the column's categories "
                              f"{', '.join(map(repr, categories))}", row, name)
        return pd.Categorical(values, categories=categories, ordered=spec.get("ordered", False))
    values[missing] = ""
    return values if dtype == "object" else pd.array(values, dtype=pd.api.types.pandas_dtype(dtype))
