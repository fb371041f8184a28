"""Interfaces compared (issue 16): per input source, the catch ratio with its Wilson interval,
reaction time, hand path length, peak speed, catch-point spread and the coverage of a network
trained on the source's catches, from sessions on disk."""

from __future__ import annotations

import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from test_sessions import META, make_record

from vrcatch_web import cli, experiments, interfaces, sessions, world
from vrcatch_web.sessions import SessionWriter
from vrcatch_web.studies import wilson_interval


def test_hand_measures_of_a_known_motion() -> None:
    t = np.arange(0.0, 1.0, 0.01)
    hand = np.zeros((t.size, 3))
    moving = t >= 0.3  # still until 0.3 s, then 0.5 m/s along x
    hand[moving, 0] = 0.5 * (t[moving] - 0.3)
    hand[:2] = np.nan  # no sample at the very start
    reaction, path, peak = interfaces.hand_measures(t, hand)
    assert reaction == pytest.approx(0.31)  # the first step above 0.25 m/s ends at 0.31 s
    assert path == pytest.approx(0.5 * (t[-1] - 0.3))
    assert peak == pytest.approx(0.5)
    still = interfaces.hand_measures(t, np.zeros((t.size, 3)))
    assert np.isnan(still[0]) and still[1] == 0.0
    with pytest.raises(ValueError, match="hand"):
        interfaces.hand_measures(t, hand[:, :2])
    # no hand: no path either (it counted as a hand that did not move, 0 m, in the median)
    assert np.isnan(interfaces.hand_measures(t[:1], hand[:1])).all()
    assert np.isnan(interfaces.hand_measures(t, np.full((t.size, 3), np.nan))).all()


def test_hand_measures_are_in_the_operators_seconds_at_any_time_scale() -> None:
    """The series' times are flight times, the clock's times the time scale: at the mouse's
    0.5 the same hand read as twice as fast with half the reaction time."""
    clock = np.arange(0.0, 1.0, 0.01)
    hand = np.zeros((clock.size, 3))
    hand[:, 0] = np.clip(0.6 * (clock - 0.2), 0.0, None)  # 0.6 m/s from 0.2 s of the clock
    at_one = interfaces.hand_measures(clock, hand)
    at_half = interfaces.hand_measures(0.5 * clock, hand, time_scale=0.5)
    np.testing.assert_allclose(at_half, at_one)
    assert at_one[0] == pytest.approx(0.21) and at_one[2] == pytest.approx(0.6)
    with pytest.raises(ValueError, match="time_scale"):
        interfaces.hand_measures(clock, hand, time_scale=0.0)


def test_a_catch_samples_part_of_a_tick_is_no_speed_of_its_own() -> None:
    """The catch's sample comes part of a tick after the last: recorded with the hand at the
    tick's end (before 18 Dec 2026) its step read as 1/fraction times the hand's speed."""
    t = np.arange(0.0, 0.5, 1 / 240)
    hand = np.zeros((t.size, 3))
    hand[:, 1] = 1.0 * t  # 1 m/s
    t_catch = t[-1] + 0.02 / 240  # a fiftieth of a tick: the ball entered the sphere early
    hand_end_of_tick = [0.0, t[-1] + 1 / 240, 0.0]
    old = interfaces.hand_measures(np.append(t, t_catch), np.vstack([hand, hand_end_of_tick]))
    assert old[2] == pytest.approx(1.0)  # it was 50 m/s
    hand_at_catch = [0.0, t_catch, 0.0]  # as the loop records it now
    new = interfaces.hand_measures(np.append(t, t_catch), np.vstack([hand, hand_at_catch]))
    assert new[2] == pytest.approx(1.0) and new[1] == pytest.approx(t_catch)


def test_spread_counts_only_similar_throws() -> None:
    velocity = np.array([[-4.0, 0.0, 3.0], [-4.1, 0.0, 3.0], [-3.0, 1.0, 2.0]])
    catch = np.array([[0.5, 0.0, 0.8], [0.5, 0.1, 0.8], [0.9, 0.9, 0.9]])
    spread, pairs = interfaces.similar_spread(velocity, catch)
    assert pairs == 1 and spread == pytest.approx(0.1)
    assert interfaces.similar_spread(velocity[:1], catch[:1]) == (
        pytest.approx(np.nan, nan_ok=True),
        0,
    )


