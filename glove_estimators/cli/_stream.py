"""``glove-calibrate stream``: calibrated angles from a live glove, to a terminal, a file or UDP."""

from __future__ import annotations

import socket
import sys

import numpy as np

from .._persistence import load
from ..io import stream_calibrated
from ._commands import CommandError, log
from ._record import open_glove


class UdpSink:
    """One datagram per frame: the CSV line of that frame, for a VR engine or a robot."""

    def __init__(self, target: str):
        host, _, port = target.rpartition(":")
        if not host or not port.isdigit():
            raise CommandError(f"--udp takes HOST:PORT, e.g. 127.0.0.1:9000; got {target!r}")
        self.address = (host, int(port))
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    def write(self, line: str):
        self.socket.sendto(line.encode("ascii"), self.address)

    def close(self):
        self.socket.close()


class TextSink:
    def __init__(self, handle, close_it):
        self.handle, self.close_it = handle, close_it

    def write(self, line: str):
        self.handle.write(line + "\n")

    def close(self):
        self.handle.flush()
        if self.close_it:
            self.handle.close()


def command_stream(args):
    pipeline = load(args.calibration)
    if args.udp:
        sink = UdpSink(args.udp)
    elif args.output:
        sink = TextSink(open(args.output, "w", encoding="ascii"), close_it=True)
    else:
        sink = TextSink(sys.stdout, close_it=False)
    sent = 0
    try:
        with open_glove(args.port, args.emulate, args.layout, args.seed, args.time_scale, (), 25.0,
                        args.rate) as (source, perform):
            if perform is not None:
                from ..io import MotionStep

                perform(MotionStep("free", 1))
            if not args.udp:
                sink.write(",".join(["host_time", *map(str, pipeline.get_feature_names_out())]))
            log(f"streaming {args.units} from {source.layout.model}; Ctrl-C stops")
            for chunk in stream_calibrated(source, pipeline):
                values = np.deg2rad(chunk.to_numpy()) if args.units == "rad" else chunk.to_numpy()
                for time, row in zip(chunk.index, values, strict=True):
                    sink.write(f"{time:.6f}," + ",".join(f"{v:.4f}" for v in row))
                    sent += 1
                    if args.frames and sent >= args.frames:
                        raise StopIteration
    except (KeyboardInterrupt, StopIteration):
        pass
    finally:
        sink.close()
    log(f"stopped after {sent} frames")
    return 0
