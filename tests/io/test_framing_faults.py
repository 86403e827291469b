"""Property tests: the parsers under random framing faults (the fault model of the docs page "Serial protocols").

Valid streams get at most one random framing fault per record. Three
invariants must hold for every stream, fed whole, a byte at a time and in
random chunks:

1. every frame handed out is a record that was sent, in order;
2. bytes in == bytes consumed + bytes dropped;
3. the records lost are exactly the records the faults damaged.

Each record carries its own number in two sensors, so that a frame names
the record it claims to be and a wrong one shows.
"""

import numpy as np
from hypothesis import given, strategies as st
from hypothesis.extra.numpy import arrays

from glove_estimators.io import (
    CyberGloveParser, DG5Parser, Frames, apply_framing_fault, encode_echo, encode_info, encode_packets,
    encode_query_reply, encode_records,
)
from glove_estimators.io.protocols import _cyberglove, _dg5

# Bytes that mean something to the framing: leads, query and error marks,
# header and trailer values, the smallest and largest counts.
CYBERGLOVE_SPECIAL = [ord(c) for c in "GS?eTgD"] + [1, 2, 3, 254]
DG5_SPECIAL_LOW = [ord(c) for c in "<>DI"] + [0, 127, 128, 255]


@st.composite
def framing_faults(draw, n_records):
    """Per record, None or (kind, position seed, inserted byte)."""
    fault = st.tuples(st.sampled_from(["insert", "drop", "duplicate"]), st.integers(0, 10_000),
                      st.one_of(st.sampled_from([0, ord("G"), ord("S"), ord("<"), ord(">")]),
                                st.integers(0, 255)))
    return draw(st.lists(st.one_of(st.none(), st.none(), fault), min_size=n_records, max_size=n_records))


def corrupt(records, faults, survives):
    """Apply the faults; return the stream and the numbers of the damaged records."""
    stream, damaged = [], set()
    for number, (record, fault) in enumerate(zip(records, faults)):
        if fault is not None:
            kind, seed, byte = fault
            low = 1 if kind == "insert" else 0
            faulted = apply_framing_fault(record, kind, low + seed % (len(record) - low), byte)
            if not survives(record, faulted):
                damaged.add(number)
            record = faulted
        stream.append(record)
    return stream, damaged


def chunked(data, sizes):
    out, start, i = [], 0, 0
    while start < len(data):
        out.append(data[start:start + sizes[i % len(sizes)]])
        start += sizes[i % len(sizes)]
        i += 1
    return out


def run(parser_factory, pieces):
    parser = parser_factory()
    for piece in pieces:
        parser.receive_data(piece)
    parser.receive_data(b"")
    return [e for e in parser.events() if isinstance(e, Frames)], parser.counters


def concatenated(frames, field, width=0):
    parts = [getattr(f, field) for f in frames]
    if parts and parts[0] is None:
        return None
    return np.concatenate(parts) if parts else np.empty((0, width) if field == "counts" else 0, np.int64)


def check_invariants(parser_factory, wire, chunk_sizes, sent, damaged, numbers_of):
    """Check the three invariants for three ways of feeding ``wire``; return the frames."""
    outcomes = []
    for pieces in ([wire], [wire[i:i + 1] for i in range(len(wire))], chunked(wire, chunk_sizes)):
        frames, counters = run(parser_factory, pieces)
        counts = concatenated(frames, "counts", sent.shape[1])
        numbers = numbers_of(counts)
        # 1. every frame was sent, values and all, and in order
        assert numbers == sorted(set(numbers)) and all(0 <= n < len(sent) for n in numbers)
        np.testing.assert_array_equal(counts, sent[numbers].reshape(counts.shape))
        # 2. every byte accounted for
        assert counters.bytes_in == len(wire) == counters.bytes_consumed + counters.bytes_dropped
        assert counters.records_ok == len(counts)
        # 3. lost exactly the damaged records
        assert set(range(len(sent))) - set(numbers) == damaged
        outcomes.append((frames, counters))
    reference_frames, reference_counters = outcomes[0]
    for frames, counters in outcomes[1:]:  # whole, byte-wise and chunked feeding agree exactly
        assert counters == reference_counters
        for field in ("counts", "sample_index", "timestamp", "status"):
            expected, got = concatenated(reference_frames, field), concatenated(frames, field)
            assert (expected is None and got is None) or np.array_equal(expected, got)
    return reference_frames


