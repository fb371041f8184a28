"""Property and unit tests of the PATRIOT record parser (pure: no serial port)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vrcatch_web.inputs.patriot import (
    DEFAULT_ITEMS,
    DeviceReply,
    PatriotRecord,
    RecordParser,
    encode_record,
    euler_to_matrix,
    quaternion_to_matrix,
    record_size,
)

coord = st.floats(-150.0, 150.0, allow_nan=False).map(lambda v: round(v, 3))


@st.composite
def valid_record(draw, output_format: str):
    station = draw(st.sampled_from([1, 2]))
    position = (draw(coord), draw(coord), draw(coord))
    q = np.array([draw(st.floats(-1, 1)) for _ in range(4)])
    if np.linalg.norm(q) < 0.1:
        q = np.array([1.0, 0, 0, 0])
    q = tuple(np.round(q / np.linalg.norm(q), 5))
    frame = draw(st.integers(0, 2**32 - 1))
    stylus = draw(st.booleans())
    data = encode_record(
        station,
        position,
        output_format=output_format,
        quaternion=q,
        frame_count=frame,
        stylus=stylus,
    )
    return data, (station, position, frame, stylus)


def garbage(output_format: str):
    """Random bytes, plus the hostile cases: preamble fragments and truncated records."""
    prefix = encode_record(1, (1.0, 2.0, 3.0), output_format=output_format)
    return st.one_of(
        st.binary(min_size=1, max_size=60),
        st.sampled_from([b"P", b"PA", b"PA\x01C", b"\r\n", b"0", b"01  ", b"\x00" * 9]),
        st.integers(1, len(prefix) - 1).map(lambda n: prefix[:n]),
    )


@pytest.mark.parametrize("output_format", ["binary", "ascii"])
def test_default_record_sizes(output_format: str) -> None:
    data = encode_record(1, (0.0, 0.0, 0.0), output_format=output_format)
    assert len(data) == record_size(DEFAULT_ITEMS, output_format)
    # the reference's default list 2,4,1 is 34 bytes binary, 60 ASCII
    assert record_size((2, 4, 1), output_format) == (34 if output_format == "binary" else 60)


def _stream_property(output_format: str, parts, chunk_sizes) -> None:
    stream = bytearray()
    expected = []
    garbage_chunks = 0
    for junk, (record, fields) in parts:
        if junk:
            stream += junk
            # ASCII framing is by line: junk that holds a complete line break is its own line
            garbage_chunks += 1
        stream += record
        expected.append(fields)
    parser = RecordParser(output_format=output_format)
    got: list[PatriotRecord] = []
    pos = 0
    sizes = iter(chunk_sizes)
    while pos < len(stream):  # feed in arbitrary pieces: the parser is incremental
        n = next(sizes, 7)
        got.extend(
            e for e in parser.feed(bytes(stream[pos : pos + n])) if isinstance(e, PatriotRecord)
        )
        pos += n
    assert len(got) == len(expected)
    for record, (station, position, frame, stylus) in zip(got, expected, strict=True):
        assert record.station == station
        np.testing.assert_allclose(record.position, np.array(position) * 0.01, atol=1e-6)
        assert record.frame_count == frame
        assert record.stylus is stylus
        np.testing.assert_allclose(record.orientation @ record.orientation.T, np.eye(3), atol=1e-5)
    assert parser.rejected == 0
    if output_format == "binary":
        # every garbage chunk costs exactly one resync
        assert parser.resyncs == garbage_chunks
    else:
        assert parser.resyncs <= sum(1 + junk.count(b"\r\n") for junk, _ in parts if junk)
        assert parser.resyncs >= min(garbage_chunks, 1)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    parts=st.lists(
        st.tuples(st.one_of(st.just(b""), garbage("binary")), valid_record("binary")),
        min_size=1,
        max_size=12,
    ),
    chunk_sizes=st.lists(st.integers(1, 64), max_size=40),
)
def test_binary_stream_yields_exactly_the_valid_records(parts, chunk_sizes) -> None:
    _stream_property("binary", parts, chunk_sizes)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    parts=st.lists(
        st.tuples(st.one_of(st.just(b""), garbage("ascii")), valid_record("ascii")),
        min_size=1,
        max_size=12,
    ),
    chunk_sizes=st.lists(st.integers(1, 64), max_size=40),
)
def test_ascii_stream_yields_exactly_the_valid_records(parts, chunk_sizes) -> None:
    _stream_property("ascii", parts, chunk_sizes)


@pytest.mark.parametrize("items", [(2, 9), (2, 4, 8), (2, 7)])
def test_a_record_cut_short_without_a_trailer_never_takes_the_next_ones_bytes(items) -> None:
    """An item list without CR LF (item 1) has no trailer to end a frame: a record cut short
    took the next record's header as its last bytes, yielding a record with made-up values
    and losing the whole one behind it.  At every cut, the two whole records come out, and
    nothing else."""
    whole = [
        encode_record(1, (11.0 + k, 21.0 + k, 31.0 + k), items=items, frame_count=k) for k in (2, 3)
    ]
    cut_one = encode_record(1, (10.0, 20.0, 30.0), items=items, frame_count=1)
    for cut in range(1, len(cut_one)):
        parser = RecordParser(items, "binary")
        got = [
            r for r in parser.feed(cut_one[:cut] + b"".join(whole)) if isinstance(r, PatriotRecord)
        ]
        positions = [r.position.round(6).tolist() for r in got]
        assert positions == [[0.13, 0.23, 0.33], [0.14, 0.24, 0.34]], (items, cut, positions)
        assert parser.rejected == 0


@pytest.mark.parametrize("output_format", ["binary", "ascii"])
@pytest.mark.parametrize(
    "position", [(math.nan, 0.0, 0.0), (0.0, math.inf, 0.0), (1000.0, 0.0, 0.0)]
)
def test_nan_and_absurd_values_are_refused(output_format: str, position) -> None:
    good = encode_record(1, (10.0, 0.0, 0.0), output_format=output_format)
    bad = encode_record(1, position, output_format=output_format)
    parser = RecordParser(output_format=output_format)
    events = parser.feed(good + bad + good)
    records = [e for e in events if isinstance(e, PatriotRecord)]
    assert len(records) == 2
    assert all(np.all(np.isfinite(r.position)) for r in records)
    assert parser.rejected == 1


def test_non_unit_quaternion_is_refused() -> None:
    parser = RecordParser()
    assert parser.feed(encode_record(1, (1.0, 2.0, 3.0), quaternion=(2.0, 0.0, 0.0, 0.0))) == []
    assert parser.rejected == 1


def test_nearly_orthonormal_matrix_becomes_an_exact_rotation_that_ik_accepts() -> None:
    # Rounded direction cosines up to the parser's tolerance must not crash IK downstream.
    from vrcatch_web import kinematics

    rough = (np.eye(3) + 0.02 * np.array([[0, 1, 0], [0, 0, 0], [0, 0, 1]])).reshape(-1)
    data = encode_record(1, (40.0, 0.0, 0.0), items=(2, 6, 1), matrix=rough)
    (record,) = RecordParser((2, 6, 1)).feed(data)
    rotation = record.orientation
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    q = kinematics.ik_position([0.6, 0.0, 0.6], kinematics.HOME_Q, orientation=rotation)
    assert q.shape == (6,)


def test_reflection_matrix_is_refused() -> None:
    parser = RecordParser((2, 6, 1))
    mirror = np.diag([1.0, 1.0, -1.0]).reshape(-1)
    assert parser.feed(encode_record(1, (40.0, 0.0, 0.0), items=(2, 6, 1), matrix=mirror)) == []
    assert parser.rejected == 1


def test_station_outside_configured_set_is_not_a_record() -> None:
    parser = RecordParser(stations=(1,))
    two = encode_record(2, (1.0, 2.0, 3.0))
    one = encode_record(1, (1.0, 2.0, 3.0))
    events = parser.feed(two + one)
    assert [e.station for e in events if isinstance(e, PatriotRecord)] == [1]


def test_ascii_numbers_running_into_each_other_are_split_on_sign() -> None:
    # "%9.3f" of -1000.125 fills all nine characters: no space is left between the fields
    data = encode_record(1, (-1000.125, -2000.5, 300.25), output_format="ascii", items=(2, 1))
    assert b"-1000.125-2000.500  300.250" in data
    (record,) = RecordParser((2, 1), "ascii", max_position=50.0).feed(data)
    np.testing.assert_allclose(record.position, [-10.00125, -20.005, 3.0025])


def test_inches_and_euler_items() -> None:
    data = encode_record(1, (10.0, 0.0, -5.0), items=(2, 4, 1), euler_deg=(90.0, 0.0, 0.0))
    (record,) = RecordParser((2, 4, 1), units="inch").feed(data)
    np.testing.assert_allclose(record.position, [0.254, 0.0, -0.127])
    np.testing.assert_allclose(record.orientation, euler_to_matrix([90.0, 0.0, 0.0]))
    np.testing.assert_allclose(record.orientation @ [1, 0, 0], [0, 1, 0], atol=1e-12)


@pytest.mark.parametrize("damage", ["byte lost", "byte gained"])
def test_an_ascii_record_of_the_wrong_length_is_a_resync_not_a_reply(damage: str) -> None:
    record = encode_record(1, (12.5, -3.25, 40.0), output_format="ascii")
    bad = record[:20] + record[21:] if damage == "byte lost" else record[:20] + b"7" + record[20:]
    parser = RecordParser(output_format="ascii")
    events = parser.feed(bad + record)
    assert [type(e) for e in events] == [PatriotRecord]
    assert parser.resyncs == 1 and parser.bytes_dropped == len(bad)
    # a reply or an error report of the same station is still a reply
    (reply,) = parser.feed(b"01FE" + b"x" * 60 + b"\r\n")
    assert isinstance(reply, DeviceReply) and reply.command == "F"


def test_replies_are_separated_from_records() -> None:
    parser = RecordParser(output_format="binary")
    invalid = b"PA\x00\x00\x01\x00\x00\x00"  # the reply to a lone CR: error 1, no payload
    events = parser.feed(invalid + encode_record(1, (1.0, 1.0, 1.0)))
    assert isinstance(events[0], DeviceReply) and events[0].error == 1
    assert isinstance(events[1], PatriotRecord)
    assert parser.device_errors == 1 and parser.resyncs == 0


def test_quaternion_to_matrix_matches_rotation() -> None:
    half = math.sqrt(0.5)
    np.testing.assert_allclose(
        quaternion_to_matrix([half, 0.0, 0.0, half]) @ [1, 0, 0], [0, 1, 0], atol=1e-12
    )


def test_bad_parser_arguments_are_named() -> None:
    with pytest.raises(ValueError, match="output_format"):
        RecordParser(output_format="hex")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="no position"):
        RecordParser(items=(4, 1))
    with pytest.raises(ValueError, match="CR LF"):
        RecordParser(items=(2, 4), output_format="ascii")
    with pytest.raises(ValueError, match="unknown PATRIOT output item"):
        RecordParser(items=(2, 42))
