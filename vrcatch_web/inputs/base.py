"""The one small interface every input device shares, and choosing a device by a string.

An input device is the first stage of the data flow: it yields the operator's hand pose and grip
state.  The PATRIOT tracker, the mouse, a WebXR headset, the simulated demonstrator and replay are peers behind
:class:`InputDevice`.  A device reports in its own frame (``HandSample.frame``); the control loop
maps it into the robot base frame with the session's calibration (identity for devices that
already work in the robot frame, such as the mouse and the simulated demonstrator).

Devices are chosen by a string, the way pyserial's URL handlers are: ``"mouse"``,
``"patriot:/dev/ttyUSB0"``, ``"simulated"``, ``"simulated:seed=3"``, ``"replay:NAME"``,
``"webxr"``.  Modules
register a factory for their scheme with :func:`register_input`.
"""

from __future__ import annotations

import importlib
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np

Frame = Literal["robot", "tracker"]


@dataclass(frozen=True)
class HandSample:
    """One reading of the operator's hand.

    ``position`` is (3,) metres; ``orientation`` a (3, 3) rotation matrix or ``None`` when the
    device does not measure one; ``timestamp`` is in seconds on the clock the control loop gave
    the device (``time.monotonic()`` for real devices).  ``source`` names which of the
    device's inputs made the sample when it has more than one kind (WebXR:
    ``"controller/right"``, ``"hand/left"``); "" when it has one.
    """

    position: np.ndarray
    grip_closed: bool
    timestamp: float
    orientation: np.ndarray | None = None
    frame: Frame = "robot"
    source: str = ""


@dataclass(frozen=True)
class InputStatus:
    """Live status of a device, for the panel."""

    connected: bool
    rate_hz: float = 0.0
    last_sample_age: float = float("inf")
    message: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


@runtime_checkable
class InputDevice(Protocol):
    """What the control loop needs from an input device."""

    #: the string that opened it, e.g. ``"patriot:/dev/ttyUSB0"``
    spec: str

    def connect(self) -> None:
        """Open the device (ports, threads).  Raises ``ConnectionError`` naming what failed."""

    def read(self) -> HandSample | None:
        """The newest sample, or ``None`` when none has arrived yet.  Never blocks."""

    def disconnect(self) -> None:
        """Release the device.  Safe to call twice."""

    def status(self) -> InputStatus:
        """Connection state, sample rate and age of the last sample."""


@runtime_checkable
class ObservesThrows(Protocol):
    """Optional: devices that model an operator watching the ball (the simulated demonstrator).

    The control loop calls :meth:`observe_throw` when a ball is launched, as a human sees it.
    """

    def observe_throw(self, start: np.ndarray, velocity: np.ndarray, launch_time: float) -> None:
        """The ball left ``start`` with ``velocity`` at ``launch_time`` (loop clock)."""


class SampleSignal:
    """Raised by a device when a new sample arrives, so that a reader waiting on it wakes at
    once instead of at its next poll (the app's device pump, ``loop_process``)."""

    def __init__(self) -> None:
        self._event = threading.Event()

    def notify(self) -> None:
        """A new sample is there (any thread)."""
        self._event.set()

    def wait(self, timeout: float) -> bool:
        """Block until :meth:`notify` or ``timeout`` seconds; True if notified.  The signal is
        cleared, so read the device after this: a sample notified meanwhile is then read."""
        notified = self._event.wait(timeout)
        self._event.clear()
        return notified


@runtime_checkable
class SignalsSamples(Protocol):
    """Optional: devices whose samples arrive on a thread of their own (WebXR poses, mouse
    drags, PATRIOT records) and say so through :attr:`sample_signal`."""

    sample_signal: SampleSignal


@runtime_checkable
class WaitsForSamples(Protocol):
    """Optional: a device the control loop can wait on between its ticks (the loop process's
    link to the app's device), so that the tick that reads a new sample runs when it comes
    instead of on the tick grid (``control.ControlLoop``, at most one tick early)."""

    def wait_for_sample(self, timeout: float) -> bool:
        """Block until something new can be read or ``timeout`` seconds; True if it can."""


InputFactory = Callable[..., InputDevice]
"""``factory(spec, rest, **kwargs)``; ``rest`` is what follows ``scheme:`` in the spec."""

_FACTORIES: dict[str, InputFactory] = {}

#: schemes whose module registers itself on import
_KNOWN_MODULES: dict[str, str] = {
    "mouse": "vrcatch_web.inputs.mouse",
    "patriot": "vrcatch_web.inputs.patriot",
    "simulated": "vrcatch_web.inputs.simulated",
    "replay": "vrcatch_web.inputs.replay",
    "webxr": "vrcatch_web.inputs.webxr",
}


def parse_options(rest: str, what: str) -> dict[str, str]:
    """``"seed=3,velocity_noise=0.02"`` -> ``{"seed": "3", "velocity_noise": "0.02"}``: the
    ``name=value`` options after ``scheme:`` in a spec; ``ValueError`` naming ``what`` (the
    device) for an option of another form."""
    options: dict[str, str] = {}
    for part in filter(None, (p.strip() for p in rest.split(","))):
        key, sep, value = part.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{what} option {part!r} must look like name=value")
        if key.strip() in options:
            raise ValueError(f"{what} option {key.strip()!r} is given twice")
        options[key.strip()] = value.strip()
    return options


def register_input(scheme: str, factory: InputFactory) -> None:
    """Make ``open_input("scheme:...")`` call ``factory``."""
    _FACTORIES[scheme] = factory


def open_input(spec: str, **kwargs: Any) -> InputDevice:
    """Create (not connect) the device a spec string names.

    Raises ``ValueError`` naming the spec when the scheme is unknown.
    """
    if not isinstance(spec, str) or not spec:
        raise ValueError(f"input spec must be a non-empty string, got {spec!r}")
    scheme, _, rest = spec.partition(":")
    if scheme not in _FACTORIES and scheme in _KNOWN_MODULES:
        try:
            importlib.import_module(_KNOWN_MODULES[scheme])
        except ModuleNotFoundError as exc:  # a scheme whose module is not installed
            raise ValueError(f"input {spec!r}: {exc}") from exc
    if scheme not in _FACTORIES:
        known = ", ".join(sorted(set(_FACTORIES) | set(_KNOWN_MODULES)))
        raise ValueError(f"unknown input {spec!r}: expected one of {known}")
    return _FACTORIES[scheme](spec, rest, **kwargs)
