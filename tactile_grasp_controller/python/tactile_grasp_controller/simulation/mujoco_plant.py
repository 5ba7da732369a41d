"""The second plant: the MuJoCo scene (mujoco_model.py) driven by the same finger servos and
read by the same load cells as the 1-D plant (the core's `FingerServo` and `LoadCells`, one
implementation for both). Its interface is `_core.GripperPlant`'s where the experiments use
it: `step(dt, command_left, command_right)`, the fingers' state, the true contact forces and
the published samples.

Each physics step: the load cells see the pads' forces at the current time, each servo gives
its effort for its command, MuJoCo advances, and the finger moves on with its velocity
within the servo's limit, as the 1-D plant integrates it.
"""

from __future__ import annotations

import math

import mujoco

from tactile_grasp_controller import _core

from .mujoco_model import FINGER_OFFSET, SceneSpec, build_model

FINGERS = ("left", "right")
MAX_STEP = _core.GripperPlant.MAX_STEP  # s, per step() call: bounded work, as the 1-D plant's
MAX_LIFT = 1.0  # m, how far the arm may take the gripper up or down


def _finger(finger: int) -> int:
    if finger not in (0, 1):
        raise IndexError(f"finger {finger}: 0 (left) or 1 (right)")
    return finger


class MujocoGripperPlant:
    def __init__(
        self,
        scene: SceneSpec,
        q0_left: float,
        q0_right: float,
        servo: _core.FingerServoConfig | None = None,
        load_cell: _core.LoadCellConfig | None = None,
        seed: int = 1,
    ):
        servo = servo or _core.FingerServoConfig()
        load_cell = load_cell or _core.LoadCellConfig()
        # The servo and load cells are validated as the 1-D plant's (one validation, the core's):
        # InvalidPlantConfig names the field.
        check = _core.PlantConfig()
        check.servo, check.load_cell, check.with_object = servo, load_cell, False
        _core.validate_plant_config(check, q0_left, q0_right)
        if abs(servo.finger_mass - scene.finger_mass) > 1e-12:
            raise ValueError(
                f"servo.finger_mass {servo.finger_mass} kg is not the scene's moving finger mass "
                f"{scene.finger_mass} kg: the servo's damping is set for the mass it moves"
            )
        for q in (q0_left, q0_right):
            if not servo.lower_limit <= q <= servo.upper_limit:
                raise ValueError(f"initial finger position {q} m: outside the joint limits")
        self.model = build_model(scene)  # validates the scene
        scene.check_placement(q0_left, q0_right)
        self.scene = scene
        self.data = mujoco.MjData(self.model)
        self._joints = [self.model.joint(f"gripper_{f}_finger_joint") for f in FINGERS]
        self._cells = [self.model.joint(f"{f}_load_cell") for f in FINGERS]
        for joint, q in zip(self._joints, (q0_left, q0_right), strict=True):
            self.data.qpos[joint.qposadr[0]] = q
        mujoco.mj_forward(self.model, self.data)
        self.servos = [_core.FingerServo(servo), _core.FingerServo(servo)]
        self.load_cells = _core.LoadCells(load_cell, seed)
        self.time = 0.0
        self.external_force = 0.0  # N, on the object along +y (the closing axis)
        self._lift = self.model.joint("lift")
        self._lift_target = 0.0  # m, where set_lift asked the gripper to be

    def step(self, dt: float, command_left: float, command_right: float) -> None:
        """Advances by dt (s) holding the commands (m, joint positions). ValueError for a dt
        outside (0, MAX_STEP] or a command that is not finite, the plant unchanged."""
        if not (math.isfinite(dt) and 0 < dt <= MAX_STEP):
            raise ValueError(
                f"plant step: dt = {dt:g} s must be in (0, {MAX_STEP:g}] s (for a longer time, "
                "call step again)"
            )
        if not (math.isfinite(command_left) and math.isfinite(command_right)):
            raise ValueError("plant step: command_left and command_right must be finite (m)")
        h = self.model.opt.timestep
        commands = (command_left, command_right)
        substeps = max(1, round(dt / h))
        lift_p, lift_v = self._lift.qposadr[0], self._lift.dofadr[0]
        lift_speed = (self._lift_target - self.data.qpos[lift_p]) / (substeps * h)
        for _ in range(substeps):
            # The lift's prescribed motion: its velocity is set before each step, so the
            # contacts and friction act on it, and its position follows it exactly.
            lift_from = self.data.qpos[lift_p]
            self.data.qvel[lift_v] = lift_speed
            left, right = self.contact_force(0), self.contact_force(1)
            self.load_cells.update(self.time, 0.5 * h, left, right)
            for f in range(2):
                q, v = self.position(f), self.velocity(f)
                self.data.ctrl[f] = self.servos[f].effort(h, commands[f], q, v)
            before = [self.position(f) for f in range(2)]
            if self.scene.shape != "none":
                self.data.xfrc_applied[self.model.body("object").id, :3] = (
                    0.0,
                    self.external_force,
                    0.0,
                )
            mujoco.mj_step(self.model, self.data)
            # The velocity limit, as the 1-D plant integrates it: the finger moves on with the
            # limited velocity (MuJoCo has already moved it with the unlimited one), and stops
            # at a joint limit.
            for f, joint in enumerate(self._joints):
                a, p = joint.dofadr[0], joint.qposadr[0]
                v = self.servos[f].limit_velocity(self.data.qvel[a])
                q = before[f] + h * v
                lower, upper = self.model.jnt_range[joint.id]
                if not lower <= q <= upper:
                    q, v = min(max(q, lower), upper), 0.0
                self.data.qpos[p], self.data.qvel[a] = q, v
            self.data.qpos[lift_p] = lift_from + h * lift_speed
            self.data.qvel[lift_v] = lift_speed
            self.time += h

    def position(self, finger: int) -> float:
        return float(self.data.qpos[self._joints[_finger(finger)].qposadr[0]])

    def velocity(self, finger: int) -> float:
        return float(self.data.qvel[self._joints[_finger(finger)].dofadr[0]])

    def effort(self, finger: int) -> float:
        return self.servos[_finger(finger)].last_effort

    def effort_limit(self, finger: int) -> float:
        return self.servos[_finger(finger)].effort_limit

    def contact_force(self, finger: int) -> float:
        """N, the true normal force the pad passes to its load cell: k x deflection."""
        deflection = float(self.data.qpos[self._cells[_finger(finger)].qposadr[0]])
        return max(0.0, self.scene.pad_stiffness * deflection)

    def sample(self, finger: int):
        return self.load_cells.sample(finger)

    def set_sensor_fault(self, finger: int, fault, value: float = 0.0) -> None:
        """A fault of the load cell's chain (`_core.LoadCellFault`), as on the 1-D plant."""
        self.load_cells.set_fault(finger, fault, value)

    def set_lift(self, height: float) -> None:
        """The gripper is to be `height` m above where it started by the end of the next
        step(); it moves there at a constant speed, as a prescribed motion. ValueError for a
        height that is not finite or beyond MAX_LIFT."""
        if not (math.isfinite(height) and abs(height) <= MAX_LIFT):
            raise ValueError(f"lift height {height} m: a finite number within +-{MAX_LIFT} m")
        self._lift_target = height

    @property
    def lift(self) -> float:
        return float(self.data.qpos[self._lift.qposadr[0]])

    def set_external_force(self, force: float) -> None:
        """N along +y on the object's centre (a person pushing it), held until changed."""
        if not math.isfinite(force):
            raise ValueError("external force must be finite (N)")
        self.external_force = force

    @property
    def object_pose(self):
        """The object's centre (x, y, z, m) and orientation (w, x, y, z); None without one."""
        if self.scene.shape == "none":
            return None
        body = self.model.body("object").id
        return self.data.xpos[body].copy(), self.data.xquat[body].copy()

    @property
    def grasp_point(self):
        """m, the midpoint between the two sensing surfaces (world)."""
        sites = [self.data.site_xpos[self.model.site(f"{f}_sensor").id] for f in FINGERS]
        return 0.5 * (sites[0] + sites[1])

    def in_object_frame(self, point):
        """`point` (world) in the object's frame: where it sits on the object."""
        body = self.model.body("object").id
        return self.data.xmat[body].reshape(3, 3).T @ (point - self.data.xpos[body])

    def on_object(self, local):
        """The world position of a point given in the object's frame."""
        body = self.model.body("object").id
        return self.data.xmat[body].reshape(3, 3) @ local + self.data.xpos[body]

    @property
    def object_position(self) -> float:
        """m, the object's centre along the closing axis (y), as the 1-D plant reports it."""
        pose = self.object_pose
        return float(pose[0][1]) if pose is not None else 0.0

    @property
    def gap(self) -> float:
        """m, between the pads' relaxed surfaces."""
        return self.position(0) + self.position(1) + 2 * FINGER_OFFSET

    @property
    def rest_diameter(self) -> float:
        """m, the object's width across the fingers (a rigid body: it does not deform)."""
        shape, size = self.scene.shape, self.scene.size
        if shape == "none":
            return 0.0
        return 2 * (size[1] if shape == "box" else size[0])
