"""Volts to newtons per sensor, and the calibration file that holds the numbers.

force = scale * (volts - bias): `bias` is the unloaded reading (V), `scale` the slope of the
least-squares fit of known loads (N/V). The file is YAML; it is written atomically (a temporary
file renamed over it) and the previous version is kept next to it as `<name>.previous`.
"""

from __future__ import annotations

import math
import os
import shutil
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
    scale: float = 1.0  # N/V
    bias: float = 0.0  # V, unloaded reading
    noise_threshold: float | None = None  # N, recommended f_theta from `bias`

    def validate(self) -> None:
        where = f"sensors[{self.name}]"
        if not self.name:
            raise CalibrationError("sensors[].name: empty")
        if not isinstance(self.channel, int) or self.channel < 0 or self.channel % 2:
            raise CalibrationError(f"{where}.channel: an even AIN number, got {self.channel!r}")
        if not (math.isfinite(self.scale) and self.scale != 0.0):
            raise CalibrationError(f"{where}.scale: a finite non-zero N/V, got {self.scale!r}")
        if not math.isfinite(self.bias):
            raise CalibrationError(f"{where}.bias: a finite voltage, got {self.bias!r}")
        if self.noise_threshold is not None and not (
            math.isfinite(self.noise_threshold) and self.noise_threshold > 0.0
        ):
            raise CalibrationError(f"{where}.noise_threshold: > 0 N, got {self.noise_threshold!r}")

    def newtons(self, volts: float) -> float:
        return self.scale * (volts - self.bias)


@dataclass
class Calibration:
    sensors: list[SensorCalibration] = field(default_factory=list)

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


def load_calibration(path: str | os.PathLike) -> Calibration:
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except OSError as error:
        raise CalibrationError(f"cannot read calibration file {path}: {error}") from error
    except yaml.YAMLError as error:
        raise CalibrationError(f"calibration file {path} is not YAML: {error}") from error
    if not isinstance(data, dict) or not isinstance(data.get("sensors"), list):
        raise CalibrationError(f"{path}: expected a mapping with a 'sensors' list")
    known = {"name", "channel", "scale", "bias", "noise_threshold"}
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
                    name=str(entry["name"]),
                    channel=entry["channel"],
                    scale=float(entry.get("scale", 1.0)),
                    bias=float(entry.get("bias", 0.0)),
                    noise_threshold=(
                        None
                        if entry.get("noise_threshold") is None
                        else float(entry["noise_threshold"])
                    ),
                )
            )
        except KeyError as error:
            raise CalibrationError(f"{path}: sensors[{index}] lacks {error}") from error
        except (TypeError, ValueError) as error:
            raise CalibrationError(f"{path}: sensors[{index}]: {error}") from error
    calibration = Calibration(sensors)
    calibration.validate()
    return calibration


def save_calibration(calibration: Calibration, path: str | os.PathLike) -> Path:
    """Writes atomically; an existing file becomes `<path>.previous`. Returns the path."""
    calibration.validate()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "# tactile_labjack_driver calibration: force [N] = scale [N/V] * (volts - bias [V])\n"
    text += yaml.safe_dump({"sensors": [asdict(s) for s in calibration.sensors]}, sort_keys=False)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(handle, "w") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        if path.exists():  # copied, so that `path` itself is never missing
            shutil.copy2(path, path.with_name(path.name + ".previous"))
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path
