"""Test helpers: frames that carry their own number, to tell which records a lossy line kept."""

from __future__ import annotations

import numpy as np

from ...hand._layouts import get_layout


def numbered_frames(n_frames: int, layout="cyberglove_22") -> np.ndarray:
    """Frames whose counts encode their own number, to identify records after a lossy line.

    The first three sensors hold the number in base (count range size); every
    other sensor holds a value derived from it, so that a record spliced from
    two others does not decode (:func:`frame_numbers` gives -1).

    Examples
    --------
    >>> frames = numbered_frames(1000, "cyberglove_18")
    >>> frames.shape, frame_numbers(frames[[0, 999]], "cyberglove_18").tolist()
    ((1000, 18), [0, 999])
    """
    layout = get_layout(layout)
    low, high = layout.count_range
    base = high - low + 1
    if n_frames > base ** 3:
        raise ValueError(f"at most {base ** 3} numbered frames fit in three {layout.name} counts")
    number = np.arange(n_frames, dtype=np.int64)[:, None]
    digits = number // base ** np.arange(2, -1, -1) % base
    columns = np.arange(3, layout.n_sensors)
    check = (number * 7919 + columns * 104729) % base
    return (np.hstack([digits, check]) + low).astype(np.int64)


def frame_numbers(counts, layout="cyberglove_22") -> np.ndarray:
    """Decode the numbers of :func:`numbered_frames` rows; -1 for a row that is not one."""
    layout = get_layout(layout)
    counts = np.asarray(counts, dtype=np.int64)
    low, high = layout.count_range
    base = high - low + 1
    number = ((counts[:, :3] - low) * base ** np.arange(2, -1, -1)).sum(axis=1)
    columns = np.arange(3, layout.n_sensors)
    expected = (number[:, None] * 7919 + columns * 104729) % base + low
    return np.where((counts[:, 3:] == expected).all(axis=1), number, -1)
