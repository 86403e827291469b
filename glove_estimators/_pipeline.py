"""The steps of a pipeline, or the estimator itself: the one answer every caller uses."""

from __future__ import annotations


def pipeline_steps(estimator) -> list:
    """The estimators that ``estimator.transform`` runs, in order.

    A Pipeline gives its steps, nested pipelines flattened, without the
    ``"passthrough"`` and ``None`` steps (which run nothing); any other
    estimator gives itself.

    Parameters
    ----------
    estimator : estimator or Pipeline

    Returns
    -------
    list of estimators

    Examples
    --------
    >>> from sklearn.pipeline import Pipeline
    >>> from sklearn.preprocessing import StandardScaler
    >>> scaler = StandardScaler()
    >>> pipeline_steps(Pipeline([("skip", "passthrough"), ("scale", scaler)])) == [scaler]
    True
    >>> pipeline_steps(scaler) == [scaler]
    True
    """
    steps = getattr(estimator, "steps", None)
    if steps is None:
        return [estimator]
    return [inner for _, step in steps if not _runs_nothing(step) for inner in pipeline_steps(step)]


def _runs_nothing(step) -> bool:
    return step is None or (isinstance(step, str) and step == "passthrough")
