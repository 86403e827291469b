"""Run every benchmark of the performance issue and write BENCHMARKS.md, benchmarks/scaling.png and results.json.

``benchmarks/run`` is the documented command (it prepares the virtual
environment); ``python benchmarks/run_all.py --quick --output /tmp/B.md``
checks the script itself in a minute, with small sizes that say nothing.
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
import time
import traceback
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_core  # noqa: E402
import bench_cyberglove3_parser  # noqa: E402
import bench_parser  # noqa: E402
import bench_recordings  # noqa: E402
from _harness import machine, markdown_table, median_time  # noqa: E402

FULL = {"recording_repetitions": 5, "lookup_n": 10**6, "transform_n": 10**6, "parser_n": 10**6, "memory_n": 10**7,
        "sizes": (10**3, 10**4, 10**5, 10**6, 10**7), "resolutions": (8, 16, 32, 64, 128, 256),
        "repetitions": (1, 2, 4, 8), "grid": (8, 16, 32, 64, 128, 256), "end_to_end_s": 4.0}
QUICK = {"recording_repetitions": 1, "lookup_n": 10**5, "transform_n": 10**5, "parser_n": 10**5, "memory_n": 2 * 10**5,
         "sizes": (10**3, 10**4, 10**5), "resolutions": (8, 64), "repetitions": (1, 2), "grid": (8, 16),
         "end_to_end_s": 1.0}

#: Figure 1's configurations: (readings' order, (n_arc_samples, n_parabola_samples)). The first is the one
#: the issue names (the library's fitted surface, readings as a glove delivers them); the others are beside it.
LOOKUP_CONFIGS = [("time-ordered", (16, 9)), ("shuffled", (16, 9)), ("uniform", (16, 9)),
                  ("time-ordered", (48, 25)), ("shuffled", (48, 25)), ("uniform", (48, 25))]


def status(met: bool) -> str:
    return "met" if met else "**not met**"


def run(sizes: dict, log) -> dict:
    results = {"machine": machine(), "started": datetime.datetime.now().isoformat(timespec="seconds")}
    log(f"machine: {results['machine']}")

    log("figure 1: look-up")
    results["lookup"] = [bench_core.bench_lookup(sizes["lookup_n"], 64, order, surface,
                                                 repeats=7 if (order, surface) == LOOKUP_CONFIGS[0] else 5)
                         for order, surface in LOOKUP_CONFIGS]
    results["backend_cold_start"] = cold_start()

    log("figure 2: pipeline transform")
    results["transform"] = bench_core.bench_transform(sizes["transform_n"])

    log("figure 3: single-frame latency")
    results["latency"] = bench_core.bench_latency()

    log("figure 4: fit and grid search")
    results["fit"] = bench_core.bench_fit(grid=sizes["grid"])

    log("the two-surface gain (issue 11)")
    results["wedge"] = bench_core.bench_wedge(sizes["transform_n"])

    log("figure 5: parser")
    results["parser"] = parser_headline(sizes["parser_n"])
    results["parser_cases"] = bench_parser.bench(sizes["parser_n"])

    log("CyberGlove III parser (issue 13)")
    results["cyberglove3_parser"] = bench_cyberglove3_parser.headline(sizes["parser_n"])

    log("memory: chunked transform")
    results["memory"] = bench_core.bench_chunked_memory(sizes["memory_n"])

    log("recordings: read and write, CSV and Parquet")
    results["recordings"] = recordings(sizes)

    log("figure 6: scaling")
    scaling = bench_core.bench_scaling(sizes["sizes"], sizes["resolutions"], sizes["repetitions"])
    scaling = pd.concat([scaling, pd.DataFrame(parser_scaling(sizes["sizes"]))], ignore_index=True)
    results["scaling"] = scaling.to_dict(orient="records")

    log("end-to-end latency over a pty (informational)")
    results["end_to_end"] = end_to_end(sizes["end_to_end_s"])
    results["finished"] = datetime.datetime.now().isoformat(timespec="seconds")
    return results


def recordings(sizes):
    measured = bench_recordings.bench(sizes["recording_repetitions"])
    return {**measured, "measured": datetime.datetime.now().isoformat(timespec="seconds")}


def parser_headline(n):
    """Figure 5 on the simulated session's counts, as the glove streams them (24-byte records)."""
    from glove_estimators.io import parse_cyberglove_stream

    data, counts = bench_parser.captured_session_log(n)
    frames, _ = parse_cyberglove_stream(data, 22)
    if not np.array_equal(frames, counts):
        raise AssertionError("the parser did not return the frames that were sent")
    seconds = median_time(lambda: parse_cyberglove_stream(data, 22), repeats=7)
    wire = bench_parser.CYBERGLOVE_BAUDRATE / 10 / bench_parser.record_length(22)
    return {"n": n, "bytes": len(data), "seconds": seconds, "frames_per_s": n / seconds, "wire_frames_per_s": wire,
            "vs_wire": n / seconds / wire}


