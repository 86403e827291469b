"""The 5DT Data Glove 16 parser on hand-made byte strings."""

import numpy as np
import pytest

from glove_estimators.io import DG5Parser, Info, encode_info, encode_packets, parse_dg5_stream
from glove_estimators.io.protocols._dg5 import record_survives


@pytest.fixture
def counts():
    return np.random.default_rng(5).integers(0, 4096, (8, 16))


@pytest.mark.parametrize("chunk", [None, 1, 5])
def test_packets_and_info_mid_stream(counts, chunk, feed, frame_rows):
    data = encode_packets(counts[:3]) + encode_info(right_handed=False, version=(2, 1)) + encode_packets(counts[3:])
    parser = DG5Parser()
    events = feed(parser, data, chunk)
    np.testing.assert_array_equal(frame_rows(events), counts)
    infos = [e for e in events if isinstance(e, Info)]
    assert infos == [Info(right_handed=False, version=(2, 1), flags=0)]
    assert infos[0].handedness == "left"
    assert parser.counters.bytes_consumed == len(data) and parser.counters.bytes_dropped == 0
    assert frame_rows(events).dtype == np.uint16


def test_info_flags_bit0_is_the_hand():
    info = DG5Parser()
    info.receive_data(encode_info(right_handed=True, flags=0b110))
    event = info.next_event()
    assert event.right_handed and event.flags == 0b111 and event.handedness == "right"


def test_bad_checksum_is_dropped_and_counted(counts, feed, frame_rows):
    packet = bytearray(encode_packets(counts[:1]))
    packet[10] ^= 0x01  # a changed value the checksum catches
    parser = DG5Parser()
    np.testing.assert_array_equal(frame_rows(feed(parser, bytes(packet) + encode_packets(counts[1:]))), counts[1:])
    assert parser.counters.bytes_dropped == 36 and parser.counters.records_dropped == 1


def test_out_of_range_high_byte_is_not_a_packet(counts, feed, frame_rows):
    packet = bytearray(encode_packets(counts[:1]))
    packet[2] = 0x10  # a 13-bit value
    packet[34] = 0x80 | (sum(packet[2:34]) & 0x7F)
    parser = DG5Parser()
    assert len(frame_rows(feed(parser, bytes(packet) + encode_packets(counts[1:])))) == 7


def test_resync_after_garbage_and_a_dropped_byte(counts, feed, frame_rows):
    packets = [encode_packets(row) for row in counts]
    data = b"<<D>>\x00\xff" + packets[0] + packets[1][:20] + packets[1][21:] + b"".join(packets[2:])
    parser = DG5Parser()
    np.testing.assert_array_equal(frame_rows(feed(parser, data, 3)), counts[[0, 2, 3, 4, 5, 6, 7]])
    assert parser.bytes_in == parser.bytes_consumed + parser.bytes_dropped + parser.bytes_pending


def test_stray_header_or_trailer_copies_leave_the_packet(counts, feed, frame_rows):
    packet = encode_packets(counts[:1])
    for faulted in (b"<" + packet, packet + b">"):
        assert record_survives(packet, faulted)
        np.testing.assert_array_equal(frame_rows(feed(DG5Parser(), faulted + packet)), counts[[0, 0]])


def test_end_of_stream_accounts_for_every_byte(counts):
    parser = DG5Parser()
    parser.receive_data(encode_packets(counts)[:-10])
    parser.receive_data(b"")
    assert parser.counters.bytes_pending == 0
    assert parser.bytes_in == parser.bytes_consumed + parser.bytes_dropped


def test_batch_equals_incremental(counts, feed, frame_rows):
    data = b"junk" + encode_packets(counts[:4]) + encode_info() + encode_packets(counts[4:])[3:]
    batch, extras = parse_dg5_stream(data)
    parser = DG5Parser()
    events = feed(parser, data, 1) + feed(parser, b"")
    np.testing.assert_array_equal(batch, frame_rows(events))
    assert extras.counters == parser.counters
    assert extras.timestamp is None and extras.status is None
    assert [position for position, _ in extras.events] == [4]


def test_encoders_refuse_what_does_not_fit():
    with pytest.raises(ValueError, match="0..4095"):
        encode_packets([[4096] * 16])
    with pytest.raises(ValueError, match="16 values"):
        encode_packets([[1] * 15])
    with pytest.raises(ValueError, match="128"):
        encode_info(version=(200, 0))
