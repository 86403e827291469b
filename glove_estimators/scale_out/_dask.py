"""Batch calibration through ``dask.dataframe.map_partitions`` with a fitted pipeline."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .._extras import import_extra


def _calibrate_partition(partition: pd.DataFrame, pipeline, columns) -> pd.DataFrame:
    out = pipeline.transform(partition[columns])
    if not isinstance(out, pd.DataFrame):
        out = pd.DataFrame(out, columns=columns, index=partition.index)
    return out


def calibrate_dask_dataframe(pipeline, frame):
    """Calibrate a ``dask.dataframe.DataFrame`` of raw counts, partition by partition.

    The fitted pipeline is shipped to the workers once (as a task argument);
    each partition is transformed independently, so the work spreads over
    whatever cluster the active Dask client reaches.

    Parameters
    ----------
    pipeline : fitted calibrator or Pipeline
    frame : dask.dataframe.DataFrame
        Columns named like the ones the pipeline was fitted on; extra
        columns are dropped.

    Returns
    -------
    dask.dataframe.DataFrame
        Lazy; call ``.compute()`` or write it with ``.to_parquet``/``.to_csv``.
        float64 angles in degrees, same index.

    Examples
    --------
    >>> import dask.dataframe as dd
    >>> from glove_estimators import comparison_pipelines, simulate_session
    >>> from glove_estimators.scale_out import calibrate_dask_dataframe
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> pipe = comparison_pipelines(lut_resolution=16)["linear"].fit(X, y)
    >>> lazy = calibrate_dask_dataframe(pipe, dd.from_pandas(X, npartitions=4))
    >>> bool((lazy.compute() == pipe.transform(X)).all().all())
    True
    """
    import_extra("dask.dataframe", extra="dask", purpose="batch calibration on Dask")
    columns = [str(c) for c in getattr(pipeline, "feature_names_in_", frame.columns)]
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"the dask frame lacks the column(s) {', '.join(missing)} the pipeline was fitted on")
    meta = pd.DataFrame({c: pd.Series(dtype=np.float64) for c in columns})
    meta.index = frame._meta.index
    return frame.map_partitions(_calibrate_partition, pipeline, columns, meta=meta)