def parser_scaling(sizes):
    from glove_estimators.io import parse_cyberglove_stream

    rows = []
    for n in sizes:
        data, _ = bench_parser.captured_session_log(n)
        rows.append({"series": "parser (bytes to frames)", "x": n, "seconds": median_time(
            lambda data=data: parse_cyberglove_stream(data, 22), repeats=7 if n < 10**7 else 3)})
    return rows


def cold_start():
    """What the first long look-up of a new process costs on each backend (import, and numba's cache load)."""
    code = ("import time, numpy as np; t0 = time.perf_counter(); from glove_estimators.maths import lut_lookup, "
            "set_lookup_backend; set_lookup_backend('{backend}'); t1 = time.perf_counter(); "
            "lut_lookup(np.ones((64, 64)), [0, 1, 0, 1], np.random.rand(100000), np.random.rand(100000)); "
            "print(time.perf_counter() - t1)")
    out = {}
    for backend in bench_core.backends():
        seconds = []
        for _ in range(3):
            done = subprocess.run([sys.executable, "-c", code.format(backend=backend)], capture_output=True,
                                  text=True, check=True)
            seconds.append(float(done.stdout.strip()))
        out[backend] = float(np.median(seconds))
    return out


def end_to_end(seconds):
    try:
        import bench_latency

        from _harness import fitted_pipelines

        pipelines = {name: fitted_pipelines()[name] for name in ("linear", "isosurface")}
        return bench_latency.measure(pipelines, seconds)
    except Exception:  # informational only: say why it is missing rather than lose the run
        return {"error": traceback.format_exc(limit=3)}


# ---------------------------------------------------------------------------------------------- report


def slopes(scaling: pd.DataFrame) -> list[dict]:
    rows = []
    for series in scaling["series"].unique():
        part = scaling[scaling["series"] == series]
        by_resolution = "resolution" in series
        large = part[part["x"] >= 10**5] if not by_resolution and part["x"].max() >= 10**6 else part
        slope_all = bench_core.log_log_slope(scaling, series)
        slope_large = bench_core.log_log_slope(large, series)
        if by_resolution:
            spread = part["seconds"].max() / part["seconds"].min()
            verdict = ("nearly independent of the resolution" if abs(slope_large) < 0.15 else
                       "grows with the resolution") + f" (slowest / fastest = {spread:.2f})"
        else:
            verdict = "linear in N" if 0.85 <= slope_large <= 1.15 else (
                "sub-linear (fixed costs still dominate)" if slope_large < 0.85 else "super-linear")
        rows.append({"series": series, "x range": f"{part['x'].min():,.0f} - {part['x'].max():,.0f}",
                     "slope (all points)": slope_all,
                     "slope (fitted range)": slope_large,
                     "fitted range": "all" if len(large) == len(part) else f"x >= {large['x'].min():,.0f}",
                     "verdict": verdict})
    return rows


def plot(scaling: pd.DataFrame, path: Path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(11, 4.5), dpi=110)
    FigureCanvasAgg(figure)
    by_n, by_resolution = figure.subplots(1, 2, gridspec_kw={"width_ratios": [2, 1]})
    for series in scaling["series"].unique():
        part = scaling[scaling["series"] == series].sort_values("x")
        axis = by_resolution if "resolution" in series else by_n
        axis.plot(part["x"], part["seconds"], "o-", label=series)
    n = scaling[~scaling["series"].str.contains("resolution")]
    x = np.array([n["x"].min(), n["x"].max()], dtype=float)
    y0 = n[n["x"] == n["x"].max()]["seconds"].median()
    by_n.plot(x, y0 * x / x[1], "k--", lw=0.8, label="slope 1 (linear)")
    by_n.set_xscale("log")
    by_n.set_yscale("log")
    by_n.set_xlabel("frames N (fit: training frames of the session)")
    by_n.set_ylabel("seconds (median)")
    by_n.set_title("time against N")
    by_n.legend(fontsize=7)
    by_n.grid(True, which="both", lw=0.3)
    by_resolution.set_xscale("log", base=2)
    by_resolution.set_yscale("linear")
    by_resolution.set_ylim(0, None)
    by_resolution.set_xlabel("LUT nodes per axis")
    by_resolution.set_title("look-up of 1e6 readings against LUT size")
    by_resolution.grid(True, which="both", lw=0.3)
    by_resolution.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path)


