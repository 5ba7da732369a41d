"""`tactile-labjack monitor`: a live view of each bridge, for checking the wiring before any
calibration. Each line is a sensor: its force (or volts while the scale is the placeholder)
as a bar around zero, the reading, the rate of readings and the readings missed (read errors,
and readings later than twice the expected interval)."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

BAR = 30  # characters on each side of zero


@dataclass
class Monitor:
    names: list[str]
    units: list[str]  # "N" or "V" per sensor
    full_scale: list[float]  # the value that fills a bar, per sensor
    expected_rate: float  # Hz
    stamps: deque = field(default_factory=lambda: deque(maxlen=2000))
    last: list[float] = field(default_factory=list)
    readings: int = 0
    missed: int = 0
    saturated: list[bool] = field(default_factory=list)

    def add(self, stamp: float, values: list[float], saturated: list[bool] | None = None) -> None:
        if self.stamps and stamp - self.stamps[-1] > 2.0 / self.expected_rate:
            # Readings that should have come in the gap (at the expected rate).
            self.missed += max(0, round((stamp - self.stamps[-1]) * self.expected_rate) - 1)
        self.stamps.append(stamp)
        self.last = list(values)
        self.saturated = list(saturated or [False] * len(values))
        self.readings += 1

    def failed(self) -> None:
        self.missed += 1

    def rate(self) -> float:
        """Hz over the last second of readings."""
        if len(self.stamps) < 2:
            return 0.0
        newest = self.stamps[-1]
        recent = [s for s in self.stamps if newest - s <= 1.0]
        span = recent[-1] - recent[0]
        return (len(recent) - 1) / span if span > 0 else 0.0

    def render(self) -> list[str]:
        """One line per sensor, then a status line."""
        lines = []
        width = max(len(n) for n in self.names)
        for i, name in enumerate(self.names):
            value = self.last[i] if i < len(self.last) else math.nan
            lines.append(
                f"{name:>{width}} {bar(value, self.full_scale[i])} {value:+10.4g} {self.units[i]}"
                + ("  SATURATED" if i < len(self.saturated) and self.saturated[i] else "")
            )
        lines.append(
            f"{'':>{width}} {self.rate():6.1f} Hz (expected {self.expected_rate:g}), "
            f"{self.readings} readings, {self.missed} missed"
        )
        return lines


def bar(value: float, full_scale: float) -> str:
    """A bar of 2 x BAR characters with zero in the middle: '#' towards the value's side."""
    if not math.isfinite(value):
        return "?" * (2 * BAR + 1)
    cells = min(BAR, round(abs(value) / full_scale * BAR)) if full_scale > 0 else 0
    left = " " * (BAR - cells) + "#" * cells if value < 0 else " " * BAR
    right = "#" * cells + " " * (BAR - cells) if value >= 0 else " " * BAR
    return f"[{left}|{right}]"
