"""The PATRIOT driver against the emulator over a real pseudo-terminal (pyserial on the slave)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest
import serial
from helpers import wait_for

from vrcatch_web.inputs.base import HandSample, open_input
from vrcatch_web.inputs.emulator import PatriotEmulator, default_hand_motion
from vrcatch_web.inputs.patriot import PatriotRecord, PatriotTracker


def tracker_for(port: str, **kwargs) -> PatriotTracker:
    kwargs.setdefault("lost_timeout", 0.5)
    kwargs.setdefault("backoff", (0.05, 0.2))
    return PatriotTracker(port, **kwargs)


@pytest.mark.parametrize("output_format", ["binary", "ascii"])
def test_configuration_exchange_and_records(emulator: PatriotEmulator, output_format) -> None:
    tracker = tracker_for(emulator.path, output_format=output_format, hemisphere=(0, 0, 1))
    with tracker:
        wait_for(lambda: b"C" in emulator.commands)
        sent = list(emulator.commands)
        # stop output, warm reset, then units, hemisphere, item list, format, a poll, continuous
        assert sent[:2] == [b"P", b"^Y"]
        assert sent[2:6] == [
            b"U1",
            b"H*,0,0,1",
            b"O*,2,7,9,10,1",
            b"F1" if output_format == "binary" else b"F0",
        ]
        assert sent[6:8] == [b"P", b"C"]
        assert emulator.output_format == output_format and emulator.units == "cm"
        np.testing.assert_allclose(emulator.hemisphere[1], [0, 0, 1])
        wait_for(lambda: tracker.stats().records > 20)
        # the newest record is fresh: one received after this moment arrives
        asked = time.monotonic()
        wait_for(lambda: tracker.latest()[1].receive_time >= asked, what="a record after now")
        record = tracker.latest()[1]
        # the emulator flips signs into the +Z hemisphere; |p| is the trajectory's
        assert record.position[2] >= 0
        expected_norm = np.linalg.norm(default_hand_motion(0.0))
        assert 0.2 < np.linalg.norm(record.position) < expected_norm + 0.5
        np.testing.assert_allclose(record.orientation @ record.orientation.T, np.eye(3), atol=1e-4)
        assert record.frame_count > 0
        # the rate over the last second's arrivals (a loaded machine can bunch them up)
        wait_for(lambda: 60 < tracker.stats().rate_hz < 180, what="the rate near 120 Hz")
        stats = tracker.stats()
        assert stats.state == "connected" and stats.resyncs == 0 and stats.rejected == 0
    assert tracker.stats().state == "stopped"
    wait_for(lambda: emulator.continuous is False)  # stop() sends P: output ends


def test_two_stations_and_the_button(emulator: PatriotEmulator) -> None:
    emulator.stop()
    emu = PatriotEmulator(reset_delay=0.1, stations=2, rate=120.0)
    emu.start()
    try:
        device = open_input(f"patriot:{emu.path},button=hold", lost_timeout=0.5)
        device.connect()
        try:
            wait_for(lambda: set(device.tracker.latest()) == {1, 2})
            assert device.tracker.stats().stations == (1, 2)
            latest = device.tracker.latest()
            offset = latest[2].position - latest[1].position
            assert np.linalg.norm(offset) < 0.1  # the glove sensor rides on the hand
            sample = device.read()
            assert isinstance(sample, HandSample) and sample.frame == "tracker"
            assert sample.grip_closed is False
            emu.press()
            wait_for(lambda: device.read().grip_closed)
            emu.release()
            wait_for(lambda: not device.read().grip_closed)
            wait_for(lambda: device.status().rate_hz > 50, what="the rate near 120 Hz")
            asked = time.monotonic()  # the newest sample is fresh: one arrives after this
            wait_for(lambda: device.read().timestamp >= asked, what="a sample after now")
            assert device.status().connected
        finally:
            device.disconnect()
    finally:
        emu.stop()


def click(emulator: PatriotEmulator) -> None:
    """A short click: the button down for at least one whole frame the emulator sends."""
    frames = emulator.frames_sent
    emulator.press()
    wait_for(lambda: emulator.frames_sent >= frames + 2, what="frames with the button down")
    emulator.release()


def test_toggle_button_counts_short_clicks(emulator: PatriotEmulator) -> None:
    device = open_input(f"patriot:{emulator.path},button=toggle,reset=0")
    device.connect()
    try:
        wait_for(lambda: device.read() is not None)
        assert device.read().grip_closed is False
        click(emulator)
        wait_for(lambda: device.read().grip_closed)
        records = device.tracker.stats().records  # records with the button up follow
        wait_for(lambda: device.tracker.stats().records > records + 10, what="10 more records")
        assert device.read().grip_closed  # stays closed after the release
        click(emulator)
        wait_for(lambda: not device.read().grip_closed)
    finally:
        device.disconnect()


@pytest.mark.parametrize("output_format", ["binary", "ascii"])
def test_garbage_truncation_nan_and_absurd_records(
    emulator: PatriotEmulator, output_format
) -> None:
    with tracker_for(emulator.path, output_format=output_format) as tracker:
        wait_for(lambda: tracker.stats().records > 5)
        seen = []
        tracker.on_record = lambda r: seen.append(r.position.copy())
        emulator.inject_garbage(200)
        wait_for(lambda: tracker.stats().resyncs >= 1)
        resyncs = tracker.stats().resyncs
        emulator.inject_truncated()
        wait_for(lambda: tracker.stats().resyncs > resyncs)
        emulator.inject_nan()
        wait_for(lambda: tracker.stats().rejected == 1)
        emulator.inject_absurd()
        wait_for(lambda: tracker.stats().rejected == 2)
        before = tracker.stats().records
        wait_for(lambda: tracker.stats().records > before + 10)  # and it keeps going
        assert seen and all(np.all(np.isfinite(p)) and np.linalg.norm(p) < 3 for p in seen)
        assert tracker.stats().state == "connected"


def test_stall_reports_lost_then_recovers(emulator: PatriotEmulator) -> None:
    with tracker_for(emulator.path) as tracker:
        wait_for(lambda: tracker.stats().records > 5)
        emulator.stall(1.0)
        # (the loss itself is counted: its state may be over before a busy test looks)
        wait_for(lambda: tracker.stats().losses == 1, what="the tracker to be lost")
        assert "tracker lost" in tracker.stats().loss_message
        assert emulator.path in tracker.stats().loss_message
        wait_for(lambda: tracker.stats().state == "connected")
        before = tracker.stats().records
        wait_for(lambda: tracker.stats().records > before + 5)
        assert tracker.stats().reconnects >= 1
        assert emulator.output_format == "binary"  # the configuration was sent again


def test_disconnect_and_restart_reconnect_through_the_link(tmp_path: Path) -> None:
    link = tmp_path / "patriot"
    emu = PatriotEmulator(reset_delay=0.1, rate=120.0, link=link)
    emu.start()
    try:
        with tracker_for(str(link)) as tracker:
            wait_for(lambda: tracker.stats().records > 5)
            emu.disconnect(reconnect_after=0.3)  # unplugged; a new pty appears, the link follows
            wait_for(lambda: tracker.stats().losses == 1, what="the tracker to be lost")
            wait_for(lambda: tracker.stats().state == "connected")
            assert os.readlink(link) == emu.path  # (the kernel may reuse the pts number)
            before = tracker.stats().records
            wait_for(lambda: tracker.stats().records > before + 5)

            # the emulator program is stopped and started again: a new process, a new pty
            emu.stop()
            wait_for(lambda: tracker.stats().losses == 2, what="the tracker to be lost again")
            emu = PatriotEmulator(reset_delay=0.1, rate=120.0, link=link)
            emu.start()
            wait_for(lambda: tracker.stats().state == "connected")
            before = tracker.stats().records
            wait_for(lambda: tracker.stats().records > before + 5)
            assert tracker.stats().reconnects >= 2
    finally:
        emu.stop()


def test_a_hang_up_while_configuring_is_a_connection_error_naming_the_port(
    emulator: PatriotEmulator,
) -> None:
    """The line hangs up just after the driver's first byte: pyserial then raises termios.error
    (neither OSError nor SerialException) from its buffer flush; start() says which port."""
    emulator.hang_up_on(b"P", reconnect_after=None)
    tracker = tracker_for(emulator.path, reset=False)
    with pytest.raises(ConnectionError, match=f"PATRIOT on {emulator.path}: link failed"):
        tracker.start()
    # the emulator's thread counts its hang-up; the driver may see the line drop first (a
    # busy machine: it failed CI asserted at once)
    wait_for(lambda: emulator.disconnects == 1, what="the emulator's hang-up")
    assert tracker.stats().state == "stopped"


def test_a_hang_up_during_a_reconnect_is_retried_until_the_unit_is_back(tmp_path: Path) -> None:
    """The unit hangs up while the reconnecting driver configures it, and comes back on a new
    pty: the reader thread survives the termios.error, keeps retrying and reconnects."""
    link = tmp_path / "patriot"
    emu = PatriotEmulator(reset_delay=0.1, rate=120.0, link=link)
    emu.start()
    try:
        with tracker_for(str(link)) as tracker:
            wait_for(lambda: tracker.stats().records > 5)
            emu.hang_up_on(b"P", reconnect_after=0.3)  # the reconnect's first byte is a P
            emu.stall_stream(1.0)  # the watchdog fires and the driver reconnects
            wait_for(lambda: tracker.stats().losses == 1, what="the stall to be noticed")
            wait_for(lambda: emu.disconnects == 1, what="the hang-up")
            wait_for(lambda: tracker.stats().reconnects >= 1, what="a reconnect")
            before = tracker.stats().records
            wait_for(lambda: tracker.stats().records > before + 5, what="records again")
            assert tracker.stats().state == "connected"
    finally:
        emu.stop()


def test_an_on_record_callback_that_raises_does_not_stop_the_reader(
    emulator: PatriotEmulator, caplog: pytest.LogCaptureFixture
) -> None:
    calls: list[int] = []

    def callback(record: PatriotRecord) -> None:
        calls.append(record.frame_count)
        if len(calls) == 10:
            raise RuntimeError("a bug in a consumer")

    with tracker_for(emulator.path, on_record=callback) as tracker:
        wait_for(lambda: len(calls) > 30, what="records after the failing callback")
        stats = tracker.stats()
        assert stats.state == "connected" and stats.callback_errors == 1
        assert stats.records >= len(calls)
    assert "on_record callback failed" in caplog.text and "a bug in a consumer" in caplog.text


def test_power_cycle_on_the_same_pty(emulator: PatriotEmulator) -> None:
    with tracker_for(emulator.path) as tracker:
        wait_for(lambda: tracker.stats().records > 5)
        emulator.power_cycle()  # configuration lost: ASCII, inches, not continuous
        wait_for(lambda: tracker.stats().losses == 1, what="the tracker to be lost")
        wait_for(lambda: tracker.stats().state == "connected")
        wait_for(lambda: emulator.units == "cm" and emulator.continuous)


def test_port_missing_is_named(tmp_path: Path) -> None:
    port = str(tmp_path / "ttyUSB9")
    with pytest.raises(ConnectionError, match=f"{port} does not exist"):
        PatriotTracker(port).start()


def test_port_busy_is_named(emulator: PatriotEmulator) -> None:
    holder = serial.Serial(emulator.path, exclusive=True)
    try:
        with pytest.raises(ConnectionError, match=f"{emulator.path} is busy"):
            PatriotTracker(emulator.path).start()
    finally:
        holder.close()


def test_port_not_permitted_is_named(tmp_path: Path) -> None:
    if os.geteuid() == 0:
        pytest.skip("root can open anything")
    port = tmp_path / "ttyS7"
    port.write_bytes(b"")
    port.chmod(0)
    with pytest.raises(
        ConnectionError, match=rf"permission denied opening PATRIOT port {port}.*dialout"
    ):
        PatriotTracker(str(port)).start()


def test_silent_port_is_named() -> None:
    # a pty nobody answers on: the warm reset never prints a banner
    master, slave = os.openpty()
    try:
        path = os.ttyname(slave)
        with pytest.raises(ConnectionError, match=f"{path}: no 'Patriot Ready!' banner"):
            PatriotTracker(path, reset_timeout=0.3).start()
    finally:
        os.close(master)
        os.close(slave)


def test_spec_options_are_validated() -> None:
    with pytest.raises(ValueError, match="unknown option 'speed'"):
        open_input("patriot:/dev/ttyUSB0,speed=9600")
    with pytest.raises(ValueError, match="expected patriot:PORT"):
        open_input("patriot:")
    with pytest.raises(ValueError, match="baudrate 1234"):
        open_input("patriot:/dev/ttyUSB0,baud=1234")
    device = open_input("patriot:/dev/ttyUSB0,baud=9600,format=ascii,hemisphere=+z,station=2")
    assert device.tracker.baudrate == 9600 and device.tracker.output_format == "ascii"
    assert device.tracker.hemisphere == (0, 0, 1) and device.hand_station == 2
    for spec, said in (
        ("patriot: ", "expected patriot:PORT"),
        ("patriot:/dev/ttyUSB0?baud=9600", "options follow the port after commas"),
        ("patriot:/dev/ttyUSB0,baud=9600,baud=115200", "option 'baud' is given twice"),
    ):
        with pytest.raises(ValueError, match=said):
            open_input(spec)


def test_spec_options_are_stripped_and_numbers_are_ascii() -> None:
    """Spaces around options are stripped as in the other schemes' specs; ``str.isdigit``
    took Arabic-Indic digits for a baud rate."""
    device = open_input("patriot: /dev/ttyUSB0, baud=9600 , format = ascii")
    assert device.tracker.port == "/dev/ttyUSB0" and device.tracker.baudrate == 9600
    assert device.tracker.output_format == "ascii"
    with pytest.raises(ValueError, match="baud must be a number, got '\u0661"):
        open_input("patriot:/dev/ttyUSB0,baud=\u0661\u0669\u0662\u0660\u0660")
    with pytest.raises(ValueError, match="option 'baud' is given twice"):
        open_input("patriot:/dev/ttyUSB0,baud=9600, baud=9600")


def test_the_hand_station_is_never_taken_from_another_sensor(emulator: PatriotEmulator) -> None:
    """With one sensor on station 1, ``station=2`` gives no hand sample (it used to drive the
    arm from station 1's sensor without a word) and the status says what is missing."""
    device = open_input(f"patriot:{emulator.path},station=2,reset=0", lost_timeout=0.5)
    device.connect()
    try:
        wait_for(lambda: 1 in device.tracker.latest(), what="station 1's records")
        assert device.read() is None
        assert "no record from station 2, the hand's (the tracker sends station 1)" in (
            device.status().message
        )
    finally:
        device.disconnect()


def test_a_stalled_stream_says_stalled_until_it_resumes_not_after_a_reconnect_poll(
    emulator: PatriotEmulator,
) -> None:
    with tracker_for(emulator.path) as tracker:
        wait_for(lambda: tracker.stats().records > 5)
        emulator.stall_stream(600.0)  # the stream hangs; the unit still answers a poll
        wait_for(lambda: tracker.stats().losses == 1, what="the stall to be noticed")
        # reconnected (its poll answered with a record) while the stream is still stalled
        wait_for(lambda: tracker.stats().reconnects >= 2, what="two reconnects")
        stats = tracker.stats()
        assert stats.state == "stalled" and "stalled" in stats.message
        assert not open_input_status_connected(tracker)
        emulator.stall_stream(0.0)  # the stream resumes
        wait_for(lambda: tracker.stats().state == "connected", what="the stream to resume")
        before = tracker.stats().records
        wait_for(lambda: tracker.stats().records > before + 5)
        assert tracker.stats().losses == 1  # one stall, however many reconnects it took


def open_input_status_connected(tracker: PatriotTracker) -> bool:
    """What the panel shows as connected for this tracker (PatriotInput.status)."""
    from vrcatch_web.inputs.patriot import PatriotInput

    device = PatriotInput("patriot:test", tracker.port)
    device.tracker = tracker
    return device.status().connected