def wedge_gates(wedge) -> list[dict]:
    """The issue-11 rows: the two-surface transform against the linear one, and its fit against the session."""
    if not wedge:
        return []
    return [
        {"#": "11", "figure": f"two-surface isosurface pipeline speed (gain=\"wedge\", our protocol) / linear "
                              f"two-point pipeline speed, {wedge['n']:,} × 22",
         "measured": f"{wedge['two_surface_speed_vs_linear']:.2f}",
         "absolute": f"[two-surface {wedge['two_surface_s']:.3f} s, linear {wedge['linear_s']:.3f} s]",
         "target": "≥ 0.5", "kind": "hard", "status": status(wedge["two_surface_speed_vs_linear"] >= 0.5)},
        {"#": "11", "figure": "fit of the two-surface isosurface pipeline (wedges learned, no spread angle) vs the "
                              "session's duration",
         "measured": f"{wedge['fit_fraction_of_session']:.2%}",
         "absolute": f"[{wedge['fit_s']:.2f} s of a {wedge['session_s']:.0f} s session]",
         "target": "≤ 1%", "kind": "hard", "status": status(wedge["fit_fraction_of_session"] <= 0.01)},
    ]


def cyberglove3_gates(parser) -> list[dict]:
    """The issue-13 row: the CyberGlove III batch parser against the rate of a 100 Hz stream."""
    if not parser:
        return []
    return [{"#": "13", "figure": f"CyberGlove III batch parser, {parser['n']:,} clean 61-byte frames, vs a 100 Hz "
                                  f"stream", "measured": f"{parser['vs_100hz_stream']:,.0f}× the stream",
             "absolute": f"[{parser['frames_per_s'] / 1e6:.2f} M frames/s]", "target": "≥ 2000×", "kind": "hard",
             "status": status(parser["vs_100hz_stream"] >= parser["target"])}]


def cyberglove3_section(parser) -> list[str]:
    if not parser:
        return []
    return [
        "## The CyberGlove III parser (issue 13)",
        "",
        "`benchmarks/bench_cyberglove3_parser.py`: each case is timed interleaved with the CyberGlove II batch",
        "parser on as many frames, so `vs_cyberglove2_batch` is a ratio of rates in the same run.",
        "",
        markdown_table(parser["cases"], ["case", "frames", "frames_per_s", "x_100hz_stream", "vs_cyberglove2_batch"]),
        "",
    ]


def wedge_section(wedge) -> list[str]:
    if not wedge:
        return []
    return [
        "## The two-surface gain (issue 11)",
        "",
        "`bench_core.bench_wedge()`: the simulated session with its 25-degree wedges learned and the spread",
        "angle unknown, so that every abduction sensor takes `gain=\"wedge\"`; the linear pipeline fits on the",
        "same data (its second point from the wedges), and the two transforms are timed interleaved.",
        "",
        markdown_table([{"what": "two-surface isosurface pipeline transform", "seconds": wedge["two_surface_s"]},
                        {"what": "linear two-point pipeline transform", "seconds": wedge["linear_s"]},
                        {"what": "two-surface isosurface pipeline fit", "seconds": wedge["fit_s"]}],
                       ["what", "seconds"]),
        "",
    ]


