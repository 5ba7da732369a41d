"""Bags with synthetic grasps whose measures are known in advance, written with rosbags the way
the robot records them (action goal and result, joint states, tactile forces, optionally the
controller's grasp state).

The grasp: a goal at t = 0 whose trajectory ends at 2 s. Sensor s touches at CONTACT[s]; its
force ramps to 1.2 x GOAL in RAMP s (rise 10-90 % of the goal: RISE), holds that until
CONTACT[s] + 0.4 s (a 20 % overshoot, settled 0.4 s after the right sensor's contact, which is
force closure) and is GOAL afterwards, plus STEADY_OFFSET +- 0.01 alternating over the last
second before the result at END. The left finger's joint closes at 10 mm/s until force
closure (the right sensor's contact), so it travels 5 mm after its own contact.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rosbags.rosbag1 import Writer

from tactile_grasp_controller import messages

GOAL = 1.5  # N
CONTACT = (0.5, 1.0)  # s
END = 4.0  # s, the result
STEADY_OFFSET = 0.02  # N
RAMP = 0.2  # s
RISE = RAMP * (0.9 - 0.1) / 1.2  # s
SETTLING = 0.4  # s after force closure
TRAVEL = 0.005  # m, left finger between its contact and force closure
JOINTS = ["gripper_left_finger_joint", "gripper_right_finger_joint"]
SENSORS = ["left", "right"]
EPOCH = 1_000


def force(t: float, s: int, start: float = 0.0) -> float:
    t = t - start
    if t < CONTACT[s]:
        return 0.0
    if t < CONTACT[s] + RAMP:
        return 1.2 * GOAL * (t - CONTACT[s]) / RAMP
    if t < CONTACT[s] + SETTLING:
        return 1.2 * GOAL
    value = GOAL
    if t >= END - 1.0:
        value += STEADY_OFFSET + (0.01 if round(t * 100) % 2 else -0.01)
    return value


def left_joint(t: float, start: float = 0.0) -> float:
    t = t - start
    return 0.04 - 0.01 * min(max(t, 0.0), CONTACT[1])


class BagBuilder:
    def __init__(self, path: Path):
        self.store = messages.typestore()
        self.types = self.store.types
        self.writer = Writer(path)
        self.writer.open()
        self.connections = {}

    epoch = EPOCH  # s, bag time of t = 0

    def _time(self, t):
        ns = round((self.epoch + t) * 1e9)
        return self.types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)

    def _header(self, t):
        return self.types["std_msgs/msg/Header"](seq=0, stamp=self._time(t), frame_id="")

    def write(self, topic, msgtype, t, message):
        if topic not in self.connections:
            self.connections[topic] = self.writer.add_connection(
                topic, msgtype, typestore=self.store
            )
        raw = self.store.serialize_ros1(message, msgtype)
        self.writer.write(self.connections[topic], round((self.epoch + t) * 1e9), raw)

    def trajectory(self, t, end_positions, duration):
        types = self.types
        point = types["trajectory_msgs/msg/JointTrajectoryPoint"](
            positions=np.asarray(end_positions, dtype=float),
            velocities=np.zeros(0),
            accelerations=np.zeros(0),
            effort=np.zeros(0),
            time_from_start=types["builtin_interfaces/msg/Duration"](sec=int(duration), nanosec=0),
        )
        return types["trajectory_msgs/msg/JointTrajectory"](
            header=self._header(t), joint_names=JOINTS, points=[point]
        )

    def goal(self, t, end_positions, duration=2, goal_id=None):
        types = self.types
        self.goal_id = goal_id or f"goal-{t}"
        goal = types["control_msgs/msg/FollowJointTrajectoryGoal"](
            trajectory=self.trajectory(t, end_positions, duration),
            path_tolerance=[],
            goal_tolerance=[],
            goal_time_tolerance=types["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
        )
        message = types[messages.ACTION_GOAL](
            header=self._header(t),
            goal_id=types["actionlib_msgs/msg/GoalID"](stamp=self._time(t), id=self.goal_id),
            goal=goal,
        )
        self.write(
            "/gripper_controller/follow_joint_trajectory/goal", messages.ACTION_GOAL, t, message
        )

    def result(self, t, code=0, status=3, goal_id=None, text="", error_string=""):
        """The result of `goal_id` (default: the last goal); status as actionlib's GoalStatus."""
        types = self.types
        goal_id = self.goal_id if goal_id is None else goal_id
        message = types[messages.ACTION_RESULT](
            header=self._header(t),
            status=types["actionlib_msgs/msg/GoalStatus"](
                goal_id=types["actionlib_msgs/msg/GoalID"](stamp=self._time(t), id=goal_id),
                status=status,
                text=text,
            ),
            result=types["control_msgs/msg/FollowJointTrajectoryResult"](
                error_code=code, error_string=error_string
            ),
        )
        self.write(
            "/gripper_controller/follow_joint_trajectory/result", messages.ACTION_RESULT, t, message
        )

    def tactile(self, t, forces, topic="/tactile_forces"):
        message = self.types[messages.own_type("TactileForces")](
            header=self._header(t), names=SENSORS, forces=np.asarray(forces, dtype=float)
        )
        self.write(topic, messages.own_type("TactileForces"), t, message)

    def joints(self, t, positions):
        message = self.types["sensor_msgs/msg/JointState"](
            header=self._header(t),
            name=JOINTS,
            position=np.asarray(positions, dtype=float),
            velocity=np.zeros(2),
            effort=np.zeros(2),
        )
        self.write("/joint_states", "sensor_msgs/msg/JointState", t, message)

    def grasp_state(self, t, forces, contact, closure, goal=GOAL):
        message = self.types[messages.own_type("GraspState")](
            header=self._header(t),
            sensor_names=SENSORS,
            sensor_phase=np.zeros(2, dtype=np.uint8),
            contact=np.asarray(contact, dtype=bool),
            stale=np.zeros(2, dtype=bool),
            force=np.asarray(forces, dtype=float),
            goal=np.full(2, goal),
            error=np.zeros(2),
            joint_names=JOINTS,
            joint_phase=np.zeros(2, dtype=np.uint8),
            command=np.zeros(2),
            delta=np.zeros(2),
            force_closure=bool(closure),
            closure_margin=0.0,
            closure_pending=False,
            outcome=0,
            events=0,
            invalid=np.zeros(2, dtype=bool),
            rejected_samples=np.zeros(2, dtype=np.uint32),
            stiffness=1000.0,
        )
        self.write("/gripper_controller/grasp_state", messages.own_type("GraspState"), t, message)

    def close(self):
        self.writer.close()


