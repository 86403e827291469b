"""Deployment files: a fitted calibration saved in the skops format, which loads without running code.

A pickle (or joblib) file runs whatever code it names while it loads, so a
calibration file from a colleague or a download can do anything to the
machine that opens it. A skops file holds data and the names of the types to
rebuild; :func:`load` rebuilds only the types on a reviewed list
(:data:`TRUSTED_TYPES` plus the scikit-learn and numpy types skops trusts
itself) and refuses a file that names any other, before building anything.
"""

from __future__ import annotations

import datetime as _dt
import json
import warnings
import zipfile
from pathlib import Path

import sklearn

from ._version import __version__

#: Our own types a deployment file may hold. Each is a calibrator whose
#: fitted state is plain arrays, dicts and scalars, which skops stores without running code.
TRUSTED_TYPES = (
    "glove_estimators.calibrators._linear.LinearFlexCalibrator",
    "glove_estimators.calibrators._linear.LinearAbductionCalibrator",
    "glove_estimators.calibrators._linear.RegressionCalibrator",
    "glove_estimators.calibrators._isosurface.IsosurfaceAbductionCalibrator",
)
FILE_FORMAT = "glove_estimators calibration"
FORMAT_VERSION = 1


class CalibrationFileError(ValueError):
    """A calibration file is corrupt, truncated, of another format, or holds an untrusted type."""


def save(pipeline, path, metadata=None) -> Path:
    """Save a fitted calibration to a skops file.

    Parameters
    ----------
    pipeline : estimator
        A fitted calibrator or pipeline of calibrators.
    path : str or path-like
        Where to write; ``.skops`` is the usual suffix.
    metadata : dict, optional
        JSON-serialisable facts to keep with it (glove model, user, CV
        score, ...). The library and scikit-learn versions, the layout and
        the save time are always recorded.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from glove_estimators import LinearFlexCalibrator, load, save, simulate_session
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> calib = LinearFlexCalibrator().fit(X, y)
    >>> path = save(calib, pathlib.Path(tempfile.mkdtemp()) / "user.skops", metadata={"user": "ada"})
    >>> loaded, info = load(path, return_metadata=True)
    >>> info["user"], info["layout"]
    ('ada', 'cyberglove_22')
    >>> bool((loaded.transform(X) == calib.transform(X)).all())
    True
    """
    import skops.io as sio

    from sklearn.utils.validation import check_is_fitted

    check_is_fitted(pipeline)
    info = {"library_version": __version__, "sklearn_version": sklearn.__version__,
            "layout": _layout_of(pipeline), "saved_at": _dt.datetime.now(_dt.timezone.utc).isoformat()}
    info.update(metadata or {})
    try:
        json.dumps(info)
    except TypeError as error:
        raise TypeError(f"metadata must be JSON-serialisable: {error}") from None
    path = Path(path)
    payload = {"format": FILE_FORMAT, "format_version": FORMAT_VERSION, "metadata": json.dumps(info),
               "estimator": pipeline}
    tmp = path.with_name(path.name + ".part")
    sio.dump(payload, tmp)
    tmp.replace(path)  # a crash mid-write never leaves a half file under the real name
    return path


def load(path, return_metadata=False):
    """Load a calibration saved by :func:`save`, refusing any type not on the trusted list.

    Parameters
    ----------
    path : str or path-like
    return_metadata : bool, default=False
        Also return the metadata dict.

    Returns
    -------
    estimator, or (estimator, dict)

    Raises
    ------
    CalibrationFileError
        When the file is missing, corrupt or truncated, is not a calibration
        file, or names an untrusted type (the message names it).

    Warns
    -----
    UserWarning
        When the file was written by another version of glove_estimators or
        scikit-learn.
    """
    import skops.io as sio

    path = Path(path)
    if not path.is_file():
        raise CalibrationFileError(f"{path}: no such calibration file")
    try:
        untrusted = sio.get_untrusted_types(file=path)
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError, OSError, EOFError) as error:
        raise CalibrationFileError(f"{path}: not a readable calibration file (corrupt or truncated?): "
                                   f"{error}; save it again with glove_estimators.save") from None
    refused = sorted(set(untrusted) - set(TRUSTED_TYPES))
    if refused:
        raise CalibrationFileError(
            f"{path}: refusing to load untrusted type(s) {', '.join(refused)}; a calibration file holds only "
            f"glove_estimators calibrators and scikit-learn pipelines. If you trust the file's author, load it "
            f"with skops.io.load(path, trusted=[...]) yourself")
    try:
        payload = sio.load(path, trusted=list(TRUSTED_TYPES))
    except Exception as error:  # skops raises many kinds on damaged content
        raise CalibrationFileError(f"{path}: the calibration file is damaged: {type(error).__name__}: {error}") from None
    if not isinstance(payload, dict) or payload.get("format") != FILE_FORMAT:
        raise CalibrationFileError(f"{path}: a skops file, but not a glove_estimators calibration; "
                                   f"write calibrations with glove_estimators.save")
    info = json.loads(payload["metadata"])
    _warn_on_version_change(path, info)
    return (payload["estimator"], info) if return_metadata else payload["estimator"]


def _warn_on_version_change(path, info):
    for key, current in (("library_version", __version__), ("sklearn_version", sklearn.__version__)):
        if info.get(key) != current:
            warnings.warn(f"{path} was written with {key.split('_')[0]} {info.get(key)}, this is {current}; "
                          f"check its transforms before relying on them, or fit it again", UserWarning, stacklevel=3)


def _layout_of(estimator):
    steps = [s for _, s in getattr(estimator, "steps", [])] or [estimator]
    layouts = {getattr(step, "layout_", None) for step in steps} - {None}
    return layouts.pop() if len(layouts) == 1 else None
