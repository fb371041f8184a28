"""The PATRIOT emulator and the real serial driver, talking over a pseudo-terminal.

:class:`~vrcatch_web.inputs.emulator.PatriotEmulator` plays a Polhemus PATRIOT on the master side
of a pty (the device's command set, binary and ASCII records, the stylus button);
:class:`~vrcatch_web.inputs.patriot.PatriotTracker` is the driver the app uses, opening the pty's
slave with pyserial exactly as it opens ``/dev/ttyUSB0``.  The same pair runs behind
``vrcatch-web patriot-emulator`` and ``vrcatch-web serve --input patriot:PORT``.

    .venv/bin/python examples/06_patriot_emulator.py --records 120
"""

from __future__ import annotations

import argparse

import numpy as np

from vrcatch_web.inputs.emulator import PatriotEmulator
from vrcatch_web.inputs.patriot import PatriotTracker


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=int, default=120, help="records to read")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for them")
    args = parser.parse_args()

    emulator = PatriotEmulator(rate=60.0)
    port = emulator.start()
    tracker = PatriotTracker(port)
    try:
        tracker.start()
        count = tracker.wait_for_record(args.records - 1, args.timeout)
        stats = tracker.stats()
        print(
            f"emulator on {port}: {count} records, state {stats.state}, "
            f"{stats.rate_hz:.0f} Hz, {stats.resyncs} resyncs"
        )
        for station, record in tracker.latest().items():
            print(
                f"station {station}: position {np.round(record.position, 4).tolist()} m, "
                f"stylus {record.stylus}"
            )
    finally:
        tracker.stop()
        emulator.stop()


if __name__ == "__main__":
    main()
