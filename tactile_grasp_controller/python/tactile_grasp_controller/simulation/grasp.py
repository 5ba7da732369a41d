"""One simulated grasp: the controller core (or the open-loop baseline) closing the simulated
TIAGo gripper on an object, recorded at the control rate."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tactile_grasp_controller import _core, resources
from tactile_grasp_controller.simulation.authors_controller import (
    AuthorsController,
    AuthorsParameters,
)
from tactile_grasp_controller.simulation.objects import SHAPES, ObjectSpec
from tactile_grasp_controller.simulation.run_time_events import RunTimeEvents, check_events

CONTROL_DT = 0.001  # s, the 1 kHz loop of ros_control
# The load-cell faults a setup can inject (sensor_faults), the shared pipeline's.
SENSOR_FAULTS = {
    name: _core.parse_load_cell_fault(name)
    for name in (
        "stale",
        "stuck",
        "nan",
        "bias",
        "stamp_infinite",
        "stamp_future",
        "stamp_repeated",
        "stamp_backwards",
    )
}
# The open-loop baseline (plain JTC), the authors' logic, this package's core in the paper's
# configuration and in its own (config/tiago_gripper.yaml): the order of every table's columns.
CONTROLLERS = ("baseline", "authors", "paper", "tactile")
# Where this package's configuration goes beyond the paper, the paper's values: the "paper"
# controller is the core with these put over config/tiago_gripper.yaml.
PAPER_CONFIGURATION = {
    "contact_detection": _core.ContactDetection.THRESHOLD,
    "reapproach_distance": math.inf,
    "delay_compensation": False,
    "max_sensor_latency": 0.1,
    "settle_criterion": _core.SettleCriterion.EACH_CYCLE,
    "stiffness_estimation": False,
    "proportional_cutoff": math.inf,
    "drift_compensation": _core.DriftCompensation.NONE,
    "overload_stiffness_ratio": 0.0,  # measured overloads only
    "ki": 3.2,
}
TUNING_FIELDS = ("kp", "ki", "stiffness", "noise_threshold", "mode")
CORE_CONTROLLERS = ("paper", "tactile")
# m, each sensing surface beyond its finger joint's position (the URDF's; both plants').
FINGER_OFFSET = _core.PlantConfig().finger_offset
PLANTS = ("line", "mujoco")  # the 1-D plant of the core, the MuJoCo scene


@dataclass
class GraspSetup:
    """What to grasp and how. Forces in N, lengths in m, times in s."""

    object: ObjectSpec | None
    # "tactile" (this package's core), "paper" (the core in the paper's configuration),
    # "baseline" (the trajectory alone, as plain JTC) or "authors" (the paper's own logic,
    # authors_controller.py)
    controller: str = "tactile"
    offset: float = 0.0  # object centre, + towards the left finger
    offset_across: float = 0.0  # m, object centre across the closing axis (MuJoCo plant)
    yaw: float = 0.0  # rad, the object turned about the vertical (MuJoCo plant)
    goal_force: float = 2.0
    mode: str = "finish"  # "finish" or "hold"
    kp: float | None = None  # None: the configuration's value
    ki: float | None = None
    stiffness: float | None = None  # controller k; None: the object's
    duration: float = 8.0
    close_time: float = 2.0  # the trajectory closes from q_open to 0 in this time
    q_open: float = 0.044
    seed: int = 1
    # Grasp parameters put over the controller's configuration (GraspParameters fields), e.g.
    # {"contact_detection": _core.ContactDetection.THRESHOLD}
    parameters: dict = field(default_factory=dict)
    goal_schedule: list[tuple[float, float]] = field(default_factory=list)  # (time, goal)
    # Run-time events (run_time_events.py): goal and tuning changes, preemption, cancel,
    # release, joint states that are not numbers.
    events: list[tuple] = field(default_factory=list)
    max_force: float | None = None  # N, every sensor's; None: the configuration's
    disturbances: list[tuple[float, float, float]] = field(default_factory=list)  # (t0, t1, N)
    # Load-cell faults: (t0, t1, sensor 0 left | 1 right, kind of SENSOR_FAULTS, value: N of a
    # bias, s of a stamp_future or stamp_backwards offset), active in [t0, t1).
    sensor_faults: list[tuple[float, float, int, str, float]] = field(default_factory=list)
    plant: _core.PlantConfig | None = None  # None: defaults with the object and seed
    plant_kind: str = "line"  # "line" or "mujoco"
    # Grasp and lift (MuJoCo plant): from lift_start the gripper rises lift_height at
    # lift_speed, then holds; None: no lift.
    lift_start: float | None = None
    lift_height: float = 0.10
    lift_speed: float = 0.10
    lift_acceleration: float = 1.0  # m/s^2, at the start and the end of the rise

    def validate(self) -> None:
        if self.plant_kind not in PLANTS:
            raise ValueError(f"plant '{self.plant_kind}' is not one of {PLANTS}")
        if self.controller not in CONTROLLERS:
            raise ValueError(f"controller '{self.controller}' is not one of {CONTROLLERS}")
        if self.mode not in ("finish", "hold"):
            raise ValueError(f"mode '{self.mode}' is not one of ('finish', 'hold')")
        for name in ("duration", "close_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 s")
        check_events(self.events)
        if self.events and self.controller not in CORE_CONTROLLERS:
            raise ValueError("events need one of the core's controllers (paper, tactile)")
        for i, fault in enumerate(self.sensor_faults):
            if len(fault) != 5:
                raise ValueError(f"sensor_faults[{i}]: (t0, t1, sensor, kind, value)")
            t0, t1, sensor, kind, value = fault
            numbers = (t0, t1, value)
            if not all(isinstance(x, int | float) and not isinstance(x, bool) for x in numbers):
                raise ValueError(f"sensor_faults[{i}]: t0, t1 and value are numbers")
            if isinstance(sensor, bool) or sensor not in (0, 1):
                raise ValueError(f"sensor_faults[{i}]: sensor {sensor!r} is not 0 or 1")
            if kind not in SENSOR_FAULTS:
                raise ValueError(f"sensor_faults[{i}]: kind {kind!r}, one of {list(SENSOR_FAULTS)}")
            if not (np.isfinite(value) and 0 <= t0 < t1):
                raise ValueError(f"sensor_faults[{i}]: 0 <= t0 < t1 and a finite value")
            try:
                _core.LoadCells.check_fault(SENSOR_FAULTS[kind], value)
            except ValueError as error:
                raise ValueError(f"sensor_faults[{i}]: {error}") from None
        if self.plant_kind == "line" and (self.offset_across != 0 or self.yaw != 0):
            raise ValueError(
                "offset_across and yaw need the MuJoCo plant (the 1-D plant has one axis)"
            )
        if self.object is not None and self.object.shape not in SHAPES:
            raise ValueError(f"object.shape '{self.object.shape}' is not one of {SHAPES}")
        if self.lift_start is not None:
            if self.plant_kind != "mujoco":
                raise ValueError("a lift needs the MuJoCo plant (the 1-D plant has no height)")
            if not (
                self.lift_height > 0
                and self.lift_speed > 0
                and self.lift_acceleration > 0
                and self.lift_start >= 0
            ):
                raise ValueError(
                    "lift: lift_start >= 0 s, lift_height > 0 m, lift_speed > 0 m/s, "
                    "lift_acceleration > 0 m/s^2"
                )


@dataclass
class GraspRun:
    """The recorded grasp. Arrays have one row per control cycle; 2 columns are left, right."""

    setup: GraspSetup
    time: np.ndarray
    position: np.ndarray  # m, measured joint positions
    command: np.ndarray  # m, joint commands sent to the servos
    trajectory: np.ndarray  # m, what the trajectory asked for
    force: np.ndarray  # N, true contact forces
    measured_force: np.ndarray  # N, latest published load-cell values
    sample_stamp: np.ndarray  # s, their acquisition stamps
    goal: np.ndarray  # N, per sensor goal (nan for the baseline)
    sensor_phase: np.ndarray  # 1, 2, 3 per sensor (0 for the baseline)
    joint_phase: np.ndarray
    contact: np.ndarray  # bool per sensor
    delta: np.ndarray  # m, J^+ u per joint
    closure: np.ndarray  # bool: force closure found
    closure_margin: np.ndarray
    outcome: np.ndarray  # 0 running, 1 succeeded
    events: np.ndarray  # event bits per cycle
    object_position: np.ndarray  # m
    effort: np.ndarray  # N, servo effort per finger
    external_force: np.ndarray  # N, on the object
    gap: np.ndarray  # m, between the fingertips
    stiffness: np.ndarray | None = None  # N/m, the controller's k in use (core controllers)
    rest_diameter: float = 0.0  # m, after release
    gap_at_end: float = 0.0  # m, between the fingertips at the end
    lift: np.ndarray | None = None  # m, the gripper's height above its start (MuJoCo)
    # m, from the lift's start: how far the point of the object that was between the fingers
    # has moved away from between them (slipping or turning out of the grasp)
    lift_slip: np.ndarray | None = None
    scene_qpos: np.ndarray | None = None  # the MuJoCo scene's qpos per cycle (for pictures)

    @property
    def slip(self) -> float:
        """m, the object's slip out of the fingers at the end of a lift (0: no lift)."""
        return float(self.lift_slip[-1]) if self.lift_slip is not None else 0.0

    @property
    def held(self) -> bool:
        """The lifted object stayed within 5 mm of the fingers (the issue's criterion)."""
        return self.lift is not None and self.lift[-1] > 0 and abs(self.slip) <= 0.005

    @property
    def displacement(self) -> float:
        """m, how far the object was moved (final minus initial centre)."""
        return float(self.object_position[-1] - self.object_position[0])


