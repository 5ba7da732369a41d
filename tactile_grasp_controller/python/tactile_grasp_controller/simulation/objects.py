"""The paper's objects (Table II) as plant configurations."""

from __future__ import annotations

from dataclasses import dataclass

from tactile_grasp_controller import _core


@dataclass(frozen=True)
class ObjectSpec:
    """A cylinder on the table. SI units; `stiffness` is also the controller's k (Table II)."""

    name: str
    mass: float  # kg
    diameter: float  # m
    stiffness: float  # N/m
    damping: float  # N s/m
    elastic_limit: float  # m of diameter compression before permanent deformation
    hardening: float = 0.2  # 1, tangent stiffness after yield / stiffness
    static_friction: float = 0.5
    kinetic_friction: float = 0.4
    height: float = 0.05  # m, standing (the MuJoCo plant's; the 1-D plant has no height)

    def config(self, offset: float = 0.0) -> _core.ObjectConfig:
        c = _core.ObjectConfig()
        c.mass = self.mass
        c.diameter = self.diameter
        c.stiffness = self.stiffness
        c.damping = self.damping
        c.elastic_limit = self.elastic_limit
        c.hardening = self.hardening
        c.static_friction = self.static_friction
        c.kinetic_friction = self.kinetic_friction
        c.offset = offset
        return c


# Masses and stiffnesses are the paper's; diameters of the styrofoam cylinder and the bottle,
# the heights, the damping, friction and elastic limits are this simulation's assumptions.
STYROFOAM = ObjectSpec("styrofoam", 0.002, 0.050, 800.0, 0.3, 0.004)
TAPE_ROLL = ObjectSpec("tape_roll", 0.049, 0.051, 1000.0, 2.0, 0.004, hardening=0.2)
GLASS_BOTTLE = ObjectSpec(
    "glass_bottle", 0.265, 0.058, 2500.0, 5.0, 0.020, hardening=0.9, height=0.15
)

OBJECTS = {o.name: o for o in (STYROFOAM, TAPE_ROLL, GLASS_BOTTLE)}
