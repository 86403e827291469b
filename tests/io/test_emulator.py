"""The glove emulator over a real pty (and socket://), read with plain pyserial and the parsers."""

import time

import numpy as np
import pytest
import serial

from glove_estimators import CYBERGLOVE_18
from glove_estimators.io import (
    CommandEcho, CyberGloveParser, DG5Parser, FaultConfig, Frames, GloveEmulator, GloveErrorReply, Info,
    QueryReply, apply_framing_fault, frame_numbers, numbered_frames,
)
from glove_estimators.io.protocols import period_command, status_command, timestamp_command


def open_port(glove, baudrate=115200):
    return serial.serial_for_url(glove.url, baudrate=baudrate, timeout=1)


def events_after(port, parser, command, n_events, timeout=5.0):
    """Send ``command`` and collect ``n_events`` parser events (frame blocks split into frames)."""
    port.write(command)
    events, deadline = [], time.monotonic() + timeout
    while len(events) < n_events and time.monotonic() < deadline:
        parser.receive_data(port.read(port.in_waiting or 1))
        for event in parser.events():
            events.extend([event] if not isinstance(event, Frames) else
                          [Frames(event.counts[i:i + 1], event.sample_index[i:i + 1],
                                  None if event.timestamp is None else event.timestamp[i:i + 1],
                                  None if event.status is None else event.status[i:i + 1])
                           for i in range(len(event))])
    return events


def timestamped_parser(port, n_sensors):
    """Switch the glove's timestamp on; return a parser that reads it."""
    parser = CyberGloveParser(n_sensors)
    assert events_after(port, parser, timestamp_command(True), 1) == [CommandEcho("D")]
    parser.configure(timestamp=True)
    return parser


@pytest.mark.parametrize("layout, n_sensors", [("cyberglove_18", 18), ("cyberglove_22", 22)])
def test_answers_queries(emulator, layout, n_sensors):
    glove = emulator(layout)
    with open_port(glove) as port:
        events = events_after(port, CyberGloveParser(n_sensors), b"?S?R?i?V?Z", 5)
    assert events[:2] == [QueryReply("S", n_sensors), QueryReply("R", 1)]
    assert "emulator" in events[2].value and "emulator" in events[3].value
    assert events[4] == GloveErrorReply("?Z", "?")


def test_left_glove_answers_r_zero(emulator):
    glove = emulator(CYBERGLOVE_18.with_handedness("left"))
    with open_port(glove) as port:
        assert events_after(port, CyberGloveParser(18), b"?R", 1) == [QueryReply("R", 0)]


def test_set_commands_are_echoed_and_change_the_records(emulator):
    glove = emulator("cyberglove_18", frames=numbered_frames(50, "cyberglove_18"))
    with open_port(glove) as port:
        parser = CyberGloveParser(18)
        command = period_command(200) + timestamp_command(True) + status_command(True)
        assert events_after(port, parser, command, 3) == [CommandEcho("T"), CommandEcho("D"), CommandEcho("U")]
        assert glove.period == pytest.approx(1 / 200, abs=1e-5)
        parser.configure(timestamp=True, status=True)
        (frame,) = events_after(port, parser, b"G", 1)
    assert frame.status.tolist() == [1]
    assert frame_numbers(frame.counts, "cyberglove_18").tolist() == [0]


def test_refuses_a_rate_the_line_cannot_carry(emulator):
    glove = emulator("cyberglove_22")
    with open_port(glove) as port:
        assert events_after(port, CyberGloveParser(22), period_command(1000), 1) == [GloveErrorReply("T", "s")]
    assert glove.period == pytest.approx(0.01)
    with pytest.raises(ValueError, match="faster than 115200 baud"):
        GloveEmulator("cyberglove_22", rate_hz=500)