def _lift_profile(setup: GraspSetup) -> tuple[float, float, float]:
    """(speed reached, ramp time, rise time) of the lift's trapezoid."""
    a, v, h = setup.lift_acceleration, setup.lift_speed, setup.lift_height
    v = min(v, (a * h) ** 0.5)  # a short lift never reaches the speed
    ramp = v / a
    return v, ramp, h / v + ramp


def lift_end(setup: GraspSetup) -> float | None:
    """s, when the gripper has finished rising (None: no lift)."""
    if setup.lift_start is None:
        return None
    return setup.lift_start + _lift_profile(setup)[2]


def lift_at(t: float, setup: GraspSetup) -> float:
    """m, the gripper's rise at t: a trapezoidal profile (accelerate, lift_speed, decelerate),
    as an arm moves; a step in velocity would jerk the object out of any grasp."""
    if setup.lift_start is None or t <= setup.lift_start:
        return 0.0
    a, h = setup.lift_acceleration, setup.lift_height
    v, ramp, duration = _lift_profile(setup)
    s = min(t - setup.lift_start, duration)
    if s < ramp:
        return 0.5 * a * s * s
    if s > duration - ramp:
        return h - 0.5 * a * (duration - s) ** 2
    return 0.5 * a * ramp * ramp + v * (s - ramp)


