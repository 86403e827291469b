"""Benchmarks 1-4 and 6 of the performance issue: look-up, pipeline transform, latency, fit, scaling.

Run through ``benchmarks/run`` (which also writes BENCHMARKS.md), or alone:
``python benchmarks/bench_core.py``. Every figure is a ratio against a
baseline timed in the same run.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from _harness import fitted_pipelines, median_time, session, tiled
from scipy.interpolate import LinearNDInterpolator, RegularGridInterpolator
from scipy.spatial import Delaunay


def lookup_inputs(n, lut_resolution=64):
    """The fitted surface of one abduction sensor and n realistic readings of its three sensors."""
    pipe = fitted_pipelines(lut_resolution)["isosurface"]
    iso = pipe.steps[0][1]
    X, _ = session()
    sensor = "ring_middle_abduction"
    k = iso.sensors_.index(sensor)
    left, right = (X.columns[j] for j in iso.neighbour_columns_[k])
    frame = tiled(X[[left, right, sensor]], n)
    return iso, k, sensor, *(np.ascontiguousarray(frame[c].to_numpy()) for c in (left, right, sensor))


def bench_lookup(n=1_000_000, lut_resolution=64, with_peers=True):
    """Figure 1: S0 look-up throughput against scipy's interpolators and the memory-bandwidth bound."""
    from glove_estimators.maths import lut_grid, lut_lookup

    iso, k, sensor, s_left, s_right, s_abd = lookup_inputs(n, lut_resolution)
    lut, domain, coefficients = iso.luts_[k], iso.domains_[k], iso.lut_coefficients_[k]
    ours = median_time(lambda: lut_lookup(lut, domain, s_left, s_right, coefficients=coefficients))
    out = np.empty(n)

    def bandwidth():  # reads the same three input columns, writes one output column
        np.add(s_left, s_right, out=out)
        np.add(out, s_abd, out=out)

    rows = {"n": n, "lut": lut_resolution, "ours_s": ours, "ours_per_s": n / ours,
            "bandwidth_s": median_time(bandwidth)}
    rows["fraction_of_bandwidth"] = rows["bandwidth_s"] / ours
    if with_peers:
        points = iso.surfaces_[sensor]["surface_points"]
        triangulated = LinearNDInterpolator(Delaunay(points[:, :2]), points[:, 2])
        rows["linearnd_s"] = median_time(lambda: triangulated(s_left, s_right), repeats=3)
        grid = RegularGridInterpolator(lut_grid(domain, lut.shape), lut, bounds_error=False, fill_value=None)
        clamped = (np.clip(s_left, domain[0], domain[1]), np.clip(s_right, domain[2], domain[3]))
        rows["regulargrid_s"] = median_time(lambda: grid(np.column_stack(clamped)), repeats=5)
        rows["vs_linearnd"] = rows["linearnd_s"] / ours
        rows["vs_regulargrid"] = rows["regulargrid_s"] / ours
    return rows


def bench_transform(n=1_000_000):
    """Figure 2: whole-pipeline transform, DataFrame in and out, against a deep copy of the same frame."""
    X, _ = session()
    big = tiled(X, n)
    copy = median_time(lambda: big.copy(deep=True))
    row = {"n": n, "deep_copy_s": copy}
    for name, pipe in fitted_pipelines().items():
        seconds = median_time(lambda pipe=pipe: pipe.transform(big), repeats=5)
        row[f"{name}_s"] = seconds
        row[f"{name}_frames_per_s"] = n / seconds
        row[f"{name}_vs_copy"] = seconds / copy
    row["isosurface_speed_vs_linear"] = row["linear_s"] / row["isosurface_s"]
    return row


