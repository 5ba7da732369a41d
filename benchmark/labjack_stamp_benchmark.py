"""Stamp jitter and latency of the LabJack driver in both modes, on LabJackPython's real
u6.U6 over the byte-level Exodriver stand-in (test/python/u6_standin.py): the driver's own
timing, without the USB's transfer time (the stand-in answers at once).

  command: `Acquisition.poll()` in a loop paced at 150 Hz, as the publisher runs it; each
           reading is stamped on the host just before it is read.
  stream:  150 scans/s on the scan clock, drained by the same loop.

Jitter: the deviation of each stamp interval from the nominal period. Latency: from a
sample's stamp to the moment the loop has it."""

from __future__ import annotations

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "test", "python"))
import u6_standin
from tactile_labjack_driver.acquisition import Acquisition
from tactile_labjack_driver.calibration import default_calibration
from tactile_labjack_driver.labjack_u6 import LabJackU6
from tactile_labjack_driver.labjack_u6_stream import LabJackU6Stream

DURATION = 10.0  # s per mode
LOOP = 150.0  # Hz, the publisher's default ~rate


def run(factory, period: float) -> dict:
    acquisition = Acquisition(factory, default_calibration(), time.monotonic)
    stamps, latencies = [], []
    end = time.monotonic() + DURATION
    next_tick = time.monotonic()
    while time.monotonic() < end:
        for sample in acquisition.poll_scans():
            stamps.append(sample.stamp)
            latencies.append(time.monotonic() - sample.stamp)
        next_tick += 1.0 / LOOP
        time.sleep(max(0.0, next_tick - time.monotonic()))
    acquisition.close()
    stamps = np.array(stamps[len(stamps) // 10 :])  # past the first second: anchored
    latencies = np.array(latencies[len(latencies) // 10 :]) * 1e3
    jitter = (np.diff(stamps) - period) * 1e6
    return dict(
        samples=len(stamps),
        jitter_std=float(jitter.std()),
        jitter_max=float(np.abs(jitter).max()),
        latency_median=float(np.median(latencies)),
        latency_p99=float(np.percentile(latencies, 99)),
    )


def main() -> None:
    device = u6_standin.StandInU6(volts=lambda channel, _t: 0.001 * (channel + 1))
    u6_standin.install(u6_standin.StandInExodriver([device]))
    results = {
        "command (polled at 150 Hz)": run(LabJackU6, 1.0 / LOOP),
        # Its period is the U6's divided clock's (4 MHz / 26667), not exactly 1 / 150 s.
        "stream (150 scans/s)": run(
            lambda: LabJackU6Stream(scan_rate=150.0),
            1.0 / LabJackU6Stream(scan_rate=150.0).scan_rate,
        ),
    }
    print(f"LabJack driver on the Exodriver stand-in, {DURATION:.0f} s per mode:")
    for mode, r in results.items():
        print(
            f"  {mode}: {r['samples']} samples, stamp interval jitter "
            f"std {r['jitter_std']:.1f} us, max {r['jitter_max']:.1f} us; latency median "
            f"{r['latency_median']:.2f} ms, p99 {r['latency_p99']:.2f} ms"
        )
    u6_standin.install(u6_standin.NoExodriver())


if __name__ == "__main__":
    main()
