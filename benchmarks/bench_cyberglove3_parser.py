"""CyberGlove III USB parser throughput, against a 100 Hz stream and against the CyberGlove II parser.

``python benchmarks/bench_cyberglove3_parser.py`` prints a table. The target
is the batch parser at 2000 times the rate of a 100 Hz stream (200,000
frames/s). Every case is also a ratio against the CyberGlove II batch parser
on as many frames of its own clean stream, timed in the same run and
interleaved with it, so that the load of a shared machine cancels out.
"""

from __future__ import annotations

import numpy as np
from _harness import compare_times, machine, markdown_table
from bench_parser import _with_faults, cyberglove_log

from glove_estimators.io import parse_cyberglove_stream
from glove_estimators.io.protocols import (
    CYBERGLOVE3_FRAME_LENGTH, CyberGlove3Parser, encode_cyberglove3_frames, parse_cyberglove3_stream,
)

STREAM_HZ = 100
TARGET_X_STREAM = 2000


def cyberglove3_log(n_frames, fault_rate=0.0, stray_rate=0.0, seed=0) -> bytes:
    """Random 12-bit frames; a share with one framing fault, or (without faults) a share with a stray ``1S``."""
    rng = np.random.default_rng(seed)
    counts = rng.integers(1, 4096, (n_frames, 22))
    clean = _with_faults(encode_cyberglove3_frames(counts), CYBERGLOVE3_FRAME_LENGTH, fault_rate, rng)
    if not stray_rate:
        return clean
    length = CYBERGLOVE3_FRAME_LENGTH
    frames = [clean[k * length:(k + 1) * length] for k in range(n_frames)]
    for k in np.flatnonzero(rng.random(n_frames) < stray_rate):
        frames[k] = frames[k][:3] + b"1S" + frames[k][3:]
    return b"".join(frames)


def incremental(data: bytes, chunk: int) -> int:
    parser = CyberGlove3Parser()
    frames = 0
    for start in range(0, len(data), chunk):
        parser.receive_data(data[start:start + chunk])
        frames += sum(len(event) for event in parser.events())
    return frames


def bench(n_frames=1_000_000, repeats=5):
    baseline_log = cyberglove_log(n_frames)
    batch, by_reads = parse_cyberglove3_stream, incremental
    cases = {
        "CyberGlove III batch, clean": (cyberglove3_log(n_frames), n_frames, None),
        "CyberGlove III batch, 0.1% of frames faulted": (
            cyberglove3_log(n_frames, fault_rate=0.001), n_frames, None),
        "CyberGlove III batch, 1% of frames faulted": (cyberglove3_log(n_frames, fault_rate=0.01), n_frames, None),
        "CyberGlove III batch, stray 1S before 1% of frames": (
            cyberglove3_log(n_frames, stray_rate=0.01), n_frames, None),
        "CyberGlove III incremental, 610-byte reads (10 frames)": (
            cyberglove3_log(n_frames // 10), n_frames // 10, 610),
        "CyberGlove III incremental, one byte per call": (cyberglove3_log(5_000), 5_000, 1),
    }
    rows = []
    for case, (data, n, chunk) in cases.items():
        # The baseline parses as many frames, so that the ratio is one of rates.
        baseline = baseline_log[:n * 24]
        run = (lambda d=data: batch(d)) if chunk is None else (lambda d=data, c=chunk: by_reads(d, c))
        times = compare_times({"cyberglove3": run, "cyberglove2": lambda b=baseline: parse_cyberglove_stream(b)},
                              repeats=repeats if n > 10_000 else 3)
        per_s = n / times["cyberglove3"]
        rows.append({"case": case, "frames": n, "seconds": times["cyberglove3"], "frames_per_s": per_s,
                     "x_100hz_stream": per_s / STREAM_HZ,
                     "vs_cyberglove2_batch": times["cyberglove2"] / times["cyberglove3"]})
    return rows


def headline(n_frames=1_000_000):
    """The target's figure: the clean batch case, checked to return the frames that were sent."""
    rng = np.random.default_rng(1)
    counts = rng.integers(1, 4096, (n_frames, 22))
    data = encode_cyberglove3_frames(counts)
    parsed, _ = parse_cyberglove3_stream(data, clean_end=True)
    if not np.array_equal(parsed, counts):
        raise AssertionError("the CyberGlove III parser did not return the frames that were sent")
    cases = bench(n_frames)
    row = cases[0]
    return {"n": n_frames, "bytes": len(data), "seconds": row["seconds"], "frames_per_s": row["frames_per_s"],
            "vs_100hz_stream": row["x_100hz_stream"], "vs_cyberglove2_batch": row["vs_cyberglove2_batch"],
            "target": TARGET_X_STREAM, "met": row["x_100hz_stream"] >= TARGET_X_STREAM, "cases": cases}


if __name__ == "__main__":
    print(machine())
    print(markdown_table(bench(), ["case", "frames", "seconds", "frames_per_s", "x_100hz_stream",
                                   "vs_cyberglove2_batch"]))