def report(results: dict, command: str, plot_name: str) -> str:
    m = results["machine"]
    lookup = results["lookup"]
    faithful = lookup[0]
    transform = results["transform"]
    latency = results["latency"]
    fit = results["fit"]
    parser = results["parser"]
    memory = results["memory"]
    scaling = pd.DataFrame(results["scaling"])
    default_backend = "numba" if "numba_s" in faithful else "numpy"

    worst_copy = max(transform[f"{name}_vs_copy"] for name in ("linear", "regression", "isosurface"))
    fits = [row for row in fit if row["what"].startswith("fit ")]
    search = [row for row in fit if row["what"].startswith("GridSearchCV")][0]
    worst_live = min(row["speedup"] for row in latency)
    gates = [
        {"#": "1", "figure": f"S0 look-up vs LinearNDInterpolator (N = {faithful['n']:,}, LUT 64², "
                             f"{faithful['surface_points']}-point surface, time-ordered readings)",
         "measured": f"{faithful['vs_linearnd']:.1f}×",
         "absolute": f"[{faithful['ours_per_s'] / 1e6:.0f} M samples/s vs {faithful['n'] / faithful['linearnd_s'] / 1e6:.1f} M]",
         "target": "≥ 100×", "kind": "hard", "status": status(faithful["vs_linearnd"] >= 100)},
        {"#": "1", "figure": "S0 look-up vs RegularGridInterpolator on the LUT", "measured":
            f"{faithful['vs_regulargrid']:.1f}×", "absolute":
            f"[{faithful['n'] / faithful['regulargrid_s'] / 1e6:.1f} M samples/s]", "target": "≥ 3×",
         "kind": "hard", "status": status(faithful["vs_regulargrid"] >= 3)},
        {"#": "1", "figure": "S0 look-up vs the memory-bandwidth bound (3 columns in, 1 out)",
         "measured": f"{faithful['fraction_of_bandwidth']:.0%} of the bound",
         "absolute": f"[bound {faithful['bandwidth_s'] * 1e3:.1f} ms, ours {faithful['ours_s'] * 1e3:.1f} ms]",
         "target": "≥ 50%", "kind": "stretch", "status": "reported: " + status(faithful["fraction_of_bandwidth"] >= 0.5)},
        {"#": "2", "figure": f"pipeline transform of {transform['n']:,} × 22, DataFrame in and out, vs a deep copy "
                             f"(worst of the three pipelines)", "measured": f"{worst_copy:.1f}× the copy",
         "absolute": f"[isosurface {transform['isosurface_frames_per_s'] / 1e6:.1f} M frames/s]",
         "target": "≤ 8×", "kind": "hard", "status": status(worst_copy <= 8)},
        {"#": "2", "figure": "isosurface pipeline speed / linear two-point pipeline speed",
         "measured": f"{transform['isosurface_speed_vs_linear']:.2f}", "absolute":
            f"[linear {transform['linear_frames_per_s'] / 1e6:.1f} M frames/s]", "target": "≥ 0.5", "kind": "hard",
         "status": status(transform["isosurface_speed_vs_linear"] >= 0.5)},
        {"#": "3", "figure": "single frame: LiveCalibrator.transform_frame vs Pipeline.transform on one row "
                             "(worst of the three pipelines)", "measured": f"{worst_live:.0f}× faster",
         "absolute": "[" + ", ".join(f"{row['method']} {row['live_us']:.0f} µs" for row in latency) + "]",
         "target": "≥ 25×", "kind": "hard", "status": status(worst_live >= 25)},
        {"#": "4", "figure": "fit of one full session, slowest calibrator pipeline, vs the session's duration",
         "measured": f"{max(r['fraction_of_session'] for r in fits):.3%}", "absolute":
            f"[{max(r['seconds'] for r in fits):.2f} s of a {fits[0]['session_s']:.0f} s session]",
         "target": "≤ 1%", "kind": "hard", "status": status(max(r["fraction_of_session"] for r in fits) <= 0.01)},
        {"#": "4", "figure": f"{search['what']} vs the session's duration",
         "measured": f"{search['fraction_of_session']:.2%}", "absolute": f"[{search['seconds']:.1f} s]",
         "target": "≤ 10%", "kind": "hard", "status": status(search["fraction_of_session"] <= 0.10)},
        {"#": "5", "figure": f"batch parser, captured stream of {parser['n']:,} 24-byte records, vs the 115200-baud "
                             f"wire ({parser['wire_frames_per_s']:.0f} frames/s)",
         "measured": f"{parser['vs_wire']:,.0f}× the wire", "absolute":
            f"[{parser['frames_per_s'] / 1e6:.1f} M frames/s]", "target": "≥ 2000×", "kind": "hard",
         "status": status(parser["vs_wire"] >= 2000)},
        *wedge_gates(results.get("wedge")),
        *cyberglove3_gates(results.get("cyberglove3_parser")),
        *recordings_gates(results.get("recordings")),
        {"#": "memory", "figure": f"transform_in_chunks of {memory['n']:,} frames: tracemalloc peak above the input",
         "measured": f"{memory['chunked_peak_vs_output']:.2f}× the output", "absolute":
            f"[{memory['chunked_peak_bytes'] / 2**30:.2f} GiB peak, output {memory['output_bytes'] / 2**30:.2f} GiB]",
         "target": "≤ 2×", "kind": "hard", "status": status(memory["chunked_peak_vs_output"] <= 2)},
    ]
    scaling_rows = slopes(scaling)
    in_n = [r for r in scaling_rows if "resolution" not in r["series"] and "fit" not in r["series"]]
    fit_rows = [r for r in scaling_rows if "fit" in r["series"]]
    gates.append({"#": "6", "figure": "scaling: log-log slope of time against N from 10⁵ to 10⁷ (figures 1, 2, 5), "
                                      "and of fit time against the session's training frames",
                  "measured": ", ".join(f"{r['series']}: {r['slope (fitted range)']:.2f}" for r in in_n + fit_rows),
                  "absolute": "", "target": "state whether linear in N", "kind": "report",
                  "status": ("1, 2 and 5 linear in N" if all(r["verdict"] == "linear in N" for r in in_n)
                             else "not all of 1, 2, 5 linear: see section 6")
                  + "".join(f"; fit {r['verdict']}" for r in fit_rows)})

    lines = [
        "# Benchmarks",
        "",
        "Run them all with one command from the checkout: `benchmarks/run` (it prepares `.venv` with the `fast`",
        "and `plot` extras, then runs `benchmarks/run_all.py`, which rewrites this file,",
        "`benchmarks/scaling.png` and `benchmarks/results.json`; a few minutes on this machine).",
        "",
        f"Written by `{command}` on {results['started']} (finished {results['finished']}). Every ratio compares two",
        "measurements taken in the same run, interleaved repeat by repeat on the same data; each time is the median",
        "of its repeats (7 for the headline look-up, 3 to 9 elsewhere). The machine is shared with other",
        "engineers' test runs, so the absolute figures in brackets move from run to run; the ratios move much less.",
        "",
        "## Machine",
        "",
        markdown_table([{"": k, "value": v} for k, v in m.items()], ["", "value"]),
        "",
        "OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE are unset for the run (`benchmarks/run` does that), so numpy uses",
        "the BLAS kernel it would choose itself; none of the timed code calls BLAS.",
        "",
        "## Targets",
        "",
        markdown_table(gates, ["#", "figure", "measured", "absolute", "target", "kind", "status"]),
        "",
    ]
    lines += lookup_section(lookup, results["backend_cold_start"], default_backend, scaling)
    lines += [
        "## 2. Whole-pipeline transform",
        "",
        f"{transform['n']:,} frames × 22 sensors, a float64 DataFrame in and out (`pipeline.transform(X)`), against",
        "`X.copy(deep=True)` of the same frame. Each pipeline has two steps (the `regression` one has one), and",
        "each step returns a new array, so a two-step pipeline writes the frame at least twice.",
        "",
        markdown_table([{"pipeline": name, "seconds": transform[f"{name}_s"],
                         "M frames/s": transform[f"{name}_frames_per_s"] / 1e6,
                         "× deep copy": transform[f"{name}_vs_copy"]}
                        for name in ("linear", "regression", "isosurface", "isosurface_numpy")
                        if f"{name}_s" in transform]
                       + [{"pipeline": "deep copy (baseline)", "seconds": transform["deep_copy_s"],
                           "M frames/s": transform["n"] / transform["deep_copy_s"] / 1e6, "× deep copy": 1.0}],
                       ["pipeline", "seconds", "M frames/s", "× deep copy"]),
        "",
        "`isosurface_numpy` is the isosurface pipeline with the look-up forced onto the numpy kernel.",
        "",
        "## 3. Single-frame latency",
        "",
        "One frame of 22 counts: `Pipeline.transform` on a one-row DataFrame against",
        "`LiveCalibrator.transform_frame` (numpy row in, numpy row out, the same numbers bit for bit).",
        "",
        markdown_table(latency, ["method", "pipeline_us", "live_us", "speedup"]),
        "",
        "## 4. Fit time",
        "",
        f"One full simulated calibration session ({fits[0]['session_s']:.0f} s at 100 Hz); the calibrators fit on",
        "its learned motions (the wedge trajectories are left out, as in the paper). The grid search runs",
        "`RepetitionSplit(5)` with the zero-abduction RMSE scorer.",
        "",
        markdown_table(fit, ["what", "seconds", "session_s", "fraction_of_session", "best"]),
        "",
        *wedge_section(results.get("wedge")),
        *cyberglove3_section(results.get("cyberglove3_parser")),
        "## 5. Parser throughput",
        "",
        f"The headline: the simulated session's counts streamed as 24-byte `S` records ({parser['bytes']:,} bytes),",
        f"`parse_cyberglove_stream` in {parser['seconds'] * 1e3:.1f} ms, i.e. "
        f"{parser['frames_per_s'] / 1e6:.1f} M frames/s, {parser['vs_wire']:,.0f}× what a 115200-baud 8N1 line",
        f"carries ({parser['wire_frames_per_s']:.0f} frames/s). The cases of `benchmarks/bench_parser.py`:",
        "",
        markdown_table(results["parser_cases"], ["case", "frames", "seconds", "frames_per_s", "x_wire"]),
        "",
        "## Memory: chunked transform",
        "",
        f"{memory['n']:,} frames × 22 float64 ({memory['input_bytes'] / 2**30:.2f} GiB in). tracemalloc starts after",
        "the input exists, so its peak is what the transform adds.",
        "",
        markdown_table([{"transform": "transform_in_chunks (chunks of "
                                      f"{memory['chunk_rows']:,} rows)", "peak above input (GiB)":
                             memory["chunked_peak_bytes"] / 2**30, "× output size": memory["chunked_peak_vs_output"]},
                        {"transform": "pipeline.transform, for contrast", "peak above input (GiB)":
                            memory["plain_peak_bytes"] / 2**30, "× output size": memory["plain_peak_vs_output"]}],
                       ["transform", "peak above input (GiB)", "× output size"]),
        "",
        "## 6. Scaling",
        "",
        f"![log-log scaling plot]({plot_name})",
        "",
        "Slopes of log(time) against log(N) (1 is linear). Below about 10⁵ frames fixed per-call costs",
        "(validation, pandas, the look-up's block set-up) dominate, so the verdict uses the range from 10⁵ up.",
        "",
        markdown_table(scaling_rows, ["series", "x range", "slope (all points)", "fitted range",
                                      "slope (fitted range)", "verdict"]),
        "",
        markdown_table([{"series": r["series"], "x": r["x"], "seconds": r["seconds"]}
                        for r in scaling.sort_values(["series", "x"]).to_dict(orient="records")],
                       ["series", "x", "seconds"]),
        "",
    ]
    lines += recordings_section(results.get("recordings"))
    lines += end_to_end_section(results["end_to_end"])
    lines += choices_section(lookup, transform, results["backend_cold_start"])
    return "\n".join(lines) + "\n"