def record(i: int, source: str, outcome: str, **fields):
    base = make_record(i, outcome=outcome)
    return replace(base, input=source, simulated=source.startswith("simulated"), **fields)


def test_compare_groups_the_operators_throws_by_source(tmp_path: Path, capsys) -> None:
    with SessionWriter.create("mixed", meta=META, sessions_dir=tmp_path) as writer:
        for i, (source, outcome) in enumerate(
            [
                ("webxr", "caught"),
                ("webxr", "caught"),
                ("webxr", "missed"),
                ("patriot:/dev/ttyUSB0", "caught"),
                ("patriot:/dev/ttyUSB1", "missed"),
                ("mouse", "missed"),
            ]
        ):
            writer.append(record(i, source, outcome))
        writer.append(record(6, "webxr", "caught", controller="policy"))  # the robot alone
    rows = {r.source: r for r in interfaces.compare(["mixed"], tmp_path, coverage=False)}
    assert sorted(rows) == ["mouse", "patriot", "webxr"]
    xr = rows["webxr"]
    assert (xr.throws, xr.caught) == (3, 2)  # the policy's throw is no interface's
    assert xr.ratio == pytest.approx(2 / 3) and xr.wilson == wilson_interval(2, 3)
    assert rows["patriot"].throws == 2 and rows["mouse"].caught == 0
    assert np.isfinite(xr.path_m) and xr.path_m > 0 and xr.peak_speed > 0

    plot = tmp_path / "compare.png"
    args = ["sessions", "compare", "mixed", "--sessions-dir", str(tmp_path), "--plot", str(plot)]
    assert cli.main([*args, "--no-coverage"]) == 0
    out = capsys.readouterr().out
    # printed to a pipe, every cell is whole (rich's 80 columns cut them to "0.2…")
    assert "webxr" in out and "0.67" in out and plot.stat().st_size > 1000
    assert "0.21-0.94" in out and "spread m (pairs)" in out
    assert cli.main(["sessions", "compare", "absent", "--sessions-dir", str(tmp_path)]) == 1


def test_the_ratio_leaves_out_throws_that_never_enter_the_workspace(tmp_path: Path, capsys):
    """A throw whose flight never enters the workspace (a velocity typed in the panel) cannot be
    caught with the arm: the paper's throws all enter it (C3), and the network's coverage
    leaves such throws out.  The operator's ratio counted them as misses."""
    with SessionWriter.create("typed", meta=META, sessions_dir=tmp_path) as writer:
        outcomes = ["caught", "caught", "missed", "unreachable", "unreachable"]
        for i, outcome in enumerate(outcomes):
            writer.append(record(i, "mouse", outcome))
        writer.append(record(5, "patriot", "unreachable"))
    rows = {r.source: r for r in interfaces.compare(["typed"], tmp_path, coverage=False)}
    mouse = rows["mouse"]
    assert (mouse.throws, mouse.unreachable, mouse.caught) == (5, 2, 2)
    assert mouse.ratio == pytest.approx(2 / 3) and mouse.wilson == wilson_interval(2, 3)
    patriot = rows["patriot"]  # nothing it could have caught: no ratio, not 0
    assert math.isnan(patriot.ratio) and math.isnan(patriot.wilson[0])
    cells = {c[0]: c for c in interfaces.table_rows(list(rows.values()))}
    assert cells["mouse"][2:5] == ["5 (2 unreachable)", "2", "0.67"]
    assert cells["patriot"][4] == "-"
    assert "unreachable left out" in interfaces.TABLE_NOTE
    assert interfaces.comparison_figure(list(rows.values())).axes


