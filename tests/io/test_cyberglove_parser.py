"""The CyberGlove parser on hand-made byte strings: every record, reply and framing case."""

import numpy as np
import pytest

from glove_estimators.io import (
    CommandEcho, CyberGloveParser, Frames, GloveErrorReply, QueryReply, encode_echo, encode_error,
    encode_query_reply, encode_records, parse_cyberglove_stream,
)
from glove_estimators.io.protocols import (
    decode_timestamps, encode_timestamps, period_command, period_seconds, period_words, record_length,
    status_byte,
)
from glove_estimators.io.protocols._cyberglove import _MAX_SEGMENT


@pytest.fixture
def counts22():
    rng = np.random.default_rng(1)
    return rng.integers(1, 255, (6, 22))


@pytest.mark.parametrize("n_sensors", [18, 22])
@pytest.mark.parametrize("chunk", [None, 1, 7])
def test_stream_records_decode_in_order(n_sensors, chunk, feed, frame_rows):
    counts = np.random.default_rng(n_sensors).integers(1, 255, (10, n_sensors))
    parser = CyberGloveParser(n_sensors)
    events = feed(parser, encode_records(counts), chunk)
    np.testing.assert_array_equal(frame_rows(events), counts)
    assert parser.counters.records_ok == 10
    assert parser.counters.bytes_consumed == parser.bytes_in == 10 * record_length(n_sensors)
    assert parser.counters.bytes_dropped == 0 and parser.counters.bytes_pending == 0
    assert np.concatenate([e.sample_index for e in events]).tolist() == list(range(10))


def test_default_record_lengths_match_the_brief():
    assert record_length(18) == 20 and record_length(22) == 24


def test_polled_reply_and_streamed_record_are_both_accepted(counts22, feed, frame_rows):
    data = encode_records(counts22[:1], lead=b"G") + encode_records(counts22[1:2], lead=b"S")
    np.testing.assert_array_equal(frame_rows(feed(CyberGloveParser(22), data)), counts22[:2])


@pytest.mark.parametrize("chunk", [None, 1])
def test_timestamp_and_status_fields(counts22, chunk, feed, frame_rows):
    ticks = [0, 1, 255, 256, 0x01000000, 2**32 - 1]
    status = [status_byte(), status_byte(wrist_switch=True), status_byte(light=True), 7, 1, 3]
    data = encode_records(counts22, timestamps=ticks, status=status)
    parser = CyberGloveParser(22, timestamp=True, status=True)
    events = feed(parser, data, chunk)
    np.testing.assert_array_equal(frame_rows(events), counts22)
    assert np.concatenate([e.timestamp for e in events]).tolist() == ticks
    assert np.concatenate([e.status for e in events]).tolist() == status
    assert parser.record_length == 30


def test_timestamp_zero_bytes_are_flagged_not_sent():
    field = encode_timestamps([0x00010000])
    assert 0 not in field.tolist()[0]
    assert field[0, 0] == 0x80 | 0b1101  # bytes 0, 2 and 3 are really zero
    assert decode_timestamps(field).tolist() == [0x00010000]


def test_status_only_record(counts22, feed):
    parser = CyberGloveParser(22, status=True)
    events = feed(parser, encode_records(counts22, status=1))
    assert np.concatenate([e.status for e in events]).tolist() == [1] * 6
    assert events[0].timestamp is None


@pytest.mark.parametrize("query, value", [("S", 18), ("S", 22), ("R", 1), ("R", 0)])
def test_fixed_length_query_replies_are_read_by_length(query, value, counts22, feed):
    # ?R of a left glove carries a NUL value byte; a record must still follow cleanly.
    data = encode_query_reply(query, value) + encode_records(counts22[:1])
    for chunk in (None, 1):
        events = feed(CyberGloveParser(22), data, chunk)
        assert events[0] == QueryReply(query, value)
        assert isinstance(events[1], Frames)


@pytest.mark.parametrize("query", ["i", "V"])
def test_text_query_replies(query, feed):
    events = feed(CyberGloveParser(22), encode_query_reply(query, "CyberGlove II v1.2"), 1)
    assert events == [QueryReply(query, "CyberGlove II v1.2")]


def test_set_command_echoes(feed):
    events = feed(CyberGloveParser(22), encode_echo("T") + encode_echo("D") + encode_echo("U"))
    assert events == [CommandEcho("T"), CommandEcho("D"), CommandEcho("U")]


