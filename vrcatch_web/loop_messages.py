"""The messages between the app and its control-loop process (:mod:`vrcatch_web.loop_process`).

Three one-way pipes, one small type per kind of message (the way viser declares its
``_messages.py``), so a message is built and read by name, never unpacked by position:

* **commands** (app -> loop): :class:`RunCommand`, :class:`ResetStats`, :class:`StartTicking`,
  :class:`StopLoop`, :class:`SwitchDevice` (the app switched devices);
* **out** (loop -> app, one ordered pipe): :class:`LoopReady` or :class:`LoopFailed` first, then
  :class:`FrameMessage`, :class:`RecordMessage`, :class:`LaunchMessage`, and last
  :class:`LoopStopped`;
* **hand** (app -> loop, the device pump): :class:`SampleMessage` or :class:`NoSample` (the
  newest hand sample), :class:`DeviceFailed` (its read raised), :class:`HandSwitched` (the
  samples that follow are the new device's, after a switch), :class:`OperatorReady` (when the
  app's device says its operator is ready for the next ball).

They are NamedTuples: cheap to pickle, compared by value (the pump skips a sample equal to the
last one it sent).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

__all__ = [
    "DeviceFailed",
    "FrameMessage",
    "HandMessage",
    "HandSwitched",
    "LaunchMessage",
    "LoopFailed",
    "LoopReady",
    "LoopStopped",
    "NoSample",
    "OperatorReady",
    "OutMessage",
    "RecordMessage",
    "ResetStats",
    "RunCommand",
    "SampleMessage",
    "StartTicking",
    "StopLoop",
    "SwitchDevice",
]


# --------------------------------------------------------------------------- commands
class RunCommand(NamedTuple):
    """A :mod:`vrcatch_web.control` command for the loop's queue (``ThrowCommand``, ...)."""

    command: Any


class ResetStats(NamedTuple):
    """Forget the worst lateness so far (benchmarks measure the steady state)."""


class StartTicking(NamedTuple):
    """Start the loop; ``realtime``: ask for ``SCHED_FIFO`` first."""

    realtime: bool


class StopLoop(NamedTuple):
    """Stop the loop and end the process."""


class SwitchDevice(NamedTuple):
    """The app switched to the device ``spec``, its ``switch``-th switch (on the command pipe,
    so every command sent after it finds it there)."""

    spec: str
    switch: int


# --------------------------------------------------------------------------- out
class LoopReady(NamedTuple):
    """The loop is built: its first frame and state (``loop_process.LoopState``)."""

    frame: Any
    state: Any


class LoopFailed(NamedTuple):
    """Building the loop failed: why."""

    message: str


class FrameMessage(NamedTuple):
    """A tick's frame and the loop's state, with the tick costs (wall, CPU seconds) measured
    since the last frame sent."""

    frame: Any
    state: Any
    wall: list[float]
    cpu: list[float]


class RecordMessage(NamedTuple):
    """A finished throw (``sessions.ThrowRecord``), for the app's recorder, with the
    ``ResetCounters`` the loop had applied when it counted the throw."""

    record: Any
    resets: int = 0


class LaunchMessage(NamedTuple):
    """A ball was launched (the app's device may watch it: ``ObservesThrows``)."""

    start: np.ndarray
    velocity: np.ndarray
    launch_time: float


class LoopStopped(NamedTuple):
    """The loop has stopped; nothing follows."""


# --------------------------------------------------------------------------- hand
class SampleMessage(NamedTuple):
    """A hand sample as plain values (``inputs.base.HandSample``; orientation row-major)."""

    position: tuple[float, ...]
    grip_closed: bool
    orientation: tuple[float, ...] | None
    frame: str
    timestamp: float
    source: str = ""


class NoSample(NamedTuple):
    """The device has no sample (yet)."""


class DeviceFailed(NamedTuple):
    """The app's device raised on read: the loop reports it as a failing read."""

    message: str


class HandSwitched(NamedTuple):
    """The app's ``switch``-th device switch: the samples that follow are the new device's."""

    switch: int


class OperatorReady(NamedTuple):
    """Loop time at which the app's device says its operator is ready (-inf: it does not say)."""

    at: float


OutMessage = LoopReady | LoopFailed | FrameMessage | RecordMessage | LaunchMessage | LoopStopped
HandMessage = SampleMessage | NoSample | DeviceFailed | HandSwitched | OperatorReady
