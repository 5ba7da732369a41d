"""Sampling: read the device, stamp at acquisition, convert to newtons, smooth, and survive a
device that goes away (reconnect with exponential backoff, report the gap). No ROS here: the
publisher node calls `poll()` in its loop, the tests call it with a simulated clock.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from .calibration import Calibration
from .daq import DaqDevice, DaqError


@dataclass
class Sample:
    stamp: float  # s, clock time just before the device was read
    forces: list[float]  # N, one per sensor
    volts: list[float]  # V, raw bridge voltages


@dataclass
class Gap:
    start: float  # s, when the failing read happened
    end: float  # s, when readings resumed
    reason: str


class Acquisition:
    """One device and its calibration. `poll(now)` returns a Sample, or None when the device
    is down (never the previous values again). `state` is 'connected' or 'disconnected'; the
    last error and the last gap are kept for diagnostics.

    `smoothing`: exponential moving average weight of the new sample, 1 = no smoothing.
    """

    def __init__(
        self,
        device_factory: Callable[[], DaqDevice],
        calibration: Calibration,
        clock: Callable[[], float],
        smoothing: float = 1.0,
        backoff_initial: float = 0.1,
        backoff_max: float = 5.0,
    ):
        calibration.validate()
        if not 0.0 < smoothing <= 1.0:
            raise ValueError("smoothing: in (0, 1], 1 means none")
        if not 0.0 < backoff_initial <= backoff_max:
            raise ValueError("backoff: 0 < backoff_initial <= backoff_max")
        self.calibration = calibration
        self._factory = device_factory
        self._clock = clock
        self._smoothing = smoothing
        self._backoff_initial = backoff_initial
        self._backoff_max = backoff_max
        self._backoff = backoff_initial
        self._device: DaqDevice | None = None
        self._next_attempt = -math.inf
        self._failed_at: float | None = None
        self._filtered: list[float] | None = None
        self.state = "disconnected"
        self.last_error = ""
        self.last_gap: Gap | None = None
        self.last_sample: Sample | None = None
        self.samples = 0

    def poll(self) -> Sample | None:
        now = self._clock()
        if self._device is None and not self._connect(now):
            return None
        stamp = self._clock()
        try:
            volts = self._device.read_volts()
        except DaqError as error:
            self._fail(stamp, str(error))
            return None
        if len(volts) != len(self.calibration.sensors) or not all(map(math.isfinite, volts)):
            self._fail(
                stamp, f"device returned {volts!r} for {len(self.calibration.sensors)} sensors"
            )
            return None
        forces = self.calibration.newtons(volts)
        if self._filtered is None or self._smoothing == 1.0:
            self._filtered = forces
        else:
            a = self._smoothing
            self._filtered = [
                a * f + (1 - a) * p for f, p in zip(forces, self._filtered, strict=True)
            ]
        self.samples += 1
        self.last_sample = Sample(stamp, list(self._filtered), volts)
        return self.last_sample

    def tare(self, readings: int = 100) -> list[float]:
        """Re-estimates every bias from `readings` unloaded readings (the sensors must be
        unloaded). Returns the new biases in volts. Raises DaqError when the device fails."""
        if readings < 1:
            raise ValueError("readings: at least 1")
        if self._device is None and not self._connect(self._clock()):
            raise DaqError(f"cannot tare: {self.last_error}")
        sums = [0.0] * len(self.calibration.sensors)
        for _ in range(readings):
            try:
                volts = self._device.read_volts()
            except DaqError as error:
                self._fail(self._clock(), str(error))
                raise
            sums = [s + v for s, v in zip(sums, volts, strict=True)]
        for sensor, total in zip(self.calibration.sensors, sums, strict=True):
            sensor.bias = total / readings
        self._filtered = None
        return [sensor.bias for sensor in self.calibration.sensors]

    def close(self) -> None:
        if self._device is not None:
            self._device.close()
            self._device = None
        self.state = "disconnected"

    def _connect(self, now: float) -> bool:
        if now < self._next_attempt:
            return False
        device = self._factory()
        try:
            device.open()
        except DaqError as error:
            self.last_error = str(error)
            if self._failed_at is None:
                self._failed_at = now
            self._next_attempt = now + self._backoff
            self._backoff = min(2 * self._backoff, self._backoff_max)
            return False
        self._device = device
        self.state = "connected"
        self._backoff = self._backoff_initial
        if self._failed_at is not None:
            self.last_gap = Gap(self._failed_at, now, self.last_error)
            self._failed_at = None
        return True

    def _fail(self, now: float, reason: str) -> None:
        self.last_error = reason
        self._failed_at = now
        self._filtered = None
        if self._device is not None:
            self._device.close()
            self._device = None
        self.state = "disconnected"
        self._next_attempt = now + self._backoff
        self._backoff = min(2 * self._backoff, self._backoff_max)
