"""The simulated world of the experiments (config/simulation_calibration.yaml): where a trial's
object stands, its friction on the table, the load cells and the servos, drawn per trial from a
seed, the same for both plants. Its values are the fit of the paper's Table II; see
docs/simulation_calibration.md."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from tactile_grasp_controller import _core, resources
from tactile_grasp_controller.simulation.grasp import FINGER_OFFSET
from tactile_grasp_controller.simulation.objects import OBJECTS, ObjectSpec


@dataclass(frozen=True)
class World:
    clearance: float = 0.0112  # m, object surface to the near finger's open surface
    jitter: float = 0.0008  # m, std of the placement
    object_diameters: tuple[tuple[str, float], ...] = ()  # (object name, m)
    friction_mean: float = 0.25
    friction_std: float = 0.06
    friction_minimum: float = 0.05
    kinetic_ratio: float = 0.8
    sensor_rate: float = 100.0  # Hz
    sensor_latency: float = 0.08  # s
    noise_std: float = 0.045  # N
    servo_stiffness: float = 1000.0  # N/m
    continuous_effort: float = 12.5  # N

    def validate(self) -> None:
        positive = ("sensor_rate", "servo_stiffness", "continuous_effort", "friction_minimum")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{_FIELD_NAMES[name]}: > 0, got {getattr(self, name)!r}")
        for name in ("clearance", "jitter", "friction_std", "sensor_latency", "noise_std"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{_FIELD_NAMES[name]}: >= 0, got {getattr(self, name)!r}")
        if not self.friction_mean >= self.friction_minimum:
            raise ValueError("table_friction.mean: at least table_friction.minimum")
        if not 0 < self.kinetic_ratio <= 1:
            raise ValueError("table_friction.kinetic_ratio: in (0, 1]")
        for name, diameter in self.object_diameters:
            if name not in OBJECTS:
                raise ValueError(f"object_diameters.{name}: no such object ({', '.join(OBJECTS)})")
            if not 0 < diameter < 0.09:
                raise ValueError(f"object_diameters.{name}: in (0, 0.09) m, got {diameter!r}")

    def object(self, base: ObjectSpec, seed: int) -> ObjectSpec:
        """The trial's object: its diameter, and the table friction drawn for the seed."""
        diameter = dict(self.object_diameters).get(base.name, base.diameter)
        rng = np.random.default_rng(2000 + seed)
        mu = max(self.friction_minimum, float(rng.normal(self.friction_mean, self.friction_std)))
        return dataclasses.replace(
            base, diameter=diameter, static_friction=mu, kinetic_friction=self.kinetic_ratio * mu
        )

    def offset(self, obj: ObjectSpec, q_open: float, seed: int) -> float:
        """m, the trial's object centre towards the left finger: `clearance` from its open
        surface, with the placement's jitter."""
        nominal = q_open + FINGER_OFFSET - self.clearance - obj.diameter / 2
        return nominal + self.placement_error(seed)

    def placement_error(self, seed: int) -> float:
        """m, how far from where it was meant a trial's object stands (nobody places it twice
        on the same millimetre)."""
        return float(np.random.default_rng(1000 + seed).normal(0.0, self.jitter))

    def plant_config(self) -> _core.PlantConfig:
        """Servo and load cells of both plants (the seed and the object are the setup's)."""
        config = _core.PlantConfig()
        servo = config.servo
        servo.stiffness = self.servo_stiffness
        servo.continuous_effort = self.continuous_effort
        config.servo = servo
        cells = config.load_cell
        cells.rate = self.sensor_rate
        cells.latency = self.sensor_latency
        cells.noise_std = [self.noise_std, self.noise_std]
        config.load_cell = cells
        return config


_SECTIONS = {
    "placement": {"clearance": "clearance", "jitter": "jitter"},
    "table_friction": {
        "mean": "friction_mean",
        "std": "friction_std",
        "minimum": "friction_minimum",
        "kinetic_ratio": "kinetic_ratio",
    },
    "sensor": {"rate": "sensor_rate", "latency": "sensor_latency", "noise_std": "noise_std"},
    "servo": {"stiffness": "servo_stiffness", "continuous_effort": "continuous_effort"},
}
_FIELD_NAMES = {attr: f"{s}.{key}" for s, keys in _SECTIONS.items() for key, attr in keys.items()}


def load_world(path: Path | None = None) -> World:
    """The world of `path` (default: the package's config/simulation_calibration.yaml). Every
    key is required to be known; a bad value is a ValueError naming its field."""
    path = Path(path) if path is not None else resources.simulation_calibration()
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ValueError(f"{path}: cannot read the simulation calibration: {error}") from error
    if not isinstance(document, dict):
        raise ValueError(f"{path}: a mapping of sections expected")
    values: dict = {}
    for section, content in document.items():
        if section == "object_diameters":
            if not isinstance(content, dict):
                raise ValueError(f"{path}: object_diameters: a mapping of object to m")
            values["object_diameters"] = tuple(
                (str(k), _number(path, f"object_diameters.{k}", v)) for k, v in content.items()
            )
            continue
        if section not in _SECTIONS:
            known = ", ".join([*_SECTIONS, "object_diameters"])
            raise ValueError(f"{path}: unknown section '{section}' ({known})")
        if not isinstance(content, dict):
            raise ValueError(f"{path}: {section}: a mapping expected")
        for key, value in content.items():
            if key not in _SECTIONS[section]:
                known = ", ".join(_SECTIONS[section])
                raise ValueError(f"{path}: unknown key '{section}.{key}' ({known})")
            values[_SECTIONS[section][key]] = _number(path, f"{section}.{key}", value)
    world = World(**values)
    try:
        world.validate()
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from error
    return world


def _number(path: Path, field: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise ValueError(f"{path}: {field}: a finite number expected, got {value!r}")
    return float(value)
