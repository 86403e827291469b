"""Serial I/O: glove protocol parsers, a glove emulator, serial sources, live calibration and its LSL outlet.

Lazy like the top level: the emulator (what a spawned glove process imports) and the protocols load without
the live calibration, and so without scikit-learn.
"""

from .._lazy import lazy_namespace

# Each public name and the module that defines it, in the order the API page lists them.
_EXPORTS = {
    "LiveCalibrator": "_live",
    "MotionStep": "_live",
    "record_session": "_live",
    "stream_calibrated": "_live",
    "stream_to_lsl": "_lsl",
    "quiet_liblsl_info": "_lsl",
    "CyberGlove3Source": "_source",
    "CyberGloveSource": "_source",
    "DG5Source": "_source",
    "GlovePortError": "_ports",
    "find_glove_port": "_ports",
    "source_for_layout": "_source",
    "GloveCommandError": "_source",
    "GloveDisconnected": "_source",
    "GloveError": "_source",
    "GloveNoisyLine": "_source",
    "GloveNotPluggedIn": "_source",
    "GloveTimeout": "_source",
    "SourceCounters": "_source",
    "FaultConfig": "_emulator",
    "FaultEvent": "_emulator",
    "GloveEmulator": "_emulator",
    "apply_framing_fault": "_emulator",
    "frame_numbers": "_emulator",
    "numbered_frames": "_emulator",
    "CommandEcho": "protocols",
    "CyberGloveParser": "protocols",
    "DG5Parser": "protocols",
    "Frames": "protocols",
    "GloveErrorReply": "protocols",
    "Info": "protocols",
    "ParserCounters": "protocols",
    "QueryReply": "protocols",
    "StreamExtras": "protocols",
    "encode_echo": "protocols",
    "encode_error": "protocols",
    "encode_info": "protocols",
    "encode_packets": "protocols",
    "encode_query_reply": "protocols",
    "encode_records": "protocols",
    "parse_cyberglove_stream": "protocols",
    "parse_dg5_stream": "protocols",
}

__all__ = list(_EXPORTS)

__getattr__, __dir__ = lazy_namespace(__name__, _EXPORTS, ("protocols",))
