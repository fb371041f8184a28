"""A dead loop process comes back (issue 13): the app's real loop process killed with SIGKILL,
a real viser server, the session on disk."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import numpy as np
from helpers import WAIT, wait_for

from vrcatch_web import control, sessions, world
from vrcatch_web.app.recording import SessionRecorder
from vrcatch_web.inputs.mouse import MouseHand
from vrcatch_web.loop_process import LoopProcess

SC = world.DEFAULT_SCENARIO


def test_a_killed_loop_is_restarted_with_its_settings_and_a_throw_after_it_is_recorded(
    make_app,
    tmp_path: Path,
) -> None:
    app = make_app(session="restart", time_scale=1.0, seed=5, start=False)
    app.start()
    try:
        loop = app.loop
        app.set_time_scale(0.8)
        app.set_catch_with("hand")
        loop.submit(control.ThrowCommand())
        assert loop.wait_idle(WAIT)
        first_child = loop.process.pid
        ticks = loop.stats.ticks
        os.kill(first_child, signal.SIGKILL)
        wait_for(lambda: loop.restarts == 1 and loop.alive, what="the loop to be restarted")
        assert loop.process.pid != first_child
        app.panel.refresh()
        status = app.panel.session_status.content
        assert "exited (exit code -9)" in status and "restarted" in status

        loop.submit(control.ThrowCommand())  # the panel's Throw after the kill
        wait_for(lambda: app.recorder.count == 2, what="the throw after the kill on disk")
        assert loop.wait_idle(WAIT)
        # the new loop kept the time scale and the catch mode; the counters went on
        assert loop.time_scale == 0.8
        assert loop.counters["throws"] == 2
        assert loop.stats.ticks > ticks  # the stats too
        assert loop.throws_lost == 0
    finally:
        app.stop()
    throws = sessions.load_session("restart", sessions_dir=tmp_path / "sessions").throws
    assert [r.id for r in throws] == [0, 1]
    assert [(r.time_scale, r.catch_with) for r in throws] == [(0.8, "hand"), (0.8, "hand")]
    assert throws[0].velocity.tolist() != throws[1].velocity.tolist()


def test_the_throw_in_flight_with_a_killed_loop_is_the_only_one_lost_and_is_reported(
    tmp_path: Path,
) -> None:
    recorder = SessionRecorder(
        tmp_path / "sessions", lambda: {"scenario": SC.to_dict(), "input": "mouse"}
    )
    lo, _ = control.TIME_SCALE_RANGE
    loop = LoopProcess(
        SC,
        MouseHand(),
        recorder=recorder,
        rng=np.random.default_rng(1),
        time_scale=lo,  # the slowest flight: still in the air when the kill lands
        restart=True,
    )
    try:
        loop.start()
        loop.submit(control.ThrowCommand())
        wait_for(lambda: loop.throws_started == 1, what="the throw to be launched")
        os.kill(loop.process.pid, signal.SIGKILL)
        wait_for(lambda: loop.restarts == 1, what="the loop to be restarted")
        # whatever was launched and did not come back is counted lost: at most the one throw
        assert loop.throws_lost == loop.throws_started - loop.throws_finished <= 1
        if loop.throws_lost:
            assert "the throw in flight was lost" in loop.restart_message
        assert "restarted" in loop.stats.last_tick_error
        loop.submit(control.ThrowCommand())
        wait_for(lambda: loop.throws_finished >= 1 and not loop.busy, what="the next throw")
        assert recorder.count == loop.throws_finished == loop.throws_started - loop.throws_lost
    finally:
        loop.stop()
        recorder.close()


def test_after_a_restart_the_counters_are_the_records_and_a_new_session_starts_at_zero(
    make_app, tmp_path: Path
) -> None:
    """The counters a restarted loop continues from are the throws whose records reached the
    app: a loop killed just after a throw's record, before the frame that counted it, left
    them one short for good.  After New session, a kill does not bring the old counts back."""
    app = make_app(session="counted", seed=3)
    loop = app.loop
    for kill in (1, 2):
        finished = loop.throws_finished
        loop.submit(control.ThrowCommand())
        wait_for(lambda f=finished: loop.throws_finished > f, what="the throw's record")
        os.kill(loop.process.pid, signal.SIGKILL)  # at once: its counting frame may not be out
        wait_for(lambda k=kill: loop.restarts == k and loop.alive, what="the restart")
        wait_for(lambda k=kill: loop.counters["throws"] == k, what="the counters")
        assert (
            app.recorder.count
            == kill
            == len(sessions.load_session("counted", sessions_dir=tmp_path / "sessions").throws)
        )
    app.new_session("fresh")
    os.kill(loop.process.pid, signal.SIGKILL)
    wait_for(lambda: loop.restarts == 3 and loop.alive, what="the third restart")
    assert loop.counters["throws"] == 0 and app.recorder.count == 0


def test_a_command_sent_to_a_dying_loop_is_named_in_the_restart_message() -> None:
    """A command that went into the pipe of a loop process about to die was lost without a
    word: the restart now names what its dead loop had not confirmed."""
    loop = LoopProcess(SC, MouseHand(), rng=np.random.default_rng(1), restart=True)
    try:
        loop.start()
        pid = loop.process.pid
        os.kill(pid, signal.SIGSTOP)  # it can take nothing from its pipe now
        loop.submit(control.ThrowCommand())
        loop.submit(control.SetTimeScale(0.5))  # sent again by the restart: not named
        os.kill(pid, signal.SIGKILL)
        wait_for(lambda: loop.restarts == 1 and loop.alive, what="the restart")
        assert loop.restart_message.endswith(
            "; ThrowCommand sent just before it exited may not have reached it"
            " (send again if nothing happened)"
        )
        assert loop.throws_started == 0
        loop.submit(control.ThrowCommand())  # confirmed before the next kill: not named
        wait_for(lambda: loop.throws_finished == 1 and not loop.busy, what="the next throw")
        assert loop.time_scale == 0.5
        os.kill(loop.process.pid, signal.SIGKILL)
        wait_for(lambda: loop.restarts == 2 and loop.alive, what="the second restart")
        assert "may not have reached it" not in loop.restart_message
    finally:
        loop.stop()