def bench_latency():
    """Figure 3: one frame through Pipeline.transform against the library's low-latency path."""
    from glove_estimators.io import LiveCalibrator

    X, _ = session()
    row_frame = X.iloc[[1234]]
    counts = row_frame.to_numpy()[0]
    rows = []
    for name, pipe in fitted_pipelines().items():
        live = LiveCalibrator(pipe)
        pipeline_s = median_time(lambda pipe=pipe: pipe.transform(row_frame), repeats=300)
        live_s = median_time(lambda live=live: live.transform_frame(counts), repeats=3000)
        rows.append({"method": name, "pipeline_us": pipeline_s * 1e6, "live_us": live_s * 1e6,
                     "speedup": pipeline_s / live_s})
    return rows


def bench_fit(n_repetitions=5, grid=(8, 16, 32, 64, 128, 256), n_jobs=2):
    """Figure 4: fit time of a full session per calibrator, and a grid search, against the session's length."""
    from sklearn.model_selection import GridSearchCV

    from glove_estimators import comparison_pipelines
    from glove_estimators.evaluation import RepetitionSplit, get_scorer

    X, y = session(n_repetitions)
    duration = len(X) / X.attrs["sample_rate_hz"]
    train = ~y["motion"].str.startswith("wedge").to_numpy()
    rows = []
    for name, pipe in comparison_pipelines().items():
        seconds = median_time(lambda pipe=pipe: pipe.fit(X[train], y[train]), repeats=3, warmup=0)
        rows.append({"what": f"fit {name}", "seconds": seconds, "session_s": duration,
                     "fraction_of_session": seconds / duration})
    search = GridSearchCV(comparison_pipelines()["isosurface"],
                          {"isosurfaceabductioncalibrator__lut_resolution": list(grid)},
                          cv=RepetitionSplit(5), scoring=get_scorer("neg_zero_abduction_rmse"), n_jobs=n_jobs)
    seconds = median_time(lambda: search.fit(X, y), repeats=1, warmup=0)
    rows.append({"what": f"GridSearchCV {len(grid)} LUT x 5 folds, n_jobs={n_jobs}", "seconds": seconds,
                 "session_s": duration, "fraction_of_session": seconds / duration,
                 "best": search.best_params_["isosurfaceabductioncalibrator__lut_resolution"]})
    return rows


def bench_scaling(sizes=(10**3, 10**4, 10**5, 10**6, 10**7), resolutions=(8, 16, 32, 64, 128, 256),
                  repetitions=(1, 2, 4, 8)):
    """Figure 6: how look-up, transform and fit grow with N, LUT resolution and session length."""
    from glove_estimators import comparison_pipelines, simulate_session

    rows = []
    for n in sizes:
        lookup = bench_lookup(n, 64, with_peers=False)
        rows.append({"series": "lookup", "x": n, "seconds": lookup["ours_s"]})
        X, _ = session()
        big = tiled(X, n)
        pipe = fitted_pipelines()["isosurface"]
        rows.append({"series": "isosurface transform", "x": n,
                     "seconds": median_time(lambda big=big: pipe.transform(big), repeats=3)})
        del big
    for resolution in resolutions:
        rows.append({"series": "lookup vs LUT resolution (N=1e6)", "x": resolution,
                     "seconds": bench_lookup(10**6, resolution, with_peers=False)["ours_s"]})
    for reps in repetitions:
        X, y = simulate_session(seed=0, n_repetitions=reps)
        train = ~y["motion"].str.startswith("wedge").to_numpy()
        pipe = comparison_pipelines()["isosurface"]
        rows.append({"series": "isosurface fit vs session frames", "x": len(X),
                     "seconds": median_time(lambda: pipe.fit(X[train], y[train]), repeats=3, warmup=0)})
    return pd.DataFrame(rows)


def log_log_slope(frame: pd.DataFrame, series: str, min_x=None) -> float:
    """Slope of log(time) against log(x): 1 means linear."""
    part = frame[frame["series"] == series]
    if min_x is not None:
        part = part[part["x"] >= min_x]
    return float(np.polyfit(np.log(part["x"]), np.log(part["seconds"]), 1)[0])


if __name__ == "__main__":
    print(bench_lookup())
    print(bench_transform())
    print(bench_latency())
