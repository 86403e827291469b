"""A real Lab Streaming Layer consumer for the tests: resolve a stream by name, read its description and samples."""

import threading
import time

import numpy as np

#: Upper bounds only: a loaded machine may need them, a fast one returns long before.
RESOLVE_TIMEOUT_S = 60.0
RECEIVE_TIMEOUT_S = 120.0


def receive(name: str, n_samples: int):
    """Samples, timestamps and the stream description of the outlet ``name``, once ``n_samples`` arrived."""
    import pylsl

    found = pylsl.resolve_byprop("name", name, minimum=1, timeout=RESOLVE_TIMEOUT_S)
    assert found, f"no LSL stream named {name!r} appeared within {RESOLVE_TIMEOUT_S:g} s"
    inlet = pylsl.StreamInlet(found[0], recover=False)
    try:
        inlet.open_stream(timeout=RESOLVE_TIMEOUT_S)
        info = inlet.info(timeout=RESOLVE_TIMEOUT_S)
        samples, stamps = [], []
        deadline = time.monotonic() + RECEIVE_TIMEOUT_S
        while len(samples) < n_samples and time.monotonic() < deadline:
            chunk, times = inlet.pull_chunk(timeout=0.5)
            samples.extend(chunk)
            stamps.extend(times)
        # Anything beyond n_samples would be a frame the outlet should not have sent.
        chunk, times = inlet.pull_chunk(timeout=0.5)
        samples.extend(chunk)
        stamps.extend(times)
    finally:
        inlet.close_stream()
    return np.array(samples, dtype=np.float64).reshape(len(samples), -1), np.array(stamps), describe(info)


def describe(info) -> dict:
    """The parts of a ``StreamInfo`` the tests check, as plain Python."""
    channels, channel = [], info.desc().child("channels").child("channel")
    while not channel.empty():
        channels.append({key: channel.child_value(key) for key in ("label", "unit", "type")})
        channel = channel.next_sibling("channel")

    def children(element):
        values, child = {}, element.first_child()
        while not child.empty():
            values[child.name()] = child.first_child().value()
            child = child.next_sibling()
        return values

    return {"name": info.name(), "type": info.type(), "channel_count": info.channel_count(),
            "nominal_srate": info.nominal_srate(), "channel_format": info.channel_format(), "channels": channels,
            "acquisition": children(info.desc().child("acquisition")),
            "calibration": children(info.desc().child("calibration"))}


def run_in_thread(function, *args, **kwargs):
    """Start ``function`` in a thread; ``join()`` returns its result or raises its exception."""
    outcome = {}

    def target():
        try:
            outcome["result"] = function(*args, **kwargs)
        except BaseException as error:  # handed to the test's thread
            outcome["error"] = error

    thread = threading.Thread(target=target, daemon=True)
    thread.start()

    def join(timeout=RECEIVE_TIMEOUT_S):
        thread.join(timeout)
        assert not thread.is_alive(), f"{function.__name__} still runs after {timeout:g} s"
        if "error" in outcome:
            raise outcome["error"]
        return outcome["result"]

    return join


def matching_rows(received: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """The rows of ``expected`` (looped) that ``received`` equals bit for bit, as consecutive positions.

    The emulator loops its frames and the stream starts wherever the loop
    is, so the first sample fixes the start; every later one must be the next
    row. Raises AssertionError naming the first sample that is not.
    """
    starts = np.flatnonzero((expected == received[0]).all(axis=1))
    assert len(starts), "the first sample equals no row of the expected frames"
    rows = (starts[0] + np.arange(len(received))) % len(expected)
    wrong = np.flatnonzero(~(expected[rows] == received).all(axis=1))
    assert not len(wrong), f"sample {wrong[:1]} is not the next frame's calibrated values"
    return rows