@pytest.mark.parametrize("code", list("?gsny"))
def test_every_error_code_after_any_command(code, feed):
    data = (encode_error("G", code) + encode_error("S", code) + encode_error("T", code)
            + encode_error(None, code) + encode_error("?S", code) + encode_error("?i", code))
    parser = CyberGloveParser(22)
    events = feed(parser, data, 1)
    assert [(e.command, e.code) for e in events] == [
        ("G", code), ("S", code), ("T", code), (None, code), ("?S", code), ("?i", code)]
    assert parser.counters.glove_errors == 6
    assert events[0].meaning
    assert GloveErrorReply("G", "g").meaning == "glove not plugged in"


def test_unknown_error_code_is_dropped_not_reported(feed):
    parser = CyberGloveParser(22)
    assert feed(parser, b"Gex\0") == []
    assert parser.counters.bytes_dropped == 4 and parser.counters.glove_errors == 0


def test_garbage_before_and_between_records_is_counted(counts22, feed, frame_rows):
    clean = encode_records(counts22)
    data = b"\xff\x10garbage\0" + clean[:24] + b"noise\0" + clean[24:]
    parser = CyberGloveParser(22)
    np.testing.assert_array_equal(frame_rows(feed(parser, data, 3)), counts22)
    assert parser.counters.bytes_dropped == 10 + 6
    assert parser.bytes_in == parser.bytes_consumed + parser.bytes_dropped


def test_dropped_terminator_recovers_the_next_record(counts22, feed, frame_rows):
    records = [encode_records(row) for row in counts22]
    data = records[0] + records[1][:-1] + b"".join(records[2:])
    parser = CyberGloveParser(22)
    np.testing.assert_array_equal(frame_rows(feed(parser, data)), counts22[[0, 2, 3, 4, 5]])
    assert parser.counters.bytes_dropped == 23 and parser.counters.records_dropped == 1


def test_three_records_run_together_keep_only_the_last(counts22, feed, frame_rows):
    records = [encode_records(row) for row in counts22]
    data = records[0][:-1] + records[1][:-1] + records[2]
    np.testing.assert_array_equal(frame_rows(feed(CyberGloveParser(22), data)), counts22[[2]])


def test_inserted_byte_never_yields_a_shifted_record(feed, frame_rows):
    # A first sensor byte equal to "G" makes the record's tail look like a
    # record once a byte is inserted later in it: it must still be lost.
    row = np.full(22, 50)
    row[0] = ord("G")
    record = encode_records(row)
    shifted = record[:10] + b"\x33" + record[10:]
    # Its last 24 bytes start with "G" and end with NUL: a plausible record, but shifted.
    assert shifted[-24:][:1] == b"G"
    parser = CyberGloveParser(22)
    rows = frame_rows(feed(parser, encode_records(row + 1) + shifted + encode_records(row + 2)))
    np.testing.assert_array_equal(rows, [row + 1, row + 2])
    assert parser.counters.records_dropped == 1


def test_duplicated_lead_loses_the_record_and_doubled_nul_keeps_it(counts22, feed, frame_rows):
    records = [encode_records(row) for row in counts22[:3]]
    parser = CyberGloveParser(22)
    rows = frame_rows(feed(parser, records[0][:1] + records[0] + records[1] + b"\0" + records[2]))
    np.testing.assert_array_equal(rows, counts22[1:3])
    assert parser.counters.bytes_dropped == 25 + 1


def test_inserted_nul_splits_and_loses_only_that_record(counts22, feed, frame_rows):
    records = [encode_records(row) for row in counts22[:3]]
    data = records[0] + records[1][:9] + b"\0" + records[1][9:] + records[2]
    np.testing.assert_array_equal(frame_rows(feed(CyberGloveParser(22), data, 1)), counts22[[0, 2]])


def test_sensor_byte_255_is_not_a_count(feed, frame_rows):
    row = np.full(22, 100)
    bad = bytearray(encode_records(row))
    bad[5] = 255
    parser = CyberGloveParser(22)
    assert frame_rows(feed(parser, bytes(bad) + encode_records(row))).shape == (1, 22)
    assert parser.counters.bytes_dropped == 24


def test_unsynced_start_drops_up_to_the_first_nul(counts22, feed, frame_rows):
    data = encode_records(counts22)
    # Starting 4 bytes into a record, a synced parser would try the rest as a segment.
    parser = CyberGloveParser(22, synced=False)
    np.testing.assert_array_equal(frame_rows(feed(parser, data[:24])), np.empty((0, 0)))
    np.testing.assert_array_equal(frame_rows(feed(parser, data[24:])), counts22[1:])
    parser = CyberGloveParser(22, synced=False)
    np.testing.assert_array_equal(frame_rows(feed(parser, data[4:])), counts22[1:])
    assert parser.counters.bytes_dropped == 20


