"""The glove side of the host commands: the decoders read back what the host encoders write, split anywhere."""

import pytest

from glove_estimators.io.protocols import (
    STOP_STREAMING, STOP_USB_STREAMING, HostCommand, UsbCommand, decode_host_commands, decode_usb_commands,
    filter_command, period_command, query_command, sample_period_command, status_command, timestamp_command,
    transmit_info_command, usb_open_commands,
)


def decode_in_pieces(decode, data, split):
    commands, rest = decode(data[:split])
    more, rest = decode(rest + data[split:])
    return commands + more, rest


CYBERGLOVE = (STOP_STREAMING + query_command("S") + period_command(100) + timestamp_command(True)
              + status_command(False) + b"G" + b"S" + b"X")
CYBERGLOVE_COMMANDS = [HostCommand("\x03"), HostCommand("?", b"S"), HostCommand("T", period_command(100)[1:]),
                       HostCommand("D", b"\x01"), HostCommand("U", b"\x00"), HostCommand("G"), HostCommand("S"),
                       HostCommand("X", known=False)]
USB = (usb_open_commands(interrupt_first=True) + sample_period_command(1152, 1) + transmit_info_command(False)
       + filter_command(True) + b"Z" + STOP_USB_STREAMING)
USB_COMMANDS = [UsbCommand("stop"), UsbCommand("enable"), UsbCommand("start"), UsbCommand("period", (1152, 1)),
                UsbCommand("transmit_info", (0,)), UsbCommand("filter", (1,)), UsbCommand("unknown", (ord("Z"),)),
                UsbCommand("stop")]


@pytest.mark.parametrize("split", range(len(CYBERGLOVE) + 1))
def test_cyberglove_commands_split_anywhere(split):
    assert decode_in_pieces(decode_host_commands, CYBERGLOVE, split) == (CYBERGLOVE_COMMANDS, b"")


@pytest.mark.parametrize("split", range(len(USB) + 1))
def test_usb_commands_split_anywhere(split):
    assert decode_in_pieces(decode_usb_commands, USB, split) == (USB_COMMANDS, b"")


def test_a_usb_command_line_without_its_return_is_garbage_once_too_long():
    commands, rest = decode_usb_commands(b"t 1152" + b" " * 40)
    assert commands[0] == UsbCommand("unknown", (ord("t"),)) and rest == b""
    assert decode_usb_commands(b"t 12 x\r") == ([UsbCommand("unknown", (ord("t"),))] + [
        UsbCommand("unknown", (byte,)) for byte in b" 12 x\r"], b"")
