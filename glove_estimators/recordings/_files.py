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
"""

from __future__ import annotations

import copy
import csv
import json
import math
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from ..hand._layouts import FINGERS, LAYOUTS, PAIRS, get_layout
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
    header being line 1; None when no line is to blame) and ``column``.
    """

    def __init__(self, message, *, path=None, line=None, column=None):
        super().__init__(message)
        self.path = path
        self.line = line
        self.column = column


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
        raise RecordingError(f"{path}: a recording is a .csv file with a .json sidecar; "
                             f"name it {path.name}.csv", path=path)
    return path.with_suffix(".csv"), path.with_suffix(".json")


def write_recording(path, X, y=None, metadata=None) -> Path:
    """Write a recording as a CSV with a JSON sidecar beside it.

    Reading it back with :func:`read_recording` gives the same values, bit for
    bit, with the same dtypes.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV (``<name>.csv``) or the sidecar (``<name>.json``); both are
        written. Existing files are replaced.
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
        the layout whose sensors are exactly X's columns is taken.
        ``handedness`` defaults to the layout's, and ``sample_rate_hz`` to the
        median rate of a float time index. Everything must be JSON: strings,
        numbers, booleans, None, lists and dicts (tuples come back as lists).

    Returns
    -------
    pathlib.Path
        The CSV written.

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
    csv_path, sidecar_path = recording_paths(path)
    place = _FramePlace(csv_path)
    given_attrs = dict(getattr(X, "attrs", {}))
    X, layout_name = _checked_counts(X, metadata, place)
    recorded = _recording_metadata(X, given_attrs, layout_name, metadata, place)
    index_spec, index_text = _index_column(X.index, place)
    specs, texts = [index_spec], [index_text]
    for sensor in X.columns:
        spec = {"name": sensor, "part": "X", **_dtype_spec(X[sensor], place, sensor)}
        specs.append(spec)
        texts.append(_encode(X[sensor], spec))
    if y is not None:
        for spec, column in _label_columns(y, X, layout_name, place):
            specs.append(spec)
            texts.append(_encode(column, spec))
    _check_distinct_names(specs, place)

    sidecar = {
        "format": FORMAT_NAME,
        "schema_version": SCHEMA_VERSION,
        "data_file": csv_path.name,
        "n_rows": len(X),
        "metadata": recorded,
    }
    # One line per column keeps a sidecar of dozens of columns readable.
    sidecar_text = (json.dumps(sidecar, indent=2, allow_nan=False)[:-2] + ',\n  "columns": [\n'
                    + ",\n".join("    " + json.dumps(spec) for spec in specs) + "\n  ]\n}\n")
    lines = [",".join(_quoted(spec["name"]) for spec in specs)]
    lines += [",".join(fields) for fields in zip(*texts)]
    _replace_file(csv_path, "\n".join(lines) + "\n")
    _replace_file(sidecar_path, sidecar_text)
    return csv_path


def read_recording(path) -> Recording:
    """Read a recording written by :func:`write_recording`.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV or its sidecar.

    Returns
    -------
    Recording
        ``(X, y, metadata)``, with the dtypes written; ``X.attrs`` holds the
        metadata.

    Raises
    ------
    RecordingError
        When the sidecar is missing or unreadable, a column is missing (from
        the header, against the sidecar, or from the sidecar, against the
        layout), a value does not parse, a sensor column holds NaN, the
        timestamps are unsorted or duplicated, a label is unknown, a line has
        too few fields or the file ends early. The message names the file, the
        CSV line (the header is line 1) with its data row, and the column.

    See Also
    --------
    write_recording : the format, and the Examples.
    """
    csv_path, sidecar_path = recording_paths(path)
    sidecar = _read_sidecar(csv_path, sidecar_path)
    specs = sidecar["columns"]
    metadata = sidecar["metadata"]
    try:
        layout = get_layout(metadata.get("layout"))
    except ValueError as err:
        raise RecordingError(f"{sidecar_path}: metadata 'layout': {err}", path=sidecar_path) from None
    sensor_specs = [spec for spec in specs if spec["part"] == "X"]
    _check_sidecar_sensors(sensor_specs, layout, sidecar_path)

    texts, lines = _read_csv_fields(csv_path, [spec["name"] for spec in specs], sidecar["n_rows"])
    place = _FilePlace(csv_path, lines)
    values = {spec["name"]: _decode(texts.pop(spec["name"]), spec, place) for spec in specs}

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
            line = self.lines[row]
            where += f", line {line} (data row {row + 1})"
        if column is not None:
            where += f", column {column!r}"
        return RecordingError(f"{where}: {problem}", path=self.path, line=line, column=column)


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
    return spec, _encode(series, spec)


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
    if dtype == object or isinstance(dtype, pd.StringDtype):
        not_text = np.flatnonzero([not isinstance(v, str) and not _is_missing(v) for v in series])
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
    try:
        sidecar = json.loads(sidecar_path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise RecordingError(f"{sidecar_path}, line {err.lineno}: not valid JSON ({err.msg})",
                             path=sidecar_path, line=err.lineno) from None
    if not isinstance(sidecar, dict) or sidecar.get("format") != FORMAT_NAME:
        raise RecordingError(f"{sidecar_path}: not a recording sidecar (its 'format' should be {FORMAT_NAME!r})",
                             path=sidecar_path)
    version = sidecar.get("schema_version")
    if version != SCHEMA_VERSION:
        raise RecordingError(f"{sidecar_path}: schema_version {version!r}; this glove_estimators reads version "
                             f"{SCHEMA_VERSION}, upgrade it to read newer files", path=sidecar_path)
    columns = sidecar.get("columns")
    well_formed = (isinstance(sidecar.get("n_rows"), int) and isinstance(sidecar.get("metadata"), dict)
                   and isinstance(columns, list) and columns
                   and all(isinstance(c, dict) and {"name", "part", "dtype"} <= c.keys() for c in columns)
                   and columns[0]["part"] == "index"
                   and all(c["part"] in ("X", "y") for c in columns[1:])
                   and len({c["name"] for c in columns}) == len(columns))
    if not well_formed:
        raise RecordingError(f"{sidecar_path}: damaged sidecar: it needs n_rows, metadata and columns, the index "
                             f"column first, each with a distinct name, a part and a dtype; write the recording again",
                             path=sidecar_path)
    return sidecar


def _check_sidecar_sensors(sensor_specs, layout, sidecar_path):
    listed = [spec["name"] for spec in sensor_specs]
    for sensor in layout.names:
        if sensor not in listed:
            raise RecordingError(f"{sidecar_path}: the sensor column {sensor!r} of layout {layout.name!r} is not "
                                 f"in the recording", path=sidecar_path, column=sensor)
    for name in listed:
        if name not in layout:
            raise RecordingError(f"{sidecar_path}: column {name!r} is listed as a sensor but layout "
                                 f"{layout.name!r} has no such sensor", path=sidecar_path, column=name)


def _read_csv_fields(csv_path, expected, n_rows):
    """The CSV's text, column by column, and each data row's line number; checks its shape."""
    if not csv_path.is_file():
        raise RecordingError(f"{csv_path}: no such file; its sidecar is there but the data is not", path=csv_path)
    with open(csv_path, "rb") as raw:
        size = raw.seek(0, os.SEEK_END)
        if size:
            raw.seek(-1, os.SEEK_END)
        ends_in_newline = size == 0 or raw.read(1) == b"\n"
    with open(csv_path, encoding="utf-8", newline="") as file:
        reader = csv.reader(file, strict=True)
        try:
            header = next(reader, None)
            if header is None:
                raise RecordingError(f"{csv_path}: empty file; the header line is missing", path=csv_path, line=1)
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
        where = f"line {lines[-1]} (data row {len(lines)})" if lines else "the header"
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
            raise place.error(f"{problem} in a {dtype} column", row, column) from None
        if dtype.startswith(("int", "uint")):
            limits = np.iinfo(dtype)
            too_big = next((i for i, v in enumerate(values) if not limits.min <= v <= limits.max), None)
            if too_big is not None:
                raise place.error(f"{texts[too_big]} does not fit {dtype} ({limits.min}..{limits.max})",
                                  too_big, column)
        return np.array(values, dtype=np.float64 if dtype.startswith("float") else dtype).astype(dtype)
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


def _parse_float(text):
    return float(text) if text else math.nan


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
