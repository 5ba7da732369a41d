"""The TIAGo gripper, a table and an object in MuJoCo: the scene of the second plant.

Frames follow urdf/tiago_tactile_gripper.urdf: the gripper closes along y, the left finger
on +y, q = 0 closed and 0.045 m open, each sensing surface `FINGER_OFFSET` beyond its joint
position. The gripper hangs on a vertical slide joint (`lift`, its motion prescribed by the
plant, so that the contacts see the lift's velocity, which a mocap body's teleport would
hide from friction) with its fingers pointing down (-z) onto a table at z = 0; gravity is
compensated on the gripper's bodies, as TIAGo's arm holds them.

Compliance: the paper's k (Table II) is one finger's force per metre of its own travel into
the object. MuJoCo's soft contacts are defined in accelerations (their stiffness scales with
the bodies' masses), so here each fingertip pad is a body of its own on a slide joint along
the closing axis with a spring of stiffness k and a damper, and the pad-object contact is
made stiff: a contact then presents exactly k, whatever the object's mass. The load cell is
that spring (joint `<finger>_load_cell`, positive when the pad is pushed back towards its
finger): it measures the force the pad passes to the finger, k x deflection, the normal
component of the contact force in steady state, as a load cell measures through its own
deflection.

The object is a free body (it slides, rolls, tips and turns): a cylinder (the paper's three
objects), a box or a sphere, placed with offsets along (y) and across (x) the closing axis
and, for a box, a yaw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco  # off-screen: MUJOCO_GL is set by this package's __init__

from tactile_grasp_controller import _core

FINGER_OFFSET = _core.PlantConfig().finger_offset  # m, sensing surface beyond the joint (URDF)
FINGER_TRAVEL = 0.045  # m, joint range (0 closed)
PAD_DEPTH = 0.004  # m, pad thickness along the closing axis
PAD_HALF = (PAD_DEPTH / 2, 0.01, 0.012)  # m, half sizes along (closing, x, z)
FINGER_LENGTH = 0.08  # m, from the gripper frame down to the pads' centre (the URDF's 0.08)
# kg, what the lift joint moves: TIAGo's position-controlled arm does not yield to what the
# fingers hold. The plant prescribes the joint's motion by setting its velocity each step;
# the contact solver still shares each impulse between the gripper and the object by their
# masses, and the gripper's share is discarded with the next prescription. With a light
# gripper (1 kg) that loss let a held 265 g bottle creep down the pads at 2.3 mm/s.
ARM_MASS = 10000.0


@dataclass(frozen=True)
class SceneSpec:
    """What the scene holds. SI units."""

    shape: str = "cylinder"  # cylinder | box | sphere | none (the gripper alone)
    mass: float = 0.049  # kg
    size: tuple[float, ...] = (
        0.0255,
        0.05,
    )  # cylinder (radius, height); box half sizes; sphere (radius,)
    pad_stiffness: float = 1000.0  # N/m, per contact: the paper's k
    pad_damping: float = 2.0  # N s/m
    pad_mass: float = 0.005  # kg
    finger_mass: float = 0.05  # kg, the moving mass (the finger with its pad): the servo's
    table_friction: float = 0.5  # 1, object on table (MuJoCo uses one coefficient: sliding)
    pad_friction: float = 1.0  # 1, object on the pads
    offset_along: float = 0.0  # m, object centre along y (+ towards the left finger)
    offset_across: float = 0.0  # m, along x
    yaw: float = 0.0  # rad, about z (a box's)
    gripper_height: float = 0.025  # m, the pads' centre above the table
    timestep: float = 2e-4  # s

    def validate(self) -> None:
        if self.shape not in ("cylinder", "box", "sphere", "none"):
            raise ValueError(f"shape: cylinder, box, sphere or none, got {self.shape!r}")
        expected = {"cylinder": 2, "box": 3, "sphere": 1}.get(self.shape)
        if expected and (len(self.size) != expected or not all(s > 0 for s in self.size)):
            raise ValueError(f"size: {expected} positive numbers for a {self.shape}")
        for name in ("mass", "pad_stiffness", "pad_mass", "finger_mass", "timestep"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: > 0, got {getattr(self, name)!r}")
        if not self.finger_mass > self.pad_mass:
            raise ValueError("finger_mass: the finger with its pad, more than pad_mass")
        for name in ("pad_damping", "table_friction", "pad_friction"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}: >= 0, got {getattr(self, name)!r}")
        for name in ("offset_along", "offset_across", "yaw", "gripper_height"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name}: a finite number, got {getattr(self, name)!r}")

    def half_extents(self) -> tuple[float, float]:
        """m, the object's half extent along the closing axis (y) and across it (x), turned
        by its yaw."""
        if self.shape == "none":
            return 0.0, 0.0
        if self.shape != "box":
            return self.size[0], self.size[0]
        hx, hy = self.size[0], self.size[1]
        c, s = abs(math.cos(self.yaw)), abs(math.sin(self.yaw))
        return hx * s + hy * c, hx * c + hy * s

    def check_placement(self, q_left: float, q_right: float) -> None:
        """The object stands between the fingers opened to q_left, q_right (m): within their
        sensing surfaces along the closing axis and within the pads' width across it."""
        if self.shape == "none":
            return
        along, across = self.half_extents()
        if self.offset_along + along > q_left + FINGER_OFFSET or (
            -self.offset_along + along > q_right + FINGER_OFFSET
        ):
            raise ValueError(
                f"offset_along {self.offset_along} m: the object ({2 * along * 1e3:.0f} mm "
                "along the closing axis) would stand in a finger; it must fit between the open "
                f"fingers ({(q_left + q_right + 2 * FINGER_OFFSET) * 1e3:.0f} mm)"
            )
        if abs(self.offset_across) > PAD_HALF[1] + across:
            raise ValueError(
                f"offset_across {self.offset_across} m: the object would miss the pads (at "
                f"most {(PAD_HALF[1] + across) * 1e3:.0f} mm)"
            )