@given(data=st.data(), n_sensors=st.sampled_from([18, 22]), timestamp=st.booleans(), status=st.booleans(),
       n_records=st.integers(1, 25), chunk_sizes=st.lists(st.integers(1, 60), min_size=1, max_size=5))
def test_cyberglove_parser_under_framing_faults(data, n_sensors, timestamp, status, n_records, chunk_sizes):
    sensor_byte = st.one_of(st.sampled_from(CYBERGLOVE_SPECIAL), st.integers(1, 254))
    counts = data.draw(arrays(np.int64, (n_records, n_sensors), elements=sensor_byte))
    counts[:, -2] = np.arange(n_records) // 254 + 1  # the record's number, in its last two sensors
    counts[:, -1] = np.arange(n_records) % 254 + 1
    ticks = data.draw(st.lists(st.sampled_from([0, 1, 256, 2**32 - 1]) | st.integers(0, 2**32 - 1),
                               min_size=n_records, max_size=n_records))
    status_bytes = data.draw(st.lists(st.integers(1, 255), min_size=n_records, max_size=n_records))
    leads = data.draw(st.lists(st.sampled_from([b"G", b"S"]), min_size=n_records, max_size=n_records))
    records = [encode_records(counts[i], leads[i], [ticks[i]] if timestamp else None,
                              status_bytes[i] if status else None) for i in range(n_records)]
    faults = data.draw(framing_faults(n_records))
    stream, damaged = corrupt(records, faults, _cyberglove.record_survives)
    # Intact replies between records must not disturb the framing either.
    replies = [b"", encode_query_reply("R", 0), encode_query_reply("S", n_sensors),
               encode_query_reply("i", "info"), encode_echo("T")]
    between = data.draw(st.lists(st.sampled_from(range(len(replies))), min_size=n_records, max_size=n_records))
    wire = b"".join(replies[b] + record for b, record in zip(between, stream))

    def numbers_of(rows):
        return [(int(r[-2]) - 1) * 254 + int(r[-1]) - 1 for r in rows]

    frames = check_invariants(lambda: CyberGloveParser(n_sensors, timestamp=timestamp, status=status),
                              wire, chunk_sizes, counts, damaged, numbers_of)
    numbers = numbers_of(concatenated(frames, "counts", n_sensors))
    # the timestamps and status bytes handed out are the ones sent
    if timestamp:
        assert concatenated(frames, "timestamp").tolist() == [ticks[n] for n in numbers]
    if status:
        assert concatenated(frames, "status").tolist() == [status_bytes[n] for n in numbers]


@given(data=st.data(), n_records=st.integers(1, 20),
       chunk_sizes=st.lists(st.integers(1, 80), min_size=1, max_size=5))
def test_dg5_parser_under_framing_faults(data, n_records, chunk_sizes):
    value = st.one_of(st.sampled_from(DG5_SPECIAL_LOW), st.integers(0, 4095),
                      st.sampled_from(DG5_SPECIAL_LOW).map(lambda low: 0x0F00 | low))
    counts = data.draw(arrays(np.int64, (n_records, 16), elements=value))
    counts[:, -1] = np.arange(n_records)  # the record's number
    records = [encode_packets(row) for row in counts]
    faults = data.draw(framing_faults(n_records))
    stream, damaged = corrupt(records, faults, _dg5.record_survives)
    infos = data.draw(st.lists(st.booleans(), min_size=n_records, max_size=n_records))
    wire = b"".join((encode_info(right_handed=i % 2 == 0) if info else b"") + record
                    for i, (info, record) in enumerate(zip(infos, stream)))
    check_invariants(DG5Parser, wire, chunk_sizes, counts, damaged, lambda rows: [int(r[-1]) for r in rows])
