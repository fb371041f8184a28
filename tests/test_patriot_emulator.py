"""The PATRIOT emulator itself, spoken to over its pseudo-terminal with plain pyserial."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import serial
from helpers import WAIT

from vrcatch_web.inputs.emulator import PatriotEmulator
from vrcatch_web.inputs.patriot import ITEMS, record_size


@pytest.fixture
def port(emulator: PatriotEmulator) -> Iterator[serial.Serial]:
    """The host side of the emulator's pty, the power-on banner read."""
    # the timeout only ends a read whose answer never comes
    ser = serial.Serial(emulator.path, 115200, timeout=WAIT)
    try:
        assert ser.read_until(b"Ready!\r\n").endswith(b"Patriot Ready!\r\n")
        yield ser
    finally:
        ser.close()


def ascii_size(items: tuple[int, ...]) -> int:
    """Bytes of one ASCII station record (header and CR LF included) for any item list."""
    return 4 + sum(ITEMS[i].ascii_width for i in items)


@pytest.mark.parametrize("items", [(4, 1), (2, 2, 1), (2, 4, 1)])
def test_an_item_list_the_unit_takes_is_taken(
    emulator: PatriotEmulator, port: serial.Serial, items: tuple[int, ...]
) -> None:
    """``O1,4,1`` (no position) and ``O1,2,2,1`` (a quantity twice) are lists the unit takes;
    the emulator's thread used to die on them (its encoder refused what the driver refuses)."""
    port.write(b"O1," + ",".join(map(str, items)).encode() + b"\r" + b"P")
    record = port.read_until(b"\r\n")
    assert record.startswith(b"01  ") and len(record) == ascii_size(items)
    assert emulator.items[1] == items


@pytest.mark.parametrize("argument", [b"nan", b"inf", b"-inf", b"1e999", b"11", b"2.5", b"x"])
def test_an_item_list_the_unit_refuses_is_an_error_reply(
    emulator: PatriotEmulator, port: serial.Serial, argument: bytes
) -> None:
    port.write(b"O1," + argument + b",1\r")
    assert port.read_until(b"\r\n") == b"00 EInvalid Parameter\r\n"
    assert emulator.items[1] == (2, 4, 1)  # unchanged
    port.write(b"P")  # and the unit still answers, with the power-on list
    record = port.read_until(b"\r\n")
    assert record.startswith(b"01  ") and len(record) == record_size((2, 4, 1), "ascii")


@pytest.mark.parametrize("command", [b"H1,nan,0,0", b"H*,0,inf,0", b"B1,0,nan,0"])
def test_non_finite_parameters_are_refused(
    emulator: PatriotEmulator, port: serial.Serial, command: bytes
) -> None:
    port.write(command + b"\r")
    assert port.read_until(b"\r\n") == b"00 EInvalid Parameter\r\n"
    assert list(emulator.hemisphere[1]) == [1.0, 0.0, 0.0] and not emulator.boresight
