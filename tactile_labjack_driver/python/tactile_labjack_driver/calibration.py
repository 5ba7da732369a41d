"""Volts to newtons per sensor, and the calibration file that holds the numbers.

force = scale * (volts - bias): `bias` is the unloaded reading (V), `scale` the slope of the
least-squares fit of known loads (N/V). The file is YAML; it is written atomically (a temporary
file renamed over it, with the old file's mode and owner, 0644 when new) and the previous
version is kept next to it as `<name>.previous`.

The noise threshold is measured in volts (`noise_deviation`, by `tactile-labjack bias`) and
is a force only under a fitted scale: `noise_threshold` [N] is stored together with the scale
it was computed under (`threshold_scale`), recomputed when `scale` fits a new one, never
stored under the placeholder scale, and a file in which the two disagree is refused.
"""

from __future__ import annotations

import datetime
import math
import os
import stat
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml


class CalibrationError(ValueError):
    """A calibration file or value that cannot be used; the message names the field."""


@dataclass
class SensorCalibration:
    name: str  # the sensor's name in the tactile message (the controller maps by it)
    channel: int  # positive AIN of the differential pair
    scale: float = 1.0  # N/V; the placeholder 1 until `scale_date` says it was fitted
    bias: float = 0.0  # V, unloaded reading
    noise_threshold: float | None = None  # N, recommended f_theta (only under a fitted scale)
    scale_date: str | None = None  # ISO date of the scale fit; None: the placeholder scale
    noise_deviation: float | None = None  # V, margin x the largest unloaded deviation
    threshold_scale: float | None = None  # N/V, the scale noise_threshold was computed under
    # The coin procedure's last result: first_passing and last_failing (N, the bracket),
    # threshold (N), hold (s), repeats, pass_rates ({load N: rate}), date.
    sensitivity: dict | None = None

    def validate(self) -> None:
        where = f"sensors[{self.name}]"
        if not isinstance(self.name, str) or not self.name:
            raise CalibrationError(f"sensors[].name: a non-empty string, got {self.name!r}")
        if (
            not isinstance(self.channel, int)
            or isinstance(self.channel, bool)
            or self.channel < 0
            or self.channel % 2
        ):
            raise CalibrationError(f"{where}.channel: an even AIN number, got {self.channel!r}")
        if not (math.isfinite(self.scale) and self.scale != 0.0):
            raise CalibrationError(f"{where}.scale: a finite non-zero N/V, got {self.scale!r}")
        if not math.isfinite(self.bias):
            raise CalibrationError(f"{where}.bias: a finite voltage, got {self.bias!r}")
        required = {"first_passing", "last_failing", "date"}
        if self.sensitivity is not None and not (
            isinstance(self.sensitivity, dict) and required <= set(self.sensitivity)
        ):
            raise CalibrationError(
                f"{where}.sensitivity: a mapping with first_passing, last_failing and date"
            )
        for key, unit in (("noise_threshold", "N"), ("noise_deviation", "V")):
            value = getattr(self, key)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise CalibrationError(f"{where}.{key}: > 0 {unit}, got {value!r}")
        if self.scale_date is not None:
            try:
                datetime.date.fromisoformat(str(self.scale_date))
            except ValueError as error:
                raise CalibrationError(
                    f"{where}.scale_date: the date of the fit, YYYY-MM-DD, got {self.scale_date!r}"
                ) from error
        if self.noise_threshold is None:
            return
        if self.scale_date is None:
            raise CalibrationError(
                f"{where}.noise_threshold: stored under the placeholder scale (no scale_date), so "
                "it is not in newtons: run `tactile-labjack scale`, then `bias`"
            )
        if self.threshold_scale is None or not math.isclose(
            self.threshold_scale, self.scale, rel_tol=1e-9
        ):
            raise CalibrationError(
                f"{where}.noise_threshold: computed under scale {self.threshold_scale!r} N/V, "
                f"but the scale is {self.scale!r} N/V: run `tactile-labjack bias` again"
            )
        if self.noise_deviation is not None and not math.isclose(
            self.noise_threshold, self.noise_deviation * abs(self.threshold_scale), rel_tol=1e-6
        ):
            raise CalibrationError(
                f"{where}.noise_threshold: {self.noise_threshold!r} N is not noise_deviation x "
                f"|threshold_scale| = {self.noise_deviation * abs(self.threshold_scale)!r} N"
            )

    @property
    def scaled(self) -> bool:
        """The scale was fitted (not the placeholder)."""
        return self.scale_date is not None

    def set_scale(self, scale: float, bias: float, date: str) -> None:
        """A new fit; the noise threshold follows it (it is a deviation in volts times it)."""
        self.scale, self.bias, self.scale_date = scale, bias, date
        self._derive_threshold()

    def set_noise(self, bias: float, deviation: float) -> None:
        """A new unloaded measurement: the bias and margin x the largest deviation (V)."""
        self.bias, self.noise_deviation = bias, deviation
        self._derive_threshold()

    def _derive_threshold(self) -> None:
        if self.noise_deviation is None and self.noise_threshold and self.threshold_scale:
            # A threshold without its deviation (written by hand): it was one under its scale.
            self.noise_deviation = self.noise_threshold / abs(self.threshold_scale)
        if self.scaled and self.noise_deviation is not None:
            self.noise_threshold = self.noise_deviation * abs(self.scale)
            self.threshold_scale = self.scale
        else:
            self.noise_threshold = self.threshold_scale = None

    def newtons(self, volts: float) -> float:
        return self.scale * (volts - self.bias)


