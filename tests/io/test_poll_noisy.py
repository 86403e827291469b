"""Poll mode on a noisy line: a damaged reply is asked for again at once, and a line that stays noisy says so.

Every test counts requests (the emulator's samples taken), replies and
timeouts; none measures time. The timeouts are long on purpose: a retry that
waited for one would count in ``counters.timeouts``.
"""

import numpy as np
import pytest

from glove_estimators.io import (
    CyberGloveSource, FaultConfig, GloveError, GloveNoisyLine, GloveTimeout, frame_numbers, numbered_frames,
)

LAYOUT = "cyberglove_18"
# Faults the parser sees as soon as the reply's NUL arrives (a dropped NUL would only show with the next reply).
PROMPT_FAULTS = dict(insert_rate=0.25, duplicate_rate=0.15)


def test_every_damaged_reply_is_asked_for_again_at_once(emulator, finishes):
    glove = emulator(LAYOUT, frames=numbered_frames(500, LAYOUT), faults=FaultConfig(**PROMPT_FAULTS), seed=4)
    with CyberGloveSource(glove.url, mode="poll", timeout=30, retries=20) as source:
        X = finishes(lambda: source.read(200))
        counters = source.counters
    damaged = glove.damaged_sequences()
    assert damaged, "the seed must damage some replies for this test to mean anything"
    # One request per frame read plus one per damaged reply, and no attempt ended by waiting out the timeout.
    assert glove.sequences_issued == 200 + len(damaged)
    assert counters.replies_damaged == len(damaged)
    assert counters.timeouts == 0
    # The frames read are the replies that arrived whole, in order.
    whole = [n for n in range(glove.sequences_issued) if n not in damaged]
    np.testing.assert_array_equal(frame_numbers(X.to_numpy(), LAYOUT), whole)


def test_a_line_that_stays_noisy_says_so(emulator, finishes):
    glove = emulator(LAYOUT, faults=FaultConfig(insert_rate=1.0), seed=1)
    with CyberGloveSource(glove.url, mode="poll", timeout=30, retries=2) as source:
        with pytest.raises(GloveNoisyLine, match="noisy line") as caught:
            finishes(lambda: source.read(1))
        counters = source.counters
    message = str(caught.value)
    assert "3 of 3 attempts came damaged" in message and "check that it is powered" not in message
    assert glove.sequences_issued == 3 and counters.replies_damaged == 3 and counters.timeouts == 0
    assert isinstance(caught.value, GloveError) and not isinstance(caught.value, GloveTimeout)


def test_error_replies_are_asked_for_again_at_once(emulator, finishes):
    glove = emulator(LAYOUT, faults=FaultConfig(error_rate=0.3, error_code="?"), seed=3)
    with CyberGloveSource(glove.url, mode="poll", timeout=30, retries=20) as source:
        finishes(lambda: source.read(50))
        counters = source.counters
    errors = [event for event in glove.fault_log if event.kind == "error_reply"]
    assert errors and counters.glove_errors == len(errors)
    assert glove.sequences_issued == 50 + len(errors)
    assert counters.replies_damaged == len(errors) and counters.timeouts == 0


def test_a_silent_glove_is_still_a_timeout(emulator, finishes):
    glove = emulator(LAYOUT)
    with CyberGloveSource(glove.url, mode="poll", timeout=0.2, retries=1) as source:
        glove.stall(60)
        with pytest.raises(GloveTimeout, match="check that it is powered"):
            finishes(lambda: source.read(1))
        assert source.counters.timeouts == 2 and source.counters.replies_damaged == 0


def test_the_stream_mode_is_unchanged_by_damage(emulator, finishes):
    glove = emulator(LAYOUT, frames=numbered_frames(400, LAYOUT), faults=FaultConfig(**PROMPT_FAULTS), seed=5)
    with CyberGloveSource(glove.url, timeout=30) as source:
        X = finishes(lambda: source.read(100))
        assert source.counters.replies_damaged == 0
    assert (frame_numbers(X.to_numpy(), LAYOUT) >= 0).all()
