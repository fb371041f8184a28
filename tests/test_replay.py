"""The replay input plays recorded hand and grip series back on the loop's clock."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from vrcatch_web.inputs.base import InputDevice, ObservesThrows, open_input
from vrcatch_web.inputs.replay import ReplayInput, parse_replay_spec, recorded_series
from vrcatch_web.sessions import SessionWriter, ThrowRecord, load_session

RATE = 100.0


class ManualClock:
    """A clock the test moves by hand (what a simulated control loop clock does)."""

    def __init__(self, t: float = 0.0) -> None:
        self.t = t

    def now(self) -> float:
        return self.t


def throw(throw_id: int, samples: int = 50) -> ThrowRecord:
    """Hand moves along x by 1 cm per sample; grip closes half way; first two hand rows NaN."""
    t = np.arange(samples) / RATE
    hand = np.column_stack(
        [throw_id + 0.01 * np.arange(samples), np.zeros(samples), np.ones(samples)]
    )
    hand[:2] = np.nan
    return ThrowRecord(
        id=throw_id,
        seed=throw_id,
        start=[3.0, 0.0, 1.0],
        velocity=[-4.0, 0.1 * throw_id, 3.0],
        outcome="missed",
        catch_time=None,
        catch_tcp=None,
        time_scale=1.0,
        series={
            "t": t,
            "ball": np.zeros((samples, 3)),
            "hand": hand,
            "grip": (np.arange(samples) >= samples // 2).astype(float),
            "q": np.zeros((samples, 6)),
        },
    )


@pytest.fixture
def sessions_dir(tmp_path: Path) -> Path:
    meta = {"scenario": {}, "input": "mouse"}
    with SessionWriter.create("rec", meta=meta, sessions_dir=tmp_path) as writer:
        for i in (4, 5, 6):
            writer.append(throw(i))
    SessionWriter.create("empty", meta=meta, sessions_dir=tmp_path).close()
    return tmp_path


def test_spec_parsing_and_bad_specs() -> None:
    assert parse_replay_spec("replay:rec") == ("rec", None)
    assert parse_replay_spec("replay:rec/12") == ("rec", 12)
    for bad, why in [
        ("replay:", "expected 'replay:SESSION"),
        ("replay:../x", "must not contain '..'"),
        ("replay:rec/x", "throw id must be a non-negative integer"),
        ("replay:rec/-1", "throw id must be"),
        ("replay:rec/1/2", "throw id must be"),
        # it used to blame the session name, or the throw id
        ("replay:rec,sync=free", "replay takes no options"),
        ("replay:rec/1,sync=free", "replay takes no options"),
        ("replay:rec=1", "replay takes no options"),
    ]:
        with pytest.raises(ValueError, match=why):
            open_input(bad)


def test_launch_synchronised_playback(sessions_dir: Path) -> None:
    clock = ManualClock(100.0)
    device = open_input("replay:rec/5", sessions_dir=sessions_dir, clock=clock, server=None)
    assert isinstance(device, ReplayInput) and isinstance(device, InputDevice)
    assert isinstance(device, ObservesThrows)
    assert device.read() is None  # not connected yet
    device.connect()
    recorded = throw(5)
    assert device.next_throw().id == 5
    np.testing.assert_array_equal(device.next_throw().velocity, recorded.velocity)

    # before the launch: hold the first recorded hand sample, timestamped now
    sample = device.read()
    np.testing.assert_allclose(sample.position, recorded.series["hand"][2])
    assert (sample.timestamp, sample.grip_closed, sample.frame) == (100.0, False, "robot")
    assert "plays next" in device.status().message

    device.observe_throw(recorded.start, recorded.velocity, launch_time=101.0)
    assert device.next_throw() is None
    for i in (2, 10, 24, 25, 49):
        clock.t = 101.0 + i / RATE + 1e-9
        sample = device.read()
        np.testing.assert_allclose(sample.position, recorded.series["hand"][i])
        assert sample.grip_closed == (i >= 25)
        assert sample.timestamp == pytest.approx(101.0 + i / RATE)
        if i < 49:  # the last sample ends the throw
            status = device.status()
            assert status.message == "playing throw 5 (1/1)"
            assert status.rate_hz == pytest.approx(RATE)
    clock.t = 101.0 + 0.005 / RATE  # just after launch, before the first hand row: hold it
    np.testing.assert_allclose(device.read().position, recorded.series["hand"][2])
    clock.t = 200.0  # long after: hold the last sample
    sample = device.read()
    np.testing.assert_allclose(sample.position, recorded.series["hand"][-1])
    assert sample.grip_closed and sample.timestamp == 200.0
    assert device.finished and device.status().message.startswith("finished")
    device.disconnect()
    device.disconnect()
    assert device.read() is None and not device.status().connected


def test_all_throws_play_in_order_one_per_launch(sessions_dir: Path) -> None:
    clock = ManualClock()
    device = ReplayInput("rec", sessions_dir=sessions_dir, clock=clock.now)
    device.connect()
    assert [r.id for r in device.throws] == [4, 5, 6]
    for launch, expected in zip((1.0, 3.0, 5.0), (4, 5, 6), strict=True):
        assert device.next_throw().id == expected
        clock.t = launch - 0.1  # between throws: the next throw's first sample is held
        np.testing.assert_allclose(device.read().position[0], expected + 0.02)
        device.observe_throw(np.zeros(3), np.zeros(3), launch)
        clock.t = launch + 0.3 + 1e-9
        assert device.read().position[0] == pytest.approx(expected + 0.30)
        assert device.status().extra["throw_id"] == expected
    device.observe_throw(np.zeros(3), np.zeros(3), 9.0)  # nothing left: ignored
    clock.t = 9.2
    assert device.read().position[0] == pytest.approx(6 + 0.49)


def test_free_running_playback_follows_throws_with_a_gap(sessions_dir: Path) -> None:
    clock = ManualClock(10.0)
    device = open_input("replay:rec", sessions_dir=sessions_dir, clock=clock, sync="free", gap=0.5)
    device.connect()  # throw 4 starts now
    clock.t = 10.3 + 1e-9
    assert device.read().position[0] == pytest.approx(4.30)
    device.observe_throw(np.zeros(3), np.zeros(3), 10.35)  # ignored in free mode
    clock.t = 10.7  # throw 4 ended at 10.49; gap until 10.99: hold throw 5's first sample
    assert device.read().position[0] == pytest.approx(5.02)
    clock.t = 10.99 + 0.1 + 1e-9
    sample = device.read()
    assert sample.position[0] == pytest.approx(5.10)
    assert sample.timestamp == pytest.approx(11.09)
    clock.t = 12.0 + 0.2 + 1e-9  # throw 6 started at 10.99 + 0.49 + 0.5 = 11.98
    assert device.read().position[0] == pytest.approx(6.22)
    assert not device.finished
    clock.t = 20.0
    assert device.read().position[0] == pytest.approx(6.49) and device.finished


def test_connect_errors_name_what_is_missing(sessions_dir: Path) -> None:
    with pytest.raises(ConnectionError, match="has no throw 9"):
        open_input("replay:rec/9", sessions_dir=sessions_dir).connect()
    with pytest.raises(ConnectionError, match=r"'replay:nope'.*no folder"):
        open_input("replay:nope", sessions_dir=sessions_dir).connect()
    device = open_input("replay:empty", sessions_dir=sessions_dir)
    device.connect()
    assert device.read() is None and "no throws" in device.status().message
    (sessions_dir / "rec" / "throws.jsonl").write_text("{}\n{}\n")
    with pytest.raises(ConnectionError, match="line 1"):
        open_input("replay:rec", sessions_dir=sessions_dir).connect()
    with pytest.raises(ValueError, match="sync"):
        ReplayInput("rec", sync="sometimes")


def test_recorded_series_for_drawing(sessions_dir: Path) -> None:
    series = recorded_series("rec", 6, sessions_dir=sessions_dir)
    expected = throw(6).series
    assert series.keys() == expected.keys()
    for key in series:
        np.testing.assert_array_equal(series[key], expected[key])
    session = load_session("rec", sessions_dir)
    assert recorded_series(session, 4)["t"].shape == (50,)
    with pytest.raises(KeyError, match="no throw 7"):
        recorded_series(session, 7)


def test_time_scale_stretches_playback(tmp_path: Path) -> None:
    """Recorded ``t`` is flight time; at time scale 0.5 the operator moved over twice as long."""
    slow = dataclasses.replace(throw(1), time_scale=0.5)
    with SessionWriter.create(
        "slow", meta={"scenario": {}, "input": "mouse"}, sessions_dir=tmp_path
    ) as w:
        w.append(slow)
    clock = ManualClock()
    own = open_input("replay:slow/1", sessions_dir=tmp_path, clock=clock)
    loop_scale = open_input("replay:slow/1", sessions_dir=tmp_path, clock=clock, time_scale=1.0)
    for device in (own, loop_scale):
        device.connect()
        device.observe_throw(slow.start, slow.velocity, 0.0)
    clock.t = 0.2 + 1e-9  # flight time 0.1 at scale 0.5, 0.2 at scale 1
    assert own.read().position[0] == pytest.approx(1.10)
    assert loop_scale.read().position[0] == pytest.approx(1.20)
    clock.t = 0.6  # the slow replay is still playing (ends at 0.98 s), the other has finished
    assert not own.finished and loop_scale.finished
    with pytest.raises(ValueError, match="time_scale"):
        ReplayInput("slow", time_scale=0)


def test_a_torn_last_record_is_said_in_the_status_not_only_in_the_log(tmp_path: Path) -> None:
    """A session whose writer was killed mid-record: the complete throws play, and the status
    (what the panel shows) says what was left out, where before only the log did."""
    meta = {"scenario": {}, "input": "mouse"}
    with SessionWriter.create("torn", meta=meta, sessions_dir=tmp_path) as writer:
        for i in (1, 2):
            writer.append(throw(i))
    throws_file = tmp_path / "torn" / "throws.jsonl"
    with throws_file.open("ab") as f:
        f.write(b'{"id": 3, "seed": 3, "sta')  # killed mid-record: no newline
    device = open_input("replay:torn", sessions_dir=tmp_path, clock=ManualClock(), server=None)
    device.connect()
    assert [device.next_throw().id] == [1]
    message = device.status().message
    assert message.startswith("waiting: throw 1 plays next; not replayed: ")
    assert "torn last record dropped" in message and "throws.jsonl" in message
    complete = open_input("replay:rec", sessions_dir=_complete(tmp_path), server=None)
    complete.connect()
    assert "not replayed" not in complete.status().message


def _complete(tmp_path: Path) -> Path:
    folder = tmp_path / "complete"
    with SessionWriter.create(
        "rec", meta={"scenario": {}, "input": "mouse"}, sessions_dir=folder
    ) as w:
        w.append(throw(1))
    return folder
