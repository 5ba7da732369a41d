"""Writes a simulated grasp as a ROS 1 bag with the topics and types of the robot, so that
one analysis reads simulated and real runs alike. Uncompressed (ROS's rosbag cannot read
rosbags' LZ4), written to a temporary name and renamed when complete."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from rosbags.rosbag1 import Writer

from tactile_grasp_controller import messages
from tactile_grasp_controller.simulation.grasp import CORE_CONTROLLERS, GraspRun, trajectory_at

JOINT_NAMES = ["gripper_left_finger_joint", "gripper_right_finger_joint"]
SENSOR_NAMES = ["left", "right"]

TOPIC_JOINT_STATES = "/joint_states"
TOPIC_TACTILE = "/tactile_forces"
TOPIC_GRASP_STATE = "/gripper_controller/grasp_state"
TOPIC_CONTROLLER_STATE = "/gripper_controller/state"
TOPIC_COMMAND = "/gripper_controller/command"
TOPIC_OBJECT = "/simulation/object"

STATE_PERIOD = 10  # control cycles between state messages (100 Hz)
EPOCH = 1_700_000_000  # s, bag time of t = 0; fixed so that the same run gives the same bag


def _header_stamp(stamps, t: float) -> float:
    """The newer of the sensors' stamps; a ROS time cannot be infinite (an injected stamp
    fault): the finite one, else the cycle's time."""
    finite = stamps[np.isfinite(stamps)]
    return float(finite.max()) if finite.size else float(t)


def _stamp(store, t: float):
    ns = round((EPOCH + t) * 1e9)
    return store.types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def _header(store, t: float, seq: int, frame: str = "gripper_link"):
    return store.types["std_msgs/msg/Header"](seq=seq, stamp=_stamp(store, t), frame_id=frame)