def test_a_webxr_controller_and_a_tracked_hand_are_two_sources(tmp_path: Path, capsys) -> None:
    """The input that made a WebXR throw's samples (``extra["input_sources"]``, as the loop
    records it) splits the webxr row: a controller and a bare hand are two interfaces, a throw
    made with both is ``mixed``, and a throw recorded before the field stays plain ``webxr``."""
    with SessionWriter.create("xr", meta=META, sessions_dir=tmp_path) as writer:
        for i, (sources, outcome) in enumerate(
            [
                ({"controller/right": 90}, "caught"),
                ({"controller/right": 80}, "missed"),
                ({"hand/right": 85}, "caught"),
                ({"hand/left": 70}, "missed"),
                ({"controller/right": 40, "hand/right": 45}, "caught"),
                (None, "caught"),
            ]
        ):
            base = record(i, "webxr", outcome)
            extra = (
                dict(base.extra) if sources is None else {**base.extra, "input_sources": sources}
            )
            writer.append(replace(base, extra=extra))
    rows = {r.source: r for r in interfaces.compare(["xr"], tmp_path, coverage=False)}
    assert sorted(rows) == [
        "webxr",
        "webxr controller/right",
        "webxr hand/left",
        "webxr hand/right",
        "webxr mixed",
    ]
    controller = rows["webxr controller/right"]
    assert (controller.throws, controller.caught) == (2, 1)
    assert (rows["webxr hand/right"].throws, rows["webxr hand/right"].caught) == (1, 1)
    assert (rows["webxr mixed"].throws, rows["webxr"].throws) == (1, 1)

    plot = tmp_path / "xr.png"
    args = ["sessions", "compare", "xr", "--sessions-dir", str(tmp_path), "--no-coverage"]
    assert cli.main([*args, "--plot", str(plot)]) == 0
    out = capsys.readouterr().out
    assert "controller/right" in out and "hand/left" in out and plot.stat().st_size > 1000
    assert cli.main(["sessions", "show", "xr", "--sessions-dir", str(tmp_path)]) == 0
    assert (
        "webxr: 1, webxr controller/right: 2, webxr hand/left: 1, webxr hand/right: 1, "
        "webxr mixed: 1" in capsys.readouterr().out
    )


