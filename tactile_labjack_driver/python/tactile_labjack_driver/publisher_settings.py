"""The publisher's parameters, read and checked before anything starts (a bad one is one
clear error at launch, not a failure later inside a service or the loop). No ROS here: the
node passes rospy.get_param, the tests a dictionary."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

MAX_RATE = 1000.0  # Hz: above this the loop would only spin (a U6 answers about 178 scans/s)


@dataclass
class PublisherSettings:
    device: str = "u6"  # u6 | fake
    mode: str = "stream"  # the U6's acquisition: stream (its scan clock) | command (polled)
    scan_rate: float = 150.0  # Hz, the U6's scan rate in stream mode (178 at most for 2 x1000)
    calibration: str = ""  # calibration YAML; empty: raw volts (a warning says so)
    rate: float = 150.0  # Hz, the publishing loop's rate
    smoothing: float = 1.0  # weight of a new sample in a moving average, 1: none
    topic: str = "/tactile_forces"
    frame_id: str = "gripper_link"  # header.frame_id of every message
    serial: int | None = None  # the U6 to open; None: the first found
    gain_index: int = 3  # LabJack AIN24 gain (3: x1000, +-10 mV)
    resolution_index: int = 0
    tare_readings: int = 100  # readings averaged by ~tare
    tare_max_force: float = 0.5  # N: a tare that would move a zero further is refused
    save_tare: bool = False  # a successful tare is written to the calibration file
    fake_volts: list[float] = field(default_factory=list)
    fake_noise: float = 0.0
    fake_unplug_after: int = -1
    fake_seed: int = 1


def read_settings(get: Callable[[str, object], object]) -> PublisherSettings:
    """`get(name, default)` for each private parameter (rospy.get_param with "~" + name).
    Raises ValueError naming the parameter."""
    d = PublisherSettings()

    def number(name, default, kind=float):
        value = get(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"~{name}: a number, got {value!r}")
        if kind is int and value != int(value):
            raise ValueError(f"~{name}: an integer, got {value!r}")
        return kind(value)

    s = PublisherSettings(
        device=str(get("device", d.device)),
        mode=str(get("mode", d.mode)),
        scan_rate=number("scan_rate", d.scan_rate),
        calibration=str(get("calibration", d.calibration) or ""),
        rate=number("rate", d.rate),
        smoothing=number("smoothing", d.smoothing),
        topic=str(get("topic", d.topic)),
        frame_id=str(get("frame_id", d.frame_id)),
        serial=None if get("serial", None) in (None, "") else number("serial", None, int),
        gain_index=number("gain_index", d.gain_index, int),
        resolution_index=number("resolution_index", d.resolution_index, int),
        tare_readings=number("tare_readings", d.tare_readings, int),
        tare_max_force=number("tare_max_force", d.tare_max_force),
        save_tare=get("save_tare", d.save_tare),
        fake_volts=_volts(get("fake/volts", [])),
        fake_noise=number("fake/noise", d.fake_noise),
        fake_unplug_after=number("fake/unplug_after", d.fake_unplug_after, int),
        fake_seed=number("fake/seed", d.fake_seed, int),
    )
    if s.serial is not None and s.serial <= 0:
        raise ValueError(f"~serial: the U6's serial number (> 0), got {s.serial!r}")
    if s.device not in ("u6", "fake"):
        raise ValueError(f"~device: 'u6' or 'fake', got {s.device!r}")
    if s.mode not in ("stream", "command"):
        raise ValueError(f"~mode: 'stream' or 'command', got {s.mode!r}")
    if not (math.isfinite(s.scan_rate) and 25.0 <= s.scan_rate <= 50000.0):
        # The U6's own limit, by gain and channel count, is checked when the device is made.
        raise ValueError(f"~scan_rate: 25 to 50000 Hz, got {s.scan_rate!r}")
    if not (math.isfinite(s.rate) and 0.0 < s.rate <= MAX_RATE):
        raise ValueError(
            f"~rate: in (0, {MAX_RATE:g}] Hz, got {s.rate!r} (0 no longer means as fast as "
            "possible: that only spins)"
        )
    if not 0.0 < s.smoothing <= 1.0:
        raise ValueError(f"~smoothing: in (0, 1], 1 means none, got {s.smoothing!r}")
    if s.tare_readings < 1:
        raise ValueError(f"~tare_readings: at least 1, got {s.tare_readings}")
    if not (s.tare_max_force > 0.0):
        raise ValueError(f"~tare_max_force: > 0 N, got {s.tare_max_force!r}")
    if not isinstance(s.save_tare, bool):
        raise ValueError(f"~save_tare: true or false, got {s.save_tare!r}")
    if s.save_tare and not s.calibration:
        raise ValueError("~save_tare: needs ~calibration, the file the tare is written to")
    if not s.fake_noise >= 0.0:
        raise ValueError(f"~fake/noise: >= 0 V, got {s.fake_noise!r}")
    return s


def _volts(value) -> list[float]:
    if not isinstance(value, (list, tuple)) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
    ):
        raise ValueError(f"~fake/volts: a list of numbers (V), one per sensor, got {value!r}")
    return [float(v) for v in value]