def trajectory_at(t: float, setup: GraspSetup) -> float:
    """Closing trajectory: smooth (cosine) from q_open to 0 in close_time, as a spline would."""
    s = min(max(t / setup.close_time, 0.0), 1.0)
    return setup.q_open * 0.5 * (1.0 + np.cos(np.pi * s))


def make_parameters(setup: GraspSetup) -> _core.GraspParameters:
    parameters = _core.parameters_from_yaml_file(str(resources.gripper_config()))
    # The authors' logic takes its gains from the paper's configuration too.
    paper = setup.controller in ("paper", "authors")
    overrides = {**(PAPER_CONFIGURATION if paper else {}), **setup.parameters}
    tuning = parameters.tuning
    for name, value in overrides.items():
        if name in TUNING_FIELDS:
            setattr(tuning, name, value)
        elif name in ("tuning", "sensors") or not hasattr(parameters, name):
            raise ValueError(f"parameters: '{name}' is not a grasp parameter of this setup")
        else:
            setattr(parameters, name, value)
    if setup.kp is not None:
        tuning.kp = setup.kp
    if setup.ki is not None:
        tuning.ki = setup.ki
    if setup.stiffness is not None:
        tuning.stiffness = setup.stiffness
    elif setup.object is not None:
        tuning.stiffness = setup.object.stiffness
    tuning.mode = (
        _core.ForceControlMode.HOLD if setup.mode == "hold" else (_core.ForceControlMode.FINISH)
    )
    parameters.tuning = tuning
    sensors = parameters.sensors
    for sensor in sensors:
        sensor.goal_force = setup.goal_force
        if setup.max_force is not None:
            sensor.max_force = setup.max_force
    parameters.sensors = sensors
    errors = _core.validate(parameters)
    if errors:
        raise ValueError("; ".join(f"{f}: {m}" for f, m in errors))
    return parameters


