"""The PATRIOT emulator itself, spoken to over its pseudo-terminal with plain pyserial."""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterator
from pathlib import Path

import pytest
import serial
from helpers import WAIT

from vrcatch_web import cli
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


def test_a_link_over_a_file_or_in_a_missing_folder_is_refused(tmp_path: Path) -> None:
    notes = tmp_path / "notes.txt"
    notes.write_text("precious\n")
    with pytest.raises(ValueError, match=f"link {notes} exists and is not a symlink"):
        PatriotEmulator(link=notes)
    assert notes.read_text() == "precious\n"  # it used to be replaced, then deleted on stop
    with pytest.raises(ValueError, match=f"link {tmp_path} exists and is not a symlink"):
        PatriotEmulator(link=tmp_path)  # a folder, too
    missing = tmp_path / "no" / "such" / "patriot"
    with pytest.raises(ValueError, match=f"folder {missing.parent} does not exist"):
        PatriotEmulator(link=missing)


def test_a_link_another_emulator_took_over_is_left_to_it(tmp_path: Path) -> None:
    link = tmp_path / "patriot"
    first = PatriotEmulator(link=link)
    first.start()
    try:
        second = PatriotEmulator(link=link)  # restarted on the same path: re-points the link
        second.start()
        try:
            first.stop()
            assert os.readlink(link) == second.path
        finally:
            second.stop()
        assert not os.path.lexists(link)
    finally:
        first.stop()


@pytest.mark.parametrize(
    "where, said",
    [
        ("notes.txt", "exists and is not a symlink"),
        ("no/such/patriot", "does not exist"),
        ("x" * 300, "cannot create a pty and the link .*File name too long"),
    ],
)
def test_the_command_says_what_is_wrong_with_the_link(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], where: str, said: str
) -> None:
    (tmp_path / "notes.txt").write_text("precious\n")
    link = tmp_path / where
    assert cli.main(["patriot-emulator", "--link", str(link), "--reset-delay", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("patriot-emulator: ") and "Traceback" not in err
    assert re.search(said, err), err
    assert (tmp_path / "notes.txt").read_text() == "precious\n"


@pytest.mark.parametrize(
    "option, value, said",
    [
        ("reset_delay", math.nan, "reset_delay must be finite"),
        ("reset_delay", math.inf, "reset_delay must be finite"),
        ("reset_delay", -1.0, r"reset_delay must be in \[0, 60\] s, got -1.0"),
        ("reset_delay", 61.0, r"reset_delay must be in \[0, 60\] s"),
        ("rate", math.nan, "rate must be finite"),
        ("rate", math.inf, "rate must be finite"),
        ("rate", 0.5, r"rate must be in \[1, 1000\] Hz"),
    ],
)
def test_timing_options_must_be_finite_and_in_range(option: str, value: float, said: str) -> None:
    """A NaN reset delay was taken: after a Ctrl-Y the banner never came and the emulator
    ignored everything but another Ctrl-Y."""
    with pytest.raises(ValueError, match=said):
        PatriotEmulator(**{option: value})


@pytest.mark.parametrize(
    "argv, said",
    [
        (
            ["--reset-delay", "nan"],
            r"argument --reset-delay: must be a number in \[0, 60\], got 'nan'",
        ),
        (["--reset-delay", "inf"], "argument --reset-delay: must be a number in"),
        (["--reset-delay", "soon"], "argument --reset-delay: must be a number in"),
        (["--rate", "nan"], r"argument --rate: must be a number in \[1, 1000\], got 'nan'"),
        (["--rate", "1e9"], "argument --rate: must be a number in"),
    ],
)
def test_the_command_refuses_a_non_finite_timing_option(
    capsys: pytest.CaptureFixture[str], argv: list[str], said: str
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["patriot-emulator", *argv])
    assert exit_info.value.code == 2
    assert re.search(said, capsys.readouterr().err)


def test_the_command_and_the_emulator_agree_on_the_bounds() -> None:
    from vrcatch_web.commands import patriot_emulator
    from vrcatch_web.inputs import emulator

    assert patriot_emulator.MAX_RATE == emulator.MAX_RATE
    assert patriot_emulator.MAX_RESET_DELAY == emulator.MAX_RESET_DELAY
