"""Shared by the benchmark scripts: repeated timing with medians, machine facts, fitted fixtures.

Machines here are shared and noisy, so every figure is a ratio against a
baseline timed in the same run, and every time is the median of repeats.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from functools import lru_cache

import numpy as np
import pandas as pd


def median_time(function, repeats=7, warmup=1) -> float:
    """Median wall time of ``function()`` in seconds over ``repeats`` runs, after ``warmup`` unmeasured runs."""
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def machine() -> dict:
    """What the numbers were measured on."""
    import scipy
    import sklearn

    try:
        from threadpoolctl import threadpool_info

        blas = ", ".join(sorted({f"{i['internal_api']} {i.get('version', '')}".strip() for i in threadpool_info()}))
    except ImportError:  # pragma: no cover
        blas = "unknown"
    return {
        "python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count(),
        "processor": platform.processor() or "unknown", "numpy": np.__version__, "scipy": scipy.__version__,
        "pandas": pd.__version__, "scikit-learn": sklearn.__version__, "blas": blas,
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", "unset"),
    }


@lru_cache(maxsize=None)
def session(n_repetitions=5, seed=0):
    from glove_estimators import simulate_session

    return simulate_session(seed=seed, n_repetitions=n_repetitions)


@lru_cache(maxsize=None)
def fitted_pipelines(lut_resolution=64):
    from glove_estimators import comparison_pipelines

    X, y = session()
    train = ~y["motion"].str.startswith("wedge").to_numpy()
    return {name: pipe.fit(X[train], y[train]) for name, pipe in comparison_pipelines(lut_resolution).items()}


def tiled(frame: pd.DataFrame, n_rows: int) -> pd.DataFrame:
    """``frame``'s rows repeated to ``n_rows`` rows (a realistic distribution of readings at any size)."""
    values = np.tile(frame.to_numpy(), (n_rows // len(frame) + 1, 1))[:n_rows]
    return pd.DataFrame(values, columns=frame.columns)


def markdown_table(rows: list[dict], columns: list[str]) -> str:
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        lines.append("| " + " | ".join(_fmt(row.get(c, "")) for c in columns) + " |")
    return "\n".join(lines)


def _fmt(value):
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:,.0f}"
    return str(value)