def in_cache_sentence(backend, faithful):
    """Whether the look-up is bound by memory or by instructions: its time per reading in cache and streamed."""
    in_cache = faithful["in_cache_ns"][backend]
    streamed = faithful["ours_s"] / faithful["n"] * 1e9
    bound = faithful["bandwidth_s"] / faithful["n"] * 1e9
    share = min(in_cache / streamed, 1.0)
    return (f"The bound pass streams 32 bytes per reading through two vectorised adds ({bound:.1f} ns per "
            f"reading). The look-up moves the same bytes but also computes a cell index, four gathered "
            f"coefficients and the patch: {streamed:.1f} ns per reading streamed from memory, and "
            f"{in_cache:.1f} ns per reading on 16,384 readings that stay in cache (the kernel alone, called "
            f"repeatedly). So {share:.0%} of its time is that computation, not memory traffic"
            + (": the kernel is bound by its instructions, and numba's LLVM vectorises only part of them (the "
               "cell pass; the coefficient gathers stay scalar or become AVX-512 gathers)." if share >= 0.7 else
               "; the rest is memory traffic beyond the bound's, the gathers' cache misses."))


def lookup_section(lookup, cold, default_backend, scaling):
    faithful = lookup[0]
    rows = []
    for row in lookup:
        rows.append({"readings": row["order"], "surface points": row["surface_points"],
                     "numpy (ms)": row["numpy_s"] * 1e3, "numba (ms)": row.get("numba_s", float("nan")) * 1e3,
                     "bandwidth bound (ms)": row["bandwidth_s"] * 1e3, "LinearND (ms)": row["linearnd_s"] * 1e3,
                     "RegularGrid (ms)": row["regulargrid_s"] * 1e3, "× LinearND": row["vs_linearnd"],
                     "× RegularGrid": row["vs_regulargrid"], "bound × LinearND": row["linearnd_vs_bandwidth"],
                     "of bound": f"{row['fraction_of_bandwidth']:.0%}"})
    ceiling = faithful["linearnd_vs_bandwidth"]
    bound_beside = faithful["beside_peers"]["bandwidth_s"]
    needed_ms = faithful["linearnd_s"] / 100 * 1e3
    lines = [
        "## 1. S0 look-up",
        "",
        f"`lut_lookup` of {faithful['n']:,} readings of `ring_middle_abduction`'s neighbours on its fitted 64² LUT",
        "(precomputed patch coefficients, clamp mode, one core), against `scipy.interpolate.LinearNDInterpolator`",
        "on the Delaunay triangulation of the surface's points (the paper's local linear interpolation, done",
        "literally), `RegularGridInterpolator` on the LUT (readings clamped beforehand, outside the timing), and",
        "the bandwidth bound: `np.add(a, b, out=o); np.add(o, c, out=o)` over the same three columns.",
        f"Ratios use the default backend ({default_backend}). The first row is the configuration the issue names;",
        "the others are beside it, labelled: the same readings shuffled, readings uniform over the LUT's",
        "rectangle, and a denser surface (`n_arc_samples=48, n_parabola_samples=25` instead of 16 and 9).",
        "",
        markdown_table(rows, list(rows[0])),
        "",
        "`bound × LinearND` is LinearND's time over the bandwidth pass's: the most any look-up that reads its",
        "inputs once could beat LinearND by. The × columns come from rounds in which LinearND and",
        "RegularGridInterpolator ran beside our kernel and the bound pass; the millisecond columns of numpy,",
        "numba and the bound (and `of bound`) from three times as many rounds of those three alone.",
        "",
        "**The ≥ 100× LinearND gate on the configuration the issue names is "
        + ("met.**" if faithful["vs_linearnd"] >= 100 else "not met, and cannot be.**"),
    ]
    if faithful["vs_linearnd"] < 100:
        passing = [f"{row['order']} readings on the {row['surface_points']}-point surface "
                   f"({row['vs_linearnd']:.0f}×)" for row in lookup[1:] if row["vs_linearnd"] >= 100]
        lines += [
            f"The default surface has only {faithful['surface_points']} points, and on readings in the order a glove",
            "sends them qhull's point location starts each walk at the previous reading's simplex, which is almost",
            f"always the right one: LinearND needs {faithful['linearnd_s'] * 1e3:.1f} ms for {faithful['n']:,} "
            f"readings. Beating that 100× means finishing in {needed_ms:.2f} ms, but merely reading the three",
            f"input columns and writing the output column takes {bound_beside * 1e3:.2f} ms in the same rounds",
            f"(the bound). So no look-up can beat LinearND here by more than {ceiling:.0f}×, whatever it computes;",
            f"ours reaches {faithful['vs_linearnd']:.1f}× ({faithful['fraction_of_bandwidth']:.0%} of the bound).",
            "The inputs were not changed to pass the gate. The same kernel does pass it where LinearND has to",
            "search: " + ("; ".join(passing) if passing else "in none of the other configurations of this run")
            + ".",
        ]
    lines += [
        "",
        "The stretch target (≥ 50% of the bound) is "
        + ("met" if faithful["fraction_of_bandwidth"] >= 0.5 else "not met")
        + f": {faithful['fraction_of_bandwidth']:.0%}. "
        + (in_cache_sentence(default_backend, faithful) if faithful["fraction_of_bandwidth"] < 0.5 else
           "The bound pass is itself the most load-sensitive timing of the run (it is pure memory traffic, which "
           "the other jobs on this machine share), so this fraction moves more between runs than the others."),
        "",
        "First long look-up in a new process (import of the kernel included; numba loads its compiled kernel from",
        "its on-disk cache): " + ", ".join(f"{backend} {seconds * 1e3:.0f} ms" for backend, seconds in cold.items())
        + ".",
        "",
    ]
    return lines