def make_plant_config(setup: GraspSetup) -> _core.PlantConfig:
    config = setup.plant if setup.plant is not None else _core.PlantConfig()
    config.seed = setup.seed
    if setup.object is None:
        config.with_object = False
    else:
        config.object = setup.object.config(setup.offset)
    return config


def make_plant(setup: GraspSetup):
    """The plant the setup asks for, with both fingers at q_open."""
    config = make_plant_config(setup)
    if setup.plant_kind == "line":
        return _core.GripperPlant(config, setup.q_open, setup.q_open)
    from .mujoco_model import SceneSpec
    from .mujoco_plant import MujocoGripperPlant

    o = setup.object
    scene = (
        SceneSpec(shape="none")
        if o is None
        else SceneSpec(
            shape=o.shape,
            mass=o.mass,
            size=o.scene_size(),
            pad_stiffness=o.stiffness,
            pad_damping=o.damping,
            table_friction=o.static_friction,
            offset_along=setup.offset,
            offset_across=setup.offset_across,
            yaw=setup.yaw,
        )
    )
    return MujocoGripperPlant(
        scene, setup.q_open, setup.q_open, config.servo, config.load_cell, config.seed
    )


def _value_at(schedule: list[tuple[float, float]], t: float, default: float) -> float:
    value = default
    for start, v in schedule:
        if t >= start:
            value = v
    return value


def _active_fault(faults, sensor: int, t: float) -> tuple[str, float]:
    """The (kind, value) of the last listed fault of `sensor` active at t, else none."""
    active = ("none", 0.0)
    for t0, t1, s, kind, value in faults:
        if s == sensor and t0 <= t < t1:
            active = (kind, value)
    return active


