"""Scale-out on Dask: batch calibration of large recording sets with ``dask.dataframe``.

Grid searches and :func:`~glove_estimators.evaluation.compare` need nothing
from here: they run through joblib, so ``joblib.parallel_config(backend="dask")``
with a ``dask.distributed.Client`` already spreads their fits over a cluster.
"""

from ._dask import calibrate_dask_dataframe

__all__ = ["calibrate_dask_dataframe"]
