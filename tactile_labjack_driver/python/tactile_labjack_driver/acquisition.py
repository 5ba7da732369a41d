"""Sampling: read the device, stamp at acquisition, convert to newtons, smooth, and survive a
device that goes away (reconnect with exponential backoff, report the gap). No ROS here: the
publisher node calls `poll()` in its loop, the tests call it with a simulated clock.

A reading at the limit of the device's input range (`range_volts`) is saturated: its force is
NaN, never a number, and the sensor is named in `saturated`. A tare is taken from the readings
`poll()` makes anyway, so publication goes on while it runs.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field

from .calibration import Calibration
from .daq import DaqDevice, DaqError

SATURATION = 0.98  # a reading beyond this fraction of the input range may be clipped


def saturation_limit(device) -> float:
    """V: a reading of at least this size (either sign) is at the device's range limit."""
    return SATURATION * getattr(device, "range_volts", math.inf)


@dataclass
class Sample:
    stamp: float  # s, clock time just before the device was read
    forces: list[float]  # N, one per sensor; NaN where saturated
    volts: list[float]  # V, raw bridge voltages
    saturated: list[bool] = field(default_factory=list)  # per sensor: at the range limit


class TareRequest:
    """A tare in progress: `readings` unloaded readings averaged into new biases, refused if
    that would move any sensor's zero by more than `max_force` (it is loaded, not drifted).
    `done` is set when it ended; then `biases` (V) or `error` (text) says how."""

    def __init__(self, readings: int, max_force: float):
        if isinstance(readings, bool) or not isinstance(readings, int) or readings < 1:
            raise ValueError(f"readings: an integer >= 1, got {readings!r}")
        if (
            isinstance(max_force, bool)
            or not isinstance(max_force, (int, float))
            or not (max_force > 0.0)
        ):
            raise ValueError(f"max_force: > 0 N, got {max_force!r}")
        self.readings = readings
        self.max_force = max_force
        self.sums: list[float] | None = None
        self.count = 0
        self.saturated: set[str] = set()  # sensors at the range limit during the tare
        self.done = threading.Event()
        self.biases: list[float] | None = None
        self.error = ""

    def finish(self, biases: list[float] | None, error: str = "") -> None:
        self.biases, self.error = biases, error
        self.done.set()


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
        self.saturated_samples = 0
        self._tare: TareRequest | None = None
        self._tare_lock = threading.Lock()  # only the hand-over of a request, never a read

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
        return self._accept(stamp, volts)

    def poll_scans(self) -> list[Sample]:
        """Every sample since the last call: all the scans a streaming device (one with
        `read_scans()`) sent, stamped by its scan clock; one reading otherwise. Empty while
        the device is down."""
        if self._device is None and not self._connect(self._clock()):
            return []
        if not hasattr(self._device, "read_scans"):
            sample = self.poll()
            return [sample] if sample is not None else []
        try:
            scans = self._device.read_scans()
        except DaqError as error:
            self._fail(self._clock(), str(error))
            return []
        samples = []
        for stamp, volts in scans:
            sample = self._accept(stamp, volts)
            if sample is None:
                break
            samples.append(sample)
        return samples

    def _accept(self, stamp: float, volts: list[float]) -> Sample | None:
        """One reading: checked, fed to a running tare, converted, smoothed."""
        if len(volts) != len(self.calibration.sensors) or not all(map(math.isfinite, volts)):
            self._fail(
                stamp, f"device returned {volts!r} for {len(self.calibration.sensors)} sensors"
            )
            return None
        limit = saturation_limit(self._device)
        saturated = [abs(v) >= limit for v in volts]
        self._feed_tare(volts, saturated)
        forces = self.calibration.newtons(volts)
        if self._filtered is None or self._smoothing == 1.0:
            self._filtered = forces
        else:
            a = self._smoothing
            self._filtered = [
                f if math.isnan(p) else a * f + (1 - a) * p
                for f, p in zip(forces, self._filtered, strict=True)
            ]
        # A clipped reading is no force: NaN (the controller takes it as invalid and holds),
        # and the average starts again once it is back in range.
        self._filtered = [
            math.nan if s else f for f, s in zip(self._filtered, saturated, strict=True)
        ]
        if any(saturated):
            self.saturated_samples += 1
        self.samples += 1
        self.last_sample = Sample(stamp, list(self._filtered), volts, saturated)
        return self.last_sample

    def request_tare(self, readings: int = 100, max_force: float = 0.5) -> TareRequest:
        """Starts a tare taken from the next `readings` polls; returns at once. A tare still
        running is replaced (and ends with an error)."""
        request = TareRequest(readings, max_force)
        with self._tare_lock:
            previous, self._tare = self._tare, request
        if previous is not None:
            previous.finish(None, "replaced by a newer tare")
        return request

    def tare(self, readings: int = 100, max_force: float = math.inf) -> list[float]:
        """A tare driven to its end by polling here (no publisher running). Returns the new
        biases (V); raises DaqError when the device fails or the sensor is loaded."""
        if self._device is None and not self._connect(self._clock()):
            raise DaqError(f"cannot tare: {self.last_error}")
        request = self.request_tare(readings, max_force)
        while not request.done.is_set():
            if self.poll() is None and self._device is None:
                self.cancel_tare(f"the device failed during the tare: {self.last_error}")
        if request.biases is None:
            raise DaqError(f"cannot tare: {request.error}")
        return request.biases

    def _feed_tare(self, volts: list[float], saturated: list[bool]) -> None:
        request = self._tare
        if request is None:
            return
        request.saturated |= {
            sensor.name
            for sensor, flag in zip(self.calibration.sensors, saturated, strict=True)
            if flag
        }
        request.sums = (
            list(volts)
            if request.sums is None
            else [s + v for s, v in zip(request.sums, volts, strict=True)]
        )
        request.count += 1
        if request.count < request.readings:
            return
        means = [s / request.count for s in request.sums]
        loaded = [
            f"{sensor.name} reads {sensor.newtons(mean):.3g} N"
            for sensor, mean in zip(self.calibration.sensors, means, strict=True)
            if abs(sensor.newtons(mean)) > request.max_force
        ]
        with self._tare_lock:
            if self._tare is not request:
                return  # cancelled or replaced meanwhile: it has ended, and changes nothing
            self._tare = None
        if request.saturated:
            request.finish(
                None,
                f"{', '.join(sorted(request.saturated))} at the limit of the input range during "
                "the tare: no bias can be measured",
            )
            return
        if loaded:
            request.finish(
                None,
                f"{', '.join(loaded)} (more than {request.max_force:g} N from zero): unload it, "
                "or raise the tare limit",
            )
            return
        for sensor, mean in zip(self.calibration.sensors, means, strict=True):
            sensor.bias = mean
        self._filtered = None
        request.finish(means)

    @property
    def device(self) -> DaqDevice | None:
        """The open device, or None while it is down."""
        return self._device

    def cancel_tare(self, error: str) -> None:
        """Ends a running tare (if any) with `error`; the biases stay as they were."""
        with self._tare_lock:
            request, self._tare = self._tare, None
        if request is not None:
            request.finish(None, error)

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
        self.cancel_tare(f"the device failed during the tare: {reason}")
        self.last_error = reason
        self._failed_at = now
        self._filtered = None
        if self._device is not None:
            self._device.close()
            self._device = None
        self.state = "disconnected"
        self._next_attempt = now + self._backoff
        self._backoff = min(2 * self._backoff, self._backoff_max)
