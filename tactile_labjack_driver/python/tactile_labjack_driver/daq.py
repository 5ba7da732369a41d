"""The data-acquisition interface the driver and the calibration tools use, and a fake device.

A device reads one differential voltage per bridge. Every failure, whatever its cause, is a
`DaqError` with one clear message, so that callers handle one exception type.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence
from typing import Protocol


class DaqError(RuntimeError):
    """A device could not be opened or read; the message says why and what to do."""


class DaqDevice(Protocol):
    channels: Sequence[int]

    def open(self) -> None: ...

    def read_volts(self) -> list[float]:
        """One differential reading per channel, in volts. Raises DaqError."""
        ...

    def close(self) -> None: ...


class FakeDaq:
    """Plays scripted voltages: `script(i)` gives the i-th reading (one value per channel).

    `fail_open` and `fail_read` are sets of open attempts / reading indices that raise
    DaqError, to rehearse a device that is missing or briefly lost; after `unplug_after`
    readings the device is gone for good (reads and opens fail). Readings clip at
    +-`range_volts`, as an ADC does.
    """

    def __init__(
        self,
        script: Callable[[int], Sequence[float]],
        channels: Sequence[int] = (0, 2),
        fail_open: set[int] | None = None,
        fail_read: set[int] | None = None,
        unplug_after: int | None = None,
        range_volts: float = float("inf"),
    ):
        self.channels = tuple(channels)
        self.range_volts = range_volts  # V, the input range: readings clip at +-range_volts
        self._script = script
        self._fail_open = fail_open or set()
        self._fail_read = fail_read or set()
        self._unplug_after = unplug_after
        self._opens = 0
        self.reads = 0
        self.is_open = False

    def open(self) -> None:
        attempt = self._opens
        self._opens += 1
        if attempt in self._fail_open or self.unplugged:
            raise DaqError("fake device: no device (scripted)")
        self.is_open = True

    def read_volts(self) -> list[float]:
        if not self.is_open:
            raise DaqError("fake device: read before open")
        index = self.reads
        self.reads += 1
        if index in self._fail_read or self.unplugged:
            self.is_open = False
            raise DaqError("fake device: USB error during read (scripted)")
        values = [
            max(-self.range_volts, min(self.range_volts, float(v))) for v in self._script(index)
        ]
        if len(values) != len(self.channels):
            raise DaqError(
                f"fake device: script gave {len(values)} values for {len(self.channels)} channels"
            )
        return values

    @property
    def unplugged(self) -> bool:
        return self._unplug_after is not None and self.reads > self._unplug_after

    def close(self) -> None:
        self.is_open = False


def constant_volts(*volts: float) -> Callable[[int], Sequence[float]]:
    """A script that always reads the same voltages."""
    return lambda _index: volts


class FakeLoadCells:
    """Load cells on a simulated bench: each reading is bias + load / scale + Gaussian noise
    (V) per channel, and advances a simulated clock by 1 / rate. Set `loads` (N) to put
    weights or coins on the sensors. The defaults follow the paper's Table I, read as
    millivolts: left bias 15.77 uV sigma 4.59 uV, right 2.73 uV sigma 3.67 uV, and a scale that
    puts f_theta = 0.21 N at the left sensor's largest unloaded reading (33.22 uV)."""

    def __init__(
        self,
        channels: Sequence[int] = (0, 2),
        bias: Sequence[float] = (15.77e-6, 2.73e-6),
        noise: Sequence[float] = (4.59e-6, 3.67e-6),
        scale: float = 0.21 / 33.22e-6,
        rate: float = 100.0,
        seed: int = 1,
    ):
        self.channels = tuple(channels)
        if not (len(bias) == len(noise) == len(self.channels)):
            raise ValueError("bias and noise: one value per channel")
        self.bias = list(bias)
        self.noise = list(noise)
        self.scale = scale
        self.rate = rate
        self.loads = [0.0] * len(self.channels)
        self.time = 0.0
        self.is_open = False
        self._rng = random.Random(seed)

    def clock(self) -> float:
        return self.time

    def open(self) -> None:
        self.is_open = True

    def read_volts(self) -> list[float]:
        if not self.is_open:
            raise DaqError("fake load cells: read before open")
        self.time += 1.0 / self.rate
        return [
            b + load / self.scale + self._rng.gauss(0.0, sigma)
            for b, load, sigma in zip(self.bias, self.loads, self.noise, strict=True)
        ]

    def close(self) -> None:
        self.is_open = False