def _point(store, positions, t_from_start: float = 0.0):
    duration = store.types["builtin_interfaces/msg/Duration"]
    ns = round(t_from_start * 1e9)
    return store.types["trajectory_msgs/msg/JointTrajectoryPoint"](
        positions=np.asarray(positions, dtype=np.float64),
        velocities=np.zeros(0),
        accelerations=np.zeros(0),
        effort=np.zeros(0),
        time_from_start=duration(sec=ns // 10**9, nanosec=ns % 10**9),
    )


class _Topics:
    def __init__(self, writer: Writer, store):
        self.writer, self.store, self.connections, self.seq = writer, store, {}, {}

    def add(self, topic: str, msgtype: str) -> None:
        self.connections[topic] = self.writer.add_connection(topic, msgtype, typestore=self.store)
        self.seq[topic] = 0

    def write(self, topic: str, t: float, message) -> None:
        connection = self.connections[topic]
        raw = self.store.serialize_ros1(message, connection.msgtype)
        self.writer.write(connection, round((EPOCH + t) * 1e9), raw)
        self.seq[topic] += 1


def write_bag(run: GraspRun, path: Path) -> Path:
    """Writes `run` to `path` (a .bag file); returns the path."""
    store = messages.typestore()
    types = store.types
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    if partial.exists():
        partial.unlink()
    tactile = run.setup.controller in CORE_CONTROLLERS

    with Writer(partial) as writer:
        topics = _Topics(writer, store)
        topics.add(TOPIC_JOINT_STATES, "sensor_msgs/msg/JointState")
        topics.add(TOPIC_TACTILE, messages.own_type("TactileForces"))
        topics.add(TOPIC_CONTROLLER_STATE, messages.CONTROLLER_STATE)
        topics.add(TOPIC_COMMAND, "trajectory_msgs/msg/JointTrajectory")
        topics.add(TOPIC_OBJECT, messages.own_type("SimulatedObject"))
        if tactile:
            topics.add(TOPIC_GRASP_STATE, messages.own_type("GraspState"))

        # The goal trajectory, as a client would send it on the command topic.
        setup = run.setup
        waypoints = np.linspace(0.0, setup.close_time, 11)
        points = [_point(store, [trajectory_at(w, setup)] * 2, w) for w in waypoints]
        topics.write(
            TOPIC_COMMAND,
            0.0,
            types["trajectory_msgs/msg/JointTrajectory"](
                header=_header(store, 0.0, 0), joint_names=JOINT_NAMES, points=points
            ),
        )

        last_stamp = np.full(2, -np.inf)
        for i, t in enumerate(run.time):
            # A tactile message whenever the driver produced a new sample.
            stamps = run.sample_stamp[i]
            if stamps[0] >= 0 and np.any(stamps > last_stamp):
                last_stamp = stamps.copy()
                topics.write(
                    TOPIC_TACTILE,
                    t,
                    types[messages.own_type("TactileForces")](
                        header=_header(store, _header_stamp(stamps, t), topics.seq[TOPIC_TACTILE]),
                        names=SENSOR_NAMES,
                        forces=run.measured_force[i].astype(np.float64),
                    ),
                )
            if i % STATE_PERIOD:
                continue
            velocity = (
                (run.position[i] - run.position[i - 1]) / (t - run.time[i - 1])
                if i
                else np.zeros(2)
            )
            topics.write(
                TOPIC_JOINT_STATES,
                t,
                types["sensor_msgs/msg/JointState"](
                    header=_header(store, t, topics.seq[TOPIC_JOINT_STATES], ""),
                    name=JOINT_NAMES,
                    position=run.position[i].astype(np.float64),
                    velocity=np.asarray(velocity, dtype=np.float64),
                    effort=run.effort[i].astype(np.float64),
                ),
            )
            topics.write(
                TOPIC_CONTROLLER_STATE,
                t,
                types[messages.CONTROLLER_STATE](
                    header=_header(store, t, topics.seq[TOPIC_CONTROLLER_STATE]),
                    joint_names=JOINT_NAMES,
                    desired=_point(store, run.command[i]),
                    actual=_point(store, run.position[i]),
                    error=_point(store, run.command[i] - run.position[i]),
                ),
            )
            topics.write(
                TOPIC_OBJECT,
                t,
                types[messages.own_type("SimulatedObject")](
                    header=_header(store, t, topics.seq[TOPIC_OBJECT]),
                    position=float(run.object_position[i]),
                    rest_diameter=float(run.rest_diameter),
                    external_force=float(run.external_force[i]),
                    contact_forces=run.force[i].astype(np.float64),
                    gap=float(run.gap[i]),
                ),
            )
            if tactile:
                topics.write(
                    TOPIC_GRASP_STATE,
                    t,
                    types[messages.own_type("GraspState")](
                        header=_header(store, t, topics.seq[TOPIC_GRASP_STATE]),
                        sensor_names=SENSOR_NAMES,
                        sensor_phase=run.sensor_phase[i].astype(np.uint8),
                        contact=run.contact[i].astype(np.bool_),
                        stale=np.zeros(2, dtype=np.bool_),
                        force=run.measured_force[i].astype(np.float64),
                        goal=run.goal[i].astype(np.float64),
                        error=(run.goal[i] - run.measured_force[i]).astype(np.float64),
                        joint_names=JOINT_NAMES,
                        joint_phase=run.joint_phase[i].astype(np.uint8),
                        command=run.command[i].astype(np.float64),
                        delta=run.delta[i].astype(np.float64),
                        force_closure=bool(run.closure[i]),
                        closure_margin=float(run.closure_margin[i]),
                        closure_pending=False,
                        outcome=int(run.outcome[i]),
                        events=int(
                            np.bitwise_or.reduce(run.events[max(0, i - STATE_PERIOD + 1) : i + 1])
                        ),
                        invalid=np.zeros(2, dtype=np.bool_),
                        rejected_samples=np.zeros(2, dtype=np.uint32),
                        stiffness=float(run.stiffness[i]) if run.stiffness is not None else 0.0,
                    ),
                )
    os.replace(partial, path)
    return path