def test_unknown_command_and_unplugged_glove(emulator):
    glove = emulator("cyberglove_18")
    with open_port(glove) as port:
        parser = CyberGloveParser(18)
        assert events_after(port, parser, b"X", 1) == [GloveErrorReply("X", "?")]
        glove.unplug()
        assert events_after(port, parser, b"GS", 2) == [GloveErrorReply("G", "g"), GloveErrorReply("S", "g")]
        port.write(b"\x03")
        glove.plug_in()
        assert isinstance(events_after(port, parser, b"G", 1)[0], Frames)


def test_streams_until_control_c(emulator):
    glove = emulator("cyberglove_22", frames=numbered_frames(10_000))
    with open_port(glove) as port:
        parser = CyberGloveParser(22)
        frames = events_after(port, parser, b"S", 20)
        assert glove.streaming
        port.write(b"\x03")
        time.sleep(0.05)
        assert not glove.streaming
        numbers = frame_numbers(np.concatenate([f.counts for f in frames]))
        assert len(numbers) >= 20 and numbers.tolist() == list(range(len(numbers)))


def test_stream_rate_and_glove_clock_follow_the_period(emulator):
    glove = emulator("cyberglove_18", rate_hz=250)
    with open_port(glove) as port:
        frames = events_after(port, timestamped_parser(port, 18), b"S", 50)
    ticks = np.concatenate([f.timestamp for f in frames]).astype(np.int64)
    # Simulated microseconds: one sample period (4000 us) apart, within rounding.
    np.testing.assert_allclose(np.diff(ticks), 4000, atol=1)


@pytest.mark.parametrize("socket", [False, True])
def test_pacing_never_beats_the_baud_rate(emulator, socket, time_scale):
    # An upper bound only: a slow machine delivers less, never more.
    glove = emulator("cyberglove_22", rate_hz=480, socket=socket)
    with serial.serial_for_url(glove.url, timeout=0.05) as port:
        port.write(b"S")
        start, received = time.monotonic(), 0
        while time.monotonic() - start < 0.5:
            received += len(port.read(4096))
        elapsed = time.monotonic() - start
    byte_rate = 115200 / 10 * time_scale
    # at most a 10 ms catch-up burst and one record beyond the wire's capacity
    assert 0 < received <= byte_rate * (elapsed + 0.010) + 24


def test_stall_freezes_the_glove_clock(emulator, time_scale):
    glove = emulator("cyberglove_18", rate_hz=100)
    with open_port(glove) as port:
        parser = timestamped_parser(port, 18)
        frames = events_after(port, parser, b"S", 5)
        glove.stall(0.3)
        frames += events_after(port, parser, b"", 10)
    ticks = np.concatenate([f.timestamp for f in frames]).astype(np.int64)
    # No sample was taken during the stall: 0.3 wall s = 3 simulated s.
    assert np.diff(ticks).max() >= 0.3 * time_scale * 1e6 - 10_000


def test_hang_up_ends_the_line(emulator):
    glove = emulator("cyberglove_18")
    with open_port(glove) as port:
        glove.hang_up()
        with pytest.raises(serial.SerialException):
            port.read(10)


def test_dg5_streams_unasked_with_info_packets(emulator):
    glove = emulator("5dt_16", frames=numbered_frames(1000, "5dt_16"), info_interval=0.2)
    with open_port(glove, 19200) as port:
        events = events_after(port, DG5Parser(), b"", 30)
    infos = [e for e in events if isinstance(e, Info)]
    frames = [e for e in events if isinstance(e, Frames)]
    assert infos and all(info.right_handed for info in infos)
    numbers = frame_numbers(np.concatenate([f.counts for f in frames]), "5dt_16")
    assert (numbers >= 0).all() and (np.diff(numbers) == 1).all()