def write_grasp_bag(
    path: Path,
    with_state: bool = True,
    start: float = 0.0,
    release: bool = False,
    topics=("tactile", "joints", "state"),
    tactile_topic: str = "/tactile_forces",
) -> Path:
    """One synthetic grasp starting at `start` (and, with `release`, an opening goal after
    it during which the forces fall back to zero)."""
    bag = BagBuilder(path)
    bag.goal(start, [0.0, 0.0])
    stop = start + END + (2.0 if release else 0.0)
    for k in range(round((stop - start) * 100) + 1):
        t = start + k * 0.01
        releasing = release and t - start > END + 1e-9
        forces = [0.0 if releasing else force(t, s, start) for s in range(2)]
        if "tactile" in topics:
            bag.tactile(t, forces, tactile_topic)
        if "joints" in topics:
            bag.joints(t, [left_joint(t, start), 0.03])
        if with_state and "state" in topics:
            contact = [not releasing and t - start >= CONTACT[s] for s in range(2)]
            bag.grasp_state(t, forces, contact, all(contact))
        if abs(t - (start + END)) < 1e-9:
            bag.result(t)
            if release:
                bag.goal(t + 0.005, [0.045, 0.045])
    bag.close()
    return path


def write_grasps_bag(path: Path, count: int, with_state: bool = True) -> Path:
    """`count` synthetic grasps back to back, one every END + 1 s, each with its result."""
    bag = BagBuilder(path)
    for g in range(count):
        start = g * (END + 1.0)
        bag.goal(start, [0.0, 0.0])
        for k in range(round(END * 100) + 1):
            t = start + k * 0.01
            forces = [force(t, s, start) * (1.0 + 0.1 * g) for s in range(2)]
            bag.tactile(t, forces)
            bag.joints(t, [left_joint(t, start), 0.03])
            if with_state:
                contact = [t - start >= CONTACT[s] for s in range(2)]
                bag.grasp_state(t, forces, contact, all(contact))
        bag.result(start + END)
        for k in range(1, 100):  # the fingers open, forces off
            t = start + END + k * 0.01
            bag.tactile(t, [0.0, 0.0])
    bag.close()
    return path


def unfinished(bag: Path, path: Path, keep: int = 5000) -> Path:
    """The first `keep` bytes of `bag` as rosbag leaves a recording still open: a .bag.active
    whose file header has index_pos 0 (rosbag fills it in when it closes the bag)."""
    data = bytearray(bag.read_bytes()[:keep])
    at = data.index(b"index_pos=") + len(b"index_pos=")
    data[at : at + 8] = bytes(8)
    path.write_bytes(bytes(data))
    return path