def object_geom(spec: SceneSpec) -> tuple[str, float]:
    """The object's geom attributes and the height of its centre above the table."""
    if spec.shape == "none":
        return "", 0.0
    if spec.shape == "cylinder":
        radius, half_height = spec.size[0], spec.size[1] / 2
        return f'type="cylinder" size="{radius} {half_height}"', half_height
    if spec.shape == "box":
        hx, hy, hz = spec.size
        return f'type="box" size="{hx} {hy} {hz}"', hz
    return f'type="sphere" size="{spec.size[0]}"', spec.size[0]


def scene_xml(spec: SceneSpec) -> str:
    spec.validate()
    geom, centre = object_geom(spec)
    stiff = 'solref="0.002 1" solimp="0.95 0.99 0.0005"'  # near-rigid: the pads' springs comply
    pads = []
    for name, sign in (("left", 1.0), ("right", -1.0)):
        # The finger slides along +y (left) or -y (right) from closed; its pad's surface faces
        # the object, FINGER_OFFSET beyond the joint position when the pad spring is relaxed.
        surface = sign * FINGER_OFFSET
        pad_centre = surface + sign * PAD_DEPTH / 2
        pads.append(f"""
      <body name="{name}_finger" pos="0 0 0" gravcomp="1">
        <joint name="gripper_{name}_finger_joint" type="slide" axis="0 {sign} 0"
               range="0 {FINGER_TRAVEL}" limited="true" damping="0" armature="0"/>
        <geom name="{name}_finger_mass" type="box" size="0.005 0.005 0.005"
              pos="0 {pad_centre + sign * 0.01} 0" mass="{spec.finger_mass - spec.pad_mass}"
              contype="0"
              conaffinity="0"/>
        <geom name="{name}_finger" type="box" size="0.009 0.003 {FINGER_LENGTH / 2}"
              pos="0 {pad_centre + sign * (PAD_DEPTH / 2 + 0.003)} {-FINGER_LENGTH / 2}"
              mass="0" contype="0" conaffinity="0" rgba="0.55 0.55 0.6 1"/>
        <body name="{name}_pad" pos="0 {pad_centre} {-FINGER_LENGTH}" gravcomp="1">
          <joint name="{name}_load_cell" type="slide" axis="0 {sign} 0"
                 stiffness="{spec.pad_stiffness}" damping="{spec.pad_damping}"
                 range="-0.001 0.03" limited="true"/>
          <geom name="{name}_pad" type="box" size="{PAD_HALF[1]} {PAD_HALF[0]} {PAD_HALF[2]}"
                rgba="0.95 0.55 0.1 1"
                mass="{spec.pad_mass}" friction="{spec.pad_friction} 0.005 0.0001" {stiff}
                condim="4"/>
          <site name="{name}_sensor" pos="0 {-sign * PAD_DEPTH / 2} 0"/>
        </body>
      </body>""")
    quat = (math.cos(spec.yaw / 2), 0.0, 0.0, math.sin(spec.yaw / 2))
    body = (
        f"""
    <body name="object" pos="{spec.offset_across} {spec.offset_along} {centre}"
          quat="{quat[0]} {quat[1]} {quat[2]} {quat[3]}">
      <freejoint name="object"/>
      <geom name="object" {geom} mass="{spec.mass}" friction="{spec.table_friction} 0.005 0.0001"
            {stiff} condim="4" rgba="0.2 0.45 0.8 1"/>
    </body>"""
        if spec.shape != "none"
        else ""
    )
    return f"""<mujoco model="tiago_gripper_scene">
  <option timestep="{spec.timestep}" gravity="0 0 -9.81" cone="elliptic" impratio="10"
          noslip_iterations="10"/>
  <default><geom condim="3"/></default>
  <visual><headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/></visual>
  <worldbody>
    <light pos="0.3 -0.3 0.6" dir="-0.4 0.4 -1" diffuse="0.6 0.6 0.6"/>
    <geom name="table" type="plane" size="0.5 0.5 0.01" rgba="0.75 0.72 0.68 1"
          friction="{spec.table_friction} 0.005 0.0001" {stiff}/>
    <body name="gripper" pos="0 0 {spec.gripper_height + FINGER_LENGTH}" gravcomp="1">
      <joint name="lift" type="slide" axis="0 0 1" damping="0"/>
      <geom name="palm" type="box" size="0.02 0.04 0.01" pos="0 0 0.01" contype="0"
            conaffinity="0" mass="{ARM_MASS}"/>{"".join(pads)}
    </body>{body}
  </worldbody>
  <actuator>
    <motor name="left_servo" joint="gripper_left_finger_joint" gear="1" ctrllimited="false"/>
    <motor name="right_servo" joint="gripper_right_finger_joint" gear="1" ctrllimited="false"/>
  </actuator>
</mujoco>"""


def build_model(spec: SceneSpec) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(scene_xml(spec))