def run_grasp(setup: GraspSetup, monitor=None) -> GraspRun:
    """Runs the grasp; deterministic for a given setup (seeded noise, synthetic time).
    `monitor` (an invariants.InvariantMonitor, the core's controllers only) checks every
    cycle."""
    setup.validate()
    plant = make_plant(setup)
    tactile = setup.controller in CORE_CONTROLLERS
    controller = None
    if tactile:
        urdf = resources.gripper_urdf().read_text()
        controller = _core.GraspController(make_parameters(setup), urdf)
        controller.start(0.0, [plant.position(0), plant.position(1)])
    authors = None
    if setup.controller == "authors":
        tuning = make_parameters(setup).tuning  # the same k, Kp, Ki as the core's run
        authors = AuthorsController(
            AuthorsParameters(
                threshold=tuning.noise_threshold,
                kp=tuning.kp,
                ki=tuning.ki,
                stiffness=tuning.stiffness,
                goal_force=setup.goal_force,
            )
        )

    n = round(setup.duration / CONTROL_DT)
    rec = {
        name: np.zeros((n, 2))
        for name in (
            "position",
            "command",
            "trajectory",
            "force",
            "measured_force",
            "sample_stamp",
            "goal",
            "delta",
            "effort",
        )
    }
    phases = np.zeros((n, 2), dtype=np.uint8)
    joint_phases = np.zeros((n, 2), dtype=np.uint8)
    contact = np.zeros((n, 2), dtype=bool)
    closure = np.zeros(n, dtype=bool)
    margin = np.zeros(n)
    outcome = np.zeros(n, dtype=np.uint8)
    stiffness = np.full(n, np.nan)
    events = np.zeros(n, dtype=np.uint32)
    object_position = np.zeros(n)
    external = np.zeros(n)
    gap = np.zeros(n)
    lifting = setup.lift_start is not None
    lift = np.zeros(n) if lifting else None
    lift_slip = np.zeros(n) if lifting else None
    held_point = None  # the grasp point in the object's frame, from the lift's start
    mujoco_scene = setup.plant_kind == "mujoco"
    scene_qpos = np.zeros((n, plant.model.nq)) if mujoco_scene else None
    time = np.arange(n) * CONTROL_DT
    current_goal = setup.goal_force
    faults = [("none", 0.0), ("none", 0.0)]
    scheduled = RunTimeEvents(setup, trajectory_at, monitor) if setup.events else None
    cmd = sent = [setup.q_open, setup.q_open]

    for i in range(n):
        t = time[i]
        q = [plant.position(0), plant.position(1)]
        traj = trajectory_at(t, setup)
        trajectory = [traj, traj]
        push = sum(f for t0, t1, f in setup.disturbances if t0 <= t < t1)
        plant.set_external_force(push)
        for f in range(2):
            fault = _active_fault(setup.sensor_faults, f, t)
            if fault != faults[f]:
                kind, value = fault
                plant.set_sensor_fault(f, SENSOR_FAULTS.get(kind, _core.LoadCellFault.NONE), value)
                faults[f] = fault
        if lifting:
            plant.set_lift(lift_at(t + CONTROL_DT, setup))  # where it is at the cycle's end
        samples = [plant.sample(0), plant.sample(1)]
        status = None
        if controller is not None:
            goal = _value_at(setup.goal_schedule, t, setup.goal_force)
            if goal != current_goal:
                controller.set_goal_force(0, goal)
                controller.set_goal_force(1, goal)
                current_goal = goal
            if scheduled is not None:
                scheduled.apply(t, controller, q, cmd)
                trajectory = scheduled.trajectory(t)
            if scheduled is not None and scheduled.bypassed:
                cmd = trajectory if scheduled.released else list(cmd)
            else:
                seen = scheduled.joint_state(t, q) if scheduled is not None else q
                cmd = controller.update(t, CONTROL_DT, seen, trajectory, samples)
                status = controller.status
        if status is not None:
            for f in range(2):
                s = status.sensors[f]
                j = status.joints[f]
                rec["goal"][i, f] = s.goal
                rec["delta"][i, f] = j.delta
                phases[i, f] = int(s.phase)
                joint_phases[i, f] = int(j.phase)
                contact[i, f] = s.contact
            closure[i] = status.closure.force_closure
            margin[i] = status.closure.margin
            outcome[i] = int(status.outcome)
            events[i] = status.events
            stiffness[i] = status.stiffness
        elif controller is not None:
            pass  # cancelled or released: the core does not command, nothing to record
        elif authors is not None:
            cmd = authors.update(CONTROL_DT, q, [traj, traj], [x.force for x in samples])
            for f in range(2):
                rec["goal"][i, f] = setup.goal_force
                rec["delta"][i, f] = authors.delta[f]
                phases[i, f] = joint_phases[i, f] = authors.phase(f)
                contact[i, f] = authors.contact[f]
            closure[i] = authors.force_control  # both in contact: its only condition
            outcome[i] = int(authors.succeeded)
        else:
            cmd = [traj, traj]
            rec["goal"][i, :] = np.nan
        rec["position"][i] = q
        rec["command"][i] = cmd
        rec["trajectory"][i] = trajectory
        rec["measured_force"][i] = [samples[0].force, samples[1].force]
        rec["sample_stamp"][i] = [samples[0].stamp, samples[1].stamp]
        # A command that is not a number (a violation the monitor reports) leaves the servos on
        # their last one, as the fake hardware does.
        sent = [c if math.isfinite(c) else last for c, last in zip(cmd, sent, strict=True)]
        plant.step(CONTROL_DT, sent[0], sent[1])
        rec["force"][i] = [plant.contact_force(0), plant.contact_force(1)]
        if monitor is not None:
            monitor.cycle(
                t,
                cmd,
                trajectory,
                q,
                rec["force"][i],
                status,
                faults,
                [[0], [1]],
                controlled=status is not None,
            )
        rec["effort"][i] = [plant.effort(0), plant.effort(1)]
        object_position[i] = plant.object_position
        external[i] = push
        gap[i] = plant.gap
        if mujoco_scene:
            scene_qpos[i] = plant.data.qpos
        if lifting:
            lift[i] = plant.lift
            if held_point is None and t >= setup.lift_start:
                held_point = plant.in_object_frame(plant.grasp_point)
            if held_point is not None:
                lift_slip[i] = np.linalg.norm(plant.on_object(held_point) - plant.grasp_point)

    return GraspRun(
        setup=setup,
        time=time,
        sensor_phase=phases,
        joint_phase=joint_phases,
        contact=contact,
        closure=closure,
        closure_margin=margin,
        outcome=outcome,
        events=events,
        object_position=object_position,
        external_force=external,
        gap=gap,
        stiffness=stiffness if tactile else None,
        rest_diameter=plant.rest_diameter,
        gap_at_end=plant.gap,
        lift=lift,
        lift_slip=lift_slip,
        scene_qpos=scene_qpos,
        **rec,
    )
