"""The paper's objects (Table II), a box and a sphere, as plant configurations."""

from __future__ import annotations

from dataclasses import dataclass

from tactile_grasp_controller import _core

SHAPES = ("cylinder", "box", "sphere")


@dataclass(frozen=True)
class ObjectSpec:
    """An object standing on the table. SI units; `stiffness` is also the controller's k
    (Table II). `diameter` is its width along the closing axis (a box's, unturned); the 1-D
    plant sees only that width."""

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
    shape: str = "cylinder"  # one of SHAPES (the MuJoCo plant's)
    depth: float = 0.0  # m, a box's extent across the closing axis

    def scene_size(self) -> tuple[float, ...]:
        """The MuJoCo geom's size: cylinder (radius, height), box half sizes (across, along,
        up), sphere (radius,)."""
        if self.shape == "box":
            return (self.depth / 2, self.diameter / 2, self.height / 2)
        if self.shape == "sphere":
            return (self.diameter / 2,)
        return (self.diameter / 2, self.height)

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

# Beyond the paper (this simulation's): a small cardboard box, which turns with a yaw, and a
# rubber ball, which rolls.
BOX = ObjectSpec("box", 0.080, 0.050, 1500.0, 3.0, 0.006, height=0.10, shape="box", depth=0.07)
BALL = ObjectSpec("ball", 0.060, 0.060, 1500.0, 3.0, 0.006, height=0.06, shape="sphere")

OBJECTS = {o.name: o for o in (STYROFOAM, TAPE_ROLL, GLASS_BOTTLE, BOX, BALL)}