def recordings_gates(recordings):
    if not recordings:
        return []
    csv = recordings["csv"]
    ours, theirs = csv["ours_read_frames_per_s"] / 1e3, csv["pandas_read_frames_per_s"] / 1e3
    return [{"#": "rec", "figure": f"read_recording vs pandas.read_csv on the same CSV ({recordings['rows']:,} rows × "
                                  f"{recordings['columns']} columns, the simulated session with its labels)",
             "measured": f"{csv['read_vs_pandas']:.2f}× read_csv",
             "absolute": f"[{ours:.0f} k frames/s vs {theirs:.0f} k]",
             "target": "≤ 2×", "kind": "hard", "status": status(csv["read_vs_pandas"] <= 2)}]


def recordings_section(recordings):
    lines = ["## Recordings: read and write", ""]
    if not recordings:
        return lines + ["Not measured in this run.", ""]
    parquet = recordings.get("parquet")
    lines += [
        f"`benchmarks/bench_recordings.py` (measured {recordings['measured']}): the simulated session of "
        f"{recordings['n_repetitions']} repetitions, {recordings['rows']:,} rows × {recordings['columns']} columns "
        f"(index, sensors, labels, nominal and true angles), written by `write_recording` "
        f"({recordings['csv_bytes'] / 2**20:.1f} MiB of CSV"
        + (f", {recordings['parquet_bytes'] / 2**20:.1f} MiB of Parquet" if parquet else "") + "). "
        "Each ratio is our call's median time over pandas' own call on the same file (or the same frame, for "
        "the writes), the two interleaved repeat by repeat; frames/s in the last columns.",
        "",
        markdown_table(bench_recordings.rows(recordings), bench_recordings.COLUMNS),
        "",
        "`read_recording` parses the CSV with pandas' C parser in the sidecar's dtypes and then checks the values "
        "(times in order, counts finite, labels known, no short line, no `1e400`); the row-by-row reader that "
        "names a problem's line runs only when that finds one. Read by it, the same file takes "
        f"{recordings['row_by_row_vs_pandas']:.1f}× `pandas.read_csv`. `pandas.read_csv` is called plainly, "
        "guessing the types; `DataFrame.to_csv` writes the frame pandas read, without the index.",
        "",
    ]
    if not parquet:
        lines += ["pyarrow was not installed for this run, so Parquet was not measured.", ""]
    return lines


