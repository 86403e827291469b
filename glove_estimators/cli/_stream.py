"""``glove-calibrate stream``: calibrated angles from a live glove, to a terminal, a file or UDP."""

from __future__ import annotations

import socket
import sys

import numpy as np

from .._persistence import load
from ..io import MotionStep, stream_calibrated
from ._commands import CommandError, check_output_file, log
from ._record import open_glove


class UdpSink:
    """One datagram per frame: the CSV line of that frame, for a VR engine or a robot.

    The host is resolved and the route checked when the sink opens, so a
    wrong address fails before the glove is opened. A receiver that is not
    listening (yet) is no error: UDP does not wait for one, and the sink
    counts the refusals the network reports.
    """

    def __init__(self, host: str, port: int):
        self.target = f"[{host}]:{port}" if ":" in host else f"{host}:{port}"
        try:
            found = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
        except (socket.gaierror, UnicodeError) as error:
            raise CommandError(f"--udp {self.target}: cannot resolve {host!r} ({getattr(error, 'strerror', error)}); "
                               f"give an IP address or a host name this machine knows") from None
        # IPv4 first: "localhost" often resolves to ::1 too, where a receiver bound to 0.0.0.0 never listens.
        family, kind, proto, _, address = next((info for info in found if info[0] == socket.AF_INET), found[0])
        self.socket = socket.socket(family, kind, proto)
        try:
            self.socket.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)  # a LAN broadcast address is a target too
            self.socket.connect(address)  # UDP sends nothing here; it picks the route, or says there is none
        except OSError as error:
            self.socket.close()
            raise CommandError(f"--udp {self.target}: cannot send there ({error.strerror or error}); check the "
                               f"address and this machine's network") from None
        self.refused = 0

    def write(self, line: str):
        try:
            self.socket.send(line.encode("ascii"))
        except ConnectionRefusedError:
            if not self.refused:
                log(f"nothing listens on {self.target} yet (the datagrams are refused); still sending")
            self.refused += 1
        except OSError as error:
            raise CommandError(f"--udp {self.target}: sending failed ({error.strerror or error}); check the "
                               f"network, then stream again") from None

    def close(self):
        self.socket.close()
        if self.refused:
            log(f"the network refused the datagrams to {self.target} {self.refused} times: nothing was listening there")


class TextSink:
    def __init__(self, handle, close_it):
        self.handle, self.close_it = handle, close_it

    def write(self, line: str):
        self.handle.write(line + "\n")

    def close(self):
        try:
            self.handle.flush()
        finally:
            if self.close_it:
                self.handle.close()


def command_stream(args):
    output = check_output_file(args.output) if args.output else None
    pipeline = load(args.calibration)
    if args.udp:
        sink = UdpSink(*args.udp)
    elif output:
        sink = TextSink(open(output, "w", encoding="ascii"), close_it=True)
    else:
        sink = TextSink(sys.stdout, close_it=False)
    sent = 0
    try:
        with open_glove(args.port, args.emulate, args.layout, args.seed, args.time_scale, (), 25.0,
                        args.rate) as (source, perform):
            if perform is not None:
                perform(MotionStep("free", 1))
            if not args.udp:
                sink.write(",".join(["host_time", *map(str, pipeline.get_feature_names_out())]))
            log(f"streaming {args.units} from {source.layout.model}; Ctrl-C stops")
            for chunk in stream_calibrated(source, pipeline):
                values = np.deg2rad(chunk.to_numpy()) if args.units == "rad" else chunk.to_numpy()
                for time, row in zip(chunk.index, values, strict=True):
                    sink.write(f"{time:.6f}," + ",".join(f"{v:.4f}" for v in row))
                    sent += 1
                    if sent == args.frames:
                        break
                if sent == args.frames:
                    break
    except KeyboardInterrupt:
        pass
    finally:
        sink.close()
    log(f"stopped after {sent} frames")
    return 0