def test_framing_faults_lose_exactly_the_logged_records(emulator):
    faults = FaultConfig(insert_rate=0.02, drop_rate=0.02, duplicate_rate=0.02)
    glove = emulator("cyberglove_22", frames=numbered_frames(50_000), rate_hz=480, faults=faults, seed=3)
    with open_port(glove) as port:
        parser = CyberGloveParser(22)
        frames = [e for e in events_after(port, parser, b"S", 3000) if isinstance(e, Frames)]
    numbers = frame_numbers(np.concatenate([f.counts for f in frames]))
    assert (numbers >= 0).all()  # no frame that was not sent
    received = set(numbers.tolist())
    span = set(range(min(received), max(received) + 1))
    damaged = glove.damaged_sequences() & span
    assert len(damaged) > 50
    assert span - received == damaged
    assert {e.kind for e in glove.fault_log} == {"insert", "drop", "duplicate"}


def test_emulator_validates_its_frames():
    with pytest.raises(ValueError, match="1..254"):
        GloveEmulator("cyberglove_18", frames=np.zeros((3, 18)))
    with pytest.raises(ValueError, match="shape"):
        GloveEmulator("cyberglove_18", frames=np.ones((3, 22)))
    with pytest.raises(ValueError, match="error replies"):
        GloveEmulator("5dt_16", faults=FaultConfig(error_rate=0.1))
    with pytest.raises(ValueError, match="add up"):
        FaultConfig(insert_rate=0.7, drop_rate=0.7)


def test_frames_from_a_dataframe_are_reordered_by_name(emulator):
    import pandas as pd

    frames = numbered_frames(5, "cyberglove_18")
    table = pd.DataFrame(frames, columns=CYBERGLOVE_18.names).iloc[:, ::-1]
    glove = emulator("cyberglove_18", frames=table)
    with open_port(glove) as port:
        (frame,) = events_after(port, CyberGloveParser(18), b"G", 1)
    np.testing.assert_array_equal(frame.counts[0], frames[0])


def test_apply_framing_fault_keeps_inserts_inside_the_record():
    with pytest.raises(ValueError, match="inside"):
        apply_framing_fault(b"G1\0", "insert", 0, 5)
    with pytest.raises(ValueError, match="kind"):
        apply_framing_fault(b"G1\0", "flip", 1)


def test_emulator_in_a_child_process_forwards_controls_and_logs(emulator):
    faults = FaultConfig(drop_rate=0.05)
    glove = emulator("cyberglove_18", frames=numbered_frames(10_000, "cyberglove_18"), process=True,
                     faults=faults, seed=1, rate_hz=400)
    with open_port(glove) as port:
        parser = CyberGloveParser(18)
        frames = [e for e in events_after(port, parser, b"S", 200) if isinstance(e, Frames)]
        assert glove.streaming and glove.period == pytest.approx(1 / 400)
        got = frame_numbers(np.concatenate([f.counts for f in frames]), "cyberglove_18")
        span = set(range(got.min(), got.max() + 1))
        assert span - set(got.tolist()) == glove.damaged_sequences() & span
        assert all(event.kind == "drop" for event in glove.fault_log) and glove.sequences_issued > 200
        glove.set_frames(np.full((3, 18), 77))
        port.write(b"\x03")
        time.sleep(0.05)
        port.reset_input_buffer()
        replies = events_after(port, CyberGloveParser(18), b"G" * 10, 3)  # a few may be damaged
        assert len(replies) >= 3 and all((frame.counts == 77).all() for frame in replies)
        with pytest.raises(ValueError, match="1..254"):
            glove.set_frames(np.zeros((2, 18)))  # the child's error, raised here
        glove.hang_up()
        with pytest.raises(serial.SerialException):
            port.read(10)


def test_garbage_commands_get_bare_error_replies(emulator):
    glove = emulator("cyberglove_18")
    with open_port(glove) as port:
        events = events_after(port, CyberGloveParser(18), b"\xc8?\xe9\r", 3)
        assert events == [GloveErrorReply(None, "?")] * 3
        assert events_after(port, CyberGloveParser(18), b"?S", 1) == [QueryReply("S", 18)]  # still alive