def test_discard_pending_resynchronises(counts22, feed, frame_rows):
    data = encode_records(counts22)
    parser = CyberGloveParser(22)
    parser.receive_data(data[:30])
    parser.discard_pending()
    assert parser.counters.bytes_pending == 0 and parser.counters.bytes_dropped == 6
    rows = frame_rows(list(parser.events()) + feed(parser, data[40:]))
    np.testing.assert_array_equal(rows, counts22[[0, 2, 3, 4, 5]])


def test_configure_changes_the_layout_of_later_records(counts22, feed):
    parser = CyberGloveParser(22)
    events = feed(parser, encode_records(counts22[:1]) + encode_echo("D"))
    assert events[-1] == CommandEcho("D")
    parser.configure(timestamp=True)
    events = feed(parser, encode_records(counts22[1:2], timestamps=[42]))
    assert events[0].timestamp.tolist() == [42]


def test_endless_segment_is_given_up_without_unbounded_buffering(counts22, feed, frame_rows):
    parser = CyberGloveParser(22)
    parser.receive_data(b"G" * (_MAX_SEGMENT + 10))
    assert parser.counters.bytes_pending == 0
    np.testing.assert_array_equal(frame_rows(feed(parser, b"\0" + encode_records(counts22))), counts22)


def test_end_of_stream_drops_the_incomplete_tail(counts22):
    parser = CyberGloveParser(22)
    parser.receive_data(encode_records(counts22)[:-5])
    assert parser.counters.bytes_pending == 19
    parser.receive_data(b"")
    counters = parser.counters
    assert counters.bytes_pending == 0 and counters.bytes_dropped == 19 and counters.records_dropped == 1
    assert counters.bytes_in == counters.bytes_consumed + counters.bytes_dropped


def test_next_event_returns_none_when_empty():
    parser = CyberGloveParser(22)
    assert parser.next_event() is None
    parser.receive_data(encode_echo("T"))
    assert parser.next_event() == CommandEcho("T") and parser.next_event() is None


def test_batch_and_incremental_agree_on_a_messy_stream(counts22, feed, frame_rows):
    records = [encode_records(row, timestamps=[i * 1000], status=1) for i, row in enumerate(counts22)]
    data = (b"xx\0" + records[0] + encode_query_reply("R", 0) + records[1][:-1] + records[2]
            + records[3][:7] + b"\0" + records[3][7:] + encode_error("S", "s") + records[4] + records[5])
    counts, extras = parse_cyberglove_stream(data, 22, timestamp=True, status=True)
    parser = CyberGloveParser(22, timestamp=True, status=True)
    events = feed(parser, data, 1) + feed(parser, b"")
    np.testing.assert_array_equal(counts, frame_rows(events))
    np.testing.assert_array_equal(counts, counts22[[0, 2, 4, 5]])
    assert extras.timestamp.tolist() == [0, 2000, 4000, 5000]
    assert extras.counters == parser.counters
    assert [e for _, e in extras.events] == [e for e in events if not isinstance(e, Frames)]
    assert [position for position, _ in extras.events] == [1, 2]


def test_batch_parse_of_nothing_has_the_right_shapes():
    counts, extras = parse_cyberglove_stream(b"", 18, timestamp=True)
    assert counts.shape == (0, 18) and counts.dtype == np.uint8
    assert extras.timestamp.shape == (0,) and extras.status is None


def test_encoders_refuse_values_that_break_framing():
    with pytest.raises(ValueError, match="1..254"):
        encode_records([[0] * 18])
    with pytest.raises(ValueError, match="1..254"):
        encode_records([[255] * 18])
    with pytest.raises(ValueError, match="status"):
        encode_records([[1] * 18], status=0)
    with pytest.raises(ValueError, match="G"):
        encode_records([[1] * 18], lead=b"X")
    with pytest.raises(ValueError, match="NUL"):
        encode_query_reply("i", "a\0b")
    with pytest.raises(ValueError, match="error code"):
        encode_error("G", "x")


@pytest.mark.parametrize("rate_hz", [1, 50, 100, 333, 480, 1000])
def test_period_command_round_trips_the_rate(rate_hz):
    first, second = period_words(rate_hz)
    assert 0 < first <= 0xFFFF and 0 < second <= 0xFFFF
    assert period_seconds(first, second) == pytest.approx(1 / rate_hz, abs=0.5 / 115200)  # one tick
    assert period_command(rate_hz)[1:] == first.to_bytes(2, "big") + second.to_bytes(2, "big")
    with pytest.raises(ValueError):
        period_words(0)