@pytest.mark.parametrize(
    "recorded",
    [["controller/right"], {}, {"controller/right": 0}, {"hand": True}, {"": 3}, {"hand": 1.5}],
)
def test_a_throws_input_sources_that_are_not_tick_counts_are_refused_naming_the_throw(
    tmp_path: Path, capsys, recorded
) -> None:
    base = record(4, "webxr", "caught")
    with SessionWriter.create("bad", meta=META, sessions_dir=tmp_path) as writer:
        writer.append(replace(base, extra={**base.extra, "input_sources": recorded}))
    with pytest.raises(ValueError, match=r"throw 4: extra\.input_sources must map"):
        interfaces.compare(["bad"], tmp_path, coverage=False)
    assert cli.main(["sessions", "compare", "bad", "--sessions-dir", str(tmp_path)]) == 1
    assert "throw 4: extra.input_sources" in capsys.readouterr().out
    # show still shows the session, that row saying what is wrong
    assert cli.main(["sessions", "show", "bad", "--sessions-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "demonstrations by source" in out and "throw 4: extra.input_sources" in out


def two_sources(sessions_dir: Path, catches: int = 20) -> list[str]:
    """Session ``sim``: the simulated operator's first ``catches`` catches, which follow the
    ball.  Session ``shuffled``: the same caught throws recorded as the mouse's, their catch
    points shuffled among them, which teach nothing."""
    experiments.fast_demonstrations(catches, seed=0, session="sim", sessions_dir=sessions_dir)
    sim = sessions.load_session("sim", sessions_dir)
    caught = [r for r in sim.throws if r.outcome == "caught"]
    shuffled = np.random.default_rng(0).permutation(len(caught))
    meta = {k: sim.meta[k] for k in ("scenario", "input", "calibration", "time_scale", "simulated")}
    with SessionWriter.create("shuffled", meta=meta, sessions_dir=sessions_dir) as writer:
        for i, (r, k) in enumerate(zip(caught, shuffled, strict=True)):
            writer.append(replace(r, id=i, input="mouse", catch_tcp=caught[k].catch_tcp))
    return ["sim", "shuffled"]


def test_each_sources_network_is_trained_on_its_own_catches(tmp_path: Path, capsys) -> None:
    """A network trained on catches that follow the ball covers most of Experiment 2; one
    trained on shuffled catch points covers little.  Both are read on the same new throws, so
    their reachable counts agree."""
    rows = {r.source: r for r in interfaces.compare(two_sources(tmp_path), tmp_path)}
    good, bad = rows["simulated"], rows["mouse"]
    assert (good.caught, bad.caught) == (20, 20)
    for row in (good, bad):
        grasps, reachable = row.coverage_counts
        assert row.coverage == pytest.approx(grasps / reachable)
        assert row.coverage_wilson == wilson_interval(grasps, reachable)
    assert good.coverage_counts[1] == bad.coverage_counts[1] > 0
    assert good.coverage_wilson[0] > bad.coverage_wilson[1]  # apart beyond their intervals
    assert good.coverage > 0.5 > bad.coverage

    plot = tmp_path / "compare.png"
    args = ["sessions", "compare", "sim", "--sessions-dir", str(tmp_path), "--plot", str(plot)]
    assert cli.main(args) == 0
    out = capsys.readouterr().out
    grasps, reachable = good.coverage_counts
    assert f"{grasps} / {reachable}" in out and f"{good.coverage:.2f}" in out
    assert "networks trained" in out and plot.stat().st_size > 1000


def test_a_source_with_many_catches_learns_from_the_papers_largest_learning_set(
    tmp_path: Path,
) -> None:
    """250 catches: the network learns from 100 of them, the paper's protocol (on all 250 the
    default NI unit's summed step leaves the data: 600 catches read a coverage of 0.00)."""
    experiments.fast_demonstrations(250, seed=0, session="many", sessions_dir=tmp_path)
    (row,) = interfaces.compare(["many"], tmp_path)
    assert row.caught == 250 and row.coverage_learned == interfaces.COVERAGE_LEARNING_SET == 100
    assert row.coverage > 0.5
    assert interfaces.network_rows([row])[0][1:3] == ["250", "100"]


def test_a_session_named_twice_is_refused(tmp_path: Path, capsys) -> None:
    names = two_sources(tmp_path, catches=3)
    with pytest.raises(ValueError, match="sim named twice"):
        interfaces.compare([*names, "sim"], tmp_path, coverage=False)
    args = ["sessions", "compare", "sim", "sim", "--sessions-dir", str(tmp_path)]
    assert cli.main(args) == 1
    assert "sim named twice (its throws would count twice)" in capsys.readouterr().out


def test_a_plot_in_a_format_matplotlib_does_not_write_is_refused_before_the_comparison(
    tmp_path: Path, capsys
) -> None:
    """It ran the whole comparison (one training per source), then raised a traceback."""
    names = two_sources(tmp_path, catches=3)
    for plot, told in (("compare.txt", "not .txt"), ("compare", "without a suffix")):
        args = ["sessions", "compare", *names, "--sessions-dir", str(tmp_path)]
        assert cli.main([*args, "--plot", str(tmp_path / plot)]) == 1
        out = " ".join(capsys.readouterr().out.split())
        assert "a figure is written as one of" in out and told in out
        assert "training its network" not in out  # refused before any work
        assert not (tmp_path / plot).exists()
    # a format matplotlib writes only with LaTeX (xelatex, its pgf default): without it, said
    if shutil.which("xelatex") is None:
        args = ["sessions", "compare", *names, "--sessions-dir", str(tmp_path), "--no-coverage"]
        assert cli.main([*args, "--plot", str(tmp_path / "compare.pgf")]) == 1
        assert "not written" in capsys.readouterr().out


def test_a_source_without_catches_says_why_it_has_no_network(tmp_path: Path) -> None:
    meta = {**META, "scenario": world.DEFAULT_SCENARIO.to_dict()}
    with SessionWriter.create("misses", meta=meta, sessions_dir=tmp_path) as writer:
        writer.append(record(0, "webxr", "missed"))
    (row,) = interfaces.compare(["misses"], tmp_path)
    assert np.isnan(row.coverage) and row.coverage_note == "no catches to train on"
    assert interfaces.network_rows([row])[0][3] == "- (no catches to train on)"
    # a scenario that cannot be read: no network, the reason given, the other columns kept
    with SessionWriter.create("odd", meta=META, sessions_dir=tmp_path) as writer:
        writer.append(record(0, "webxr", "caught"))
    (row,) = interfaces.compare(["odd"], tmp_path)
    assert row.caught == 1 and np.isnan(row.coverage) and "unknown field" in row.coverage_note