@dataclass
class Calibration:
    sensors: list[SensorCalibration] = field(default_factory=list)
    dropped: list[str] = field(default_factory=list, compare=False)  # see load_calibration

    @property
    def channels(self) -> tuple[int, ...]:
        return tuple(sensor.channel for sensor in self.sensors)

    @property
    def names(self) -> list[str]:
        return [sensor.name for sensor in self.sensors]

    def validate(self) -> None:
        if not self.sensors:
            raise CalibrationError("sensors: at least one")
        for sensor in self.sensors:
            sensor.validate()
        for key in ("name", "channel"):
            values = [getattr(sensor, key) for sensor in self.sensors]
            if len(set(values)) != len(values):
                raise CalibrationError(f"sensors[].{key}: duplicates in {values}")

    def newtons(self, volts: list[float]) -> list[float]:
        return [sensor.newtons(v) for sensor, v in zip(self.sensors, volts, strict=True)]


def default_calibration() -> Calibration:
    """TIAGo's two fingertips on AIN0/1 (left) and AIN2/3 (right), not yet calibrated."""
    return Calibration([SensorCalibration("left", 0), SensorCalibration("right", 2)])


def load_calibration(path: str | os.PathLike, drop_bad_thresholds: bool = False) -> Calibration:
    """The calibration in `path`, validated. `drop_bad_thresholds`: a noise threshold that
    does not match its scale is dropped (with `dropped` naming the sensors) instead of
    refused, for the publisher, which converts volts to newtons and never uses it."""
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except OSError as error:
        raise CalibrationError(f"cannot read calibration file {path}: {error}") from error
    except (yaml.YAMLError, ValueError) as error:  # ValueError: a date YAML cannot build
        text = " ".join(str(error).split())
        raise CalibrationError(f"calibration file {path} is not YAML: {text}") from error
    if not isinstance(data, dict) or not isinstance(data.get("sensors"), list):
        raise CalibrationError(f"{path}: expected a mapping with a 'sensors' list")
    known = {
        "name",
        "channel",
        "scale",
        "bias",
        "noise_threshold",
        "scale_date",
        "noise_deviation",
        "threshold_scale",
        "sensitivity",
    }
    sensors = []
    for index, entry in enumerate(data["sensors"]):
        if not isinstance(entry, dict):
            raise CalibrationError(f"{path}: sensors[{index}] is not a mapping")
        unknown = set(entry) - known
        if unknown:
            raise CalibrationError(f"{path}: sensors[{index}] has unknown keys {sorted(unknown)}")
        try:
            sensors.append(
                SensorCalibration(
                    name=entry["name"],
                    channel=entry["channel"],
                    scale=_number(entry, "scale", 1.0),
                    bias=_number(entry, "bias", 0.0),
                    noise_threshold=_number(entry, "noise_threshold", None),
                    scale_date=None
                    if entry.get("scale_date") is None
                    else str(entry["scale_date"]),
                    noise_deviation=_number(entry, "noise_deviation", None),
                    threshold_scale=_number(entry, "threshold_scale", None),
                    sensitivity=entry.get("sensitivity"),
                )
            )
        except KeyError as error:
            raise CalibrationError(f"{path}: sensors[{index}] lacks {error}") from error
        except (TypeError, ValueError) as error:
            raise CalibrationError(f"{path}: sensors[{index}]: {error}") from error
    calibration = Calibration(sensors)
    calibration.dropped = []
    if drop_bad_thresholds:
        for sensor in sensors:
            try:
                sensor.validate()
            except CalibrationError as error:
                if ".noise_threshold" not in str(error):
                    raise
                sensor.noise_threshold = sensor.threshold_scale = None
                calibration.dropped.append(str(error))
    calibration.validate()
    return calibration


def _replace_atomically(target: Path, data: bytes, like: os.stat_result | None) -> None:
    """`target` holds `data`, written to a temporary file and renamed over it, so that it is
    never half-written and a file left by another user (a run with sudo) does not stop it. It
    takes the mode and owner of `like` (mkstemp's 0600 would lock the node out), 0644 when
    there is none."""
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, stat.S_IMODE(like.st_mode) if like is not None else 0o644)
        if like is not None and os.geteuid() == 0:
            os.chown(temporary, like.st_uid, like.st_gid)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def _number(entry: dict, key: str, default):
    """entry[key] as a float (a YAML bool or text is refused), or the default if absent."""
    value = entry.get(key)
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CalibrationError(f"{key}: a number, got {value!r}")
    return float(value)


def save_calibration(calibration: Calibration, path: str | os.PathLike) -> Path:
    """Writes atomically; an existing file becomes `<path>.previous`. Returns the path."""
    calibration.validate()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "# tactile_labjack_driver calibration: force [N] = scale [N/V] * (volts - bias [V])\n"
    text += yaml.safe_dump({"sensors": [asdict(s) for s in calibration.sensors]}, sort_keys=False)
    previous = path.stat() if path.exists() else None
    if previous is not None:  # copied, so that `path` itself is never missing
        _replace_atomically(path.with_name(path.name + ".previous"), path.read_bytes(), previous)
    _replace_atomically(path, text.encode(), previous)
    return path