def end_to_end_section(rows):
    lines = ["## End-to-end latency over a pty (informational)", ""]
    if isinstance(rows, dict):
        return lines + ["Not measured in this run:", "", "```", rows["error"].strip(), "```", ""]
    return lines + [
        "From the emulator writing a record's last byte to the calibrated angles in this process",
        "(`benchmarks/bench_latency.py`, real time at 100 Hz over a pseudo-terminal).",
        "",
        markdown_table(rows, ["path", "frames", "median_ms", "p90_ms", "p99_ms", "max_ms"]),
        "",
    ]


def choices_section(lookup, transform, cold):
    faithful = lookup[0]
    lines = ["## Choices: numba or numpy", ""]
    if "numba_s" not in faithful:
        return lines + ["numba was not installed for this run, so only the numpy kernel was measured.", ""]
    speedup = faithful["numpy_s"] / faithful["numba_s"]
    per_config = [row["numpy_s"] / row["numba_s"] for row in lookup]
    pipeline_gain = transform.get("isosurface_numpy_s", float("nan")) / transform["isosurface_s"]
    lines += [
        f"Pure numpy reaches {faithful['numpy_vs_linearnd']:.1f}× LinearND, "
        f"{faithful['numpy_vs_regulargrid']:.1f}× RegularGridInterpolator and "
        f"{faithful['bandwidth_s'] / faithful['numpy_s']:.0%} of the bandwidth bound on the headline look-up:",
        "it makes about twenty passes over each block of readings. So the look-up has an optional compiled",
        "kernel, `glove_estimators/maths/_lut_numba.py` (extra `fast = [\"numba>=0.60\"]`, imported only when",
        "it runs), two passes per block of 256 readings in L1. It performs the numpy kernel's float",
        "operations in the same order, with numpy's clip results and no fast-math, so the two give the same",
        "float64 bits; `tests/maths/test_lut_kernels.py` checks that on NaN, infinite, -0.0, edge, node and",
        "out-of-domain readings, float32 and integer input, strided columns, every out-of-domain mode, random",
        "tables (hypothesis) and a whole calibrated recording.",
        "",
        f"Measured here: numba is {speedup:.1f}× numpy on the headline look-up "
        f"({min(per_config):.1f}× to {max(per_config):.1f}× over the six configurations), and the isosurface",
        f"pipeline transform is {pipeline_gain:.2f}× faster with it (the pipeline's time is mostly the copies and",
        "validation every sklearn step makes, which no kernel changes).",
        "",
        "What serves users best:",
        "",
        "- **numba is the default when it is installed** (`set_lookup_backend(\"auto\")`): a user who installs",
        "  the `fast` extra asks for speed, and the answers are identical, so nothing else changes.",
        "- **numpy stays the default dependency set**: numba and llvmlite are a large install that lags new",
        "  Python and numpy releases, and the library must work wherever numpy does.",
        "- **Short inputs stay on numpy** (fewer than 1,024 readings): a fit's look-ups and a few live",
        "  frames never pay numba's import "
        + f"(first long look-up of a process: {cold.get('numba', float('nan')) * 1e3:.0f} ms with numba against "
        + f"{cold['numpy'] * 1e3:.0f} ms with numpy). The single-frame path uses plain Python floats either way.",
        "- `set_lookup_backend(\"numpy\")` or the environment variable `GLOVE_ESTIMATORS_LOOKUP_BACKEND=numpy`",
        "  forces the fallback, e.g. to compare the two or where numba is installed for something else.",
        "",
    ]
    return lines


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="small sizes: checks the script, measures nothing")
    parser.add_argument("--output", type=Path, default=HERE.parent / "BENCHMARKS.md")
    parser.add_argument("--from-results", type=Path, metavar="JSON",
                        help="rewrite the report and the plot from a saved results.json, measuring nothing")
    parser.add_argument("--only", choices=["recordings", "wedge", "cyberglove3"],
                        help="measure this part alone and merge it into benchmarks/results.json")
    args = parser.parse_args(argv)
    sizes = QUICK if args.quick else FULL
    output = args.output.resolve()
    plot_path = output.parent / ("scaling.png" if args.quick else "benchmarks/scaling.png")
    started = time.perf_counter()

    def log(message):
        print(f"[{time.perf_counter() - started:6.0f} s] {message}", flush=True)

    if args.only:
        # One part measured anew; the others are kept from the last full run (their own dates stand in the report).
        results = json.loads((HERE / "results.json").read_text())
        if args.only == "recordings":
            log("recordings: read and write, CSV and Parquet")
            results["recordings"] = recordings(sizes)
        elif args.only == "wedge":
            log("the two-surface gain (issue 11)")
            results["wedge"] = bench_core.bench_wedge(sizes["transform_n"])
        else:
            log("CyberGlove III parser (issue 13)")
            results["cyberglove3_parser"] = bench_cyberglove3_parser.headline(sizes["parser_n"])
    else:
        results = json.loads(args.from_results.read_text()) if args.from_results else run(sizes, log)
    scaling = pd.DataFrame(results["scaling"])
    if not args.only:
        plot(scaling, plot_path)
    command = "benchmarks/run" + (" --quick" if args.quick else "")
    output.write_text(report(results, command, str(plot_path.relative_to(output.parent))))
    (plot_path.parent / "results.json").write_text(json.dumps(results, indent=1, default=float))
    log(f"wrote {output}, {plot_path} and results.json")


if __name__ == "__main__":
    main()
