"""Bags written by Debian's rosbag as a TIAGo records them: `/joint_states` with all 14 of the
robot's joints (the arm's first), the JTC state of the gripper controller, the tactile forces,
the grasp state, and the FollowJointTrajectory action's goals and results with actionlib's
goal ids, preemptions and goal steps. Each grasp's forces and finger motion are known in
advance (synthetic_bags' profile), so every measure has a ground truth.

The messages are serialised with rosbags (Debian's Python has no control_msgs) and written by
`rosbag.Bag.write(..., raw=True)` in Debian's /usr/bin/python3: the bag's records, chunks and
index are rosbag's own.
"""

from __future__ import annotations

import pickle
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import synthetic_bags as sb

from tactile_grasp_controller import messages

TIAGO_JOINTS = [  # the order of a TIAGo's /joint_states
    "arm_1_joint",
    "arm_2_joint",
    "arm_3_joint",
    "arm_4_joint",
    "arm_5_joint",
    "arm_6_joint",
    "arm_7_joint",
    "gripper_left_finger_joint",
    "gripper_right_finger_joint",
    "head_1_joint",
    "head_2_joint",
    "torso_lift_joint",
    "wheel_left_joint",
    "wheel_right_joint",
]
GRIPPER = sb.JOINTS
EPOCH = 1_700_000_000.0  # s: a robot's wall clock

WRITER = """
import pickle, sys
import rosbag, rospy

class Definition:  # what rosbag reads of a message class: its definition and md5
    def __init__(self, msgtype, text, md5):
        self._type, self._full_text, self._md5sum = msgtype, text, md5

records, compression = pickle.load(open(sys.argv[1], "rb"))
bag = rosbag.Bag(sys.argv[2], "w", compression=compression)
for topic, msgtype, md5, text, ns, raw in records:
    definition = Definition(msgtype, text, md5)
    bag.write(topic, (msgtype, raw, md5, definition), rospy.Time(nsecs=ns), raw=True)
bag.close()
"""


@dataclass
class Session:
    """Messages of a recording in time order, then written by Debian's rosbag."""

    records: list = field(default_factory=list)

    def __post_init__(self):
        self.store = messages.typestore()
        self.types = self.store.types
        self._definitions = {}

    def _time(self, t):
        ns = round((EPOCH + t) * 1e9)
        return self.types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)

    def _header(self, t):
        return self.types["std_msgs/msg/Header"](seq=0, stamp=self._time(t), frame_id="")

    def add(self, topic: str, msgtype: str, t: float, message) -> None:
        if msgtype not in self._definitions:
            self._definitions[msgtype] = self.store.generate_msgdef(msgtype, ros_version=1)
        text, md5 = self._definitions[msgtype]
        raw = bytes(self.store.serialize_ros1(message, msgtype))
        ros1 = msgtype.replace("/msg/", "/")
        self.records.append((topic, ros1, md5, text, round((EPOCH + t) * 1e9), raw))

    def goal(self, t: float, goal_id: str, duration: float = 2.0) -> None:
        types = self.types
        point = types["trajectory_msgs/msg/JointTrajectoryPoint"](
            positions=np.zeros(2),
            velocities=np.zeros(0),
            accelerations=np.zeros(0),
            effort=np.zeros(0),
            time_from_start=types["builtin_interfaces/msg/Duration"](
                sec=int(duration), nanosec=round((duration % 1) * 1e9)
            ),
        )
        trajectory = types["trajectory_msgs/msg/JointTrajectory"](
            header=self._header(t), joint_names=GRIPPER, points=[point]
        )
        goal = types["control_msgs/msg/FollowJointTrajectoryGoal"](
            trajectory=trajectory,
            path_tolerance=[],
            goal_tolerance=[],
            goal_time_tolerance=types["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
        )
        message = types[messages.ACTION_GOAL](
            header=self._header(t),
            goal_id=types["actionlib_msgs/msg/GoalID"](stamp=self._time(t), id=goal_id),
            goal=goal,
        )
        self.add(
            "/gripper_controller/follow_joint_trajectory/goal", messages.ACTION_GOAL, t, message
        )

    def result(self, t: float, goal_id: str, status: int, code: int = 0, text: str = "") -> None:
        types = self.types
        message = types[messages.ACTION_RESULT](
            header=self._header(t),
            status=types["actionlib_msgs/msg/GoalStatus"](
                goal_id=types["actionlib_msgs/msg/GoalID"](stamp=self._time(t), id=goal_id),
                status=status,
                text=text,
            ),
            result=types["control_msgs/msg/FollowJointTrajectoryResult"](
                error_code=code, error_string=""
            ),
        )
        self.add(
            "/gripper_controller/follow_joint_trajectory/result", messages.ACTION_RESULT, t, message
        )

    def joint_states(self, t: float, gripper: tuple[float, float], names=TIAGO_JOINTS) -> None:
        # Every joint other than the fingers sits at a distinct, recognisable angle.
        positions = [
            gripper[GRIPPER.index(n)] if n in GRIPPER else 0.1 * (k + 1)
            for k, n in enumerate(names)
        ]
        message = self.types["sensor_msgs/msg/JointState"](
            header=self._header(t),
            name=list(names),
            position=np.asarray(positions, dtype=float),
            velocity=np.zeros(len(names)),
            effort=np.zeros(len(names)),
        )
        self.add("/joint_states", "sensor_msgs/msg/JointState", t, message)

    def controller_state(self, t: float, desired: tuple[float, float]) -> None:
        types = self.types

        def point(values):
            return types["trajectory_msgs/msg/JointTrajectoryPoint"](
                positions=np.asarray(values, dtype=float),
                velocities=np.zeros(2),
                accelerations=np.zeros(0),
                effort=np.zeros(0),
                time_from_start=types["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
            )

        message = types[messages.CONTROLLER_STATE](
            header=self._header(t),
            joint_names=GRIPPER,
            desired=point(desired),
            actual=point(desired),
            error=point([0.0, 0.0]),
        )
        self.add("/gripper_controller/state", messages.CONTROLLER_STATE, t, message)

    def tactile(self, t: float, forces) -> None:
        kind = messages.own_type("TactileForces")
        message = self.types[kind](
            header=self._header(t), names=sb.SENSORS, forces=np.asarray(forces, dtype=float)
        )
        self.add("/tactile_forces", kind, t, message)

    def grasp_state(self, t: float, forces, contact, closure: bool, goal: float) -> None:
        kind = messages.own_type("GraspState")
        message = self.types[kind](
            header=self._header(t),
            sensor_names=sb.SENSORS,
            sensor_phase=np.zeros(2, dtype=np.uint8),
            contact=np.asarray(contact, dtype=bool),
            stale=np.zeros(2, dtype=bool),
            force=np.asarray(forces, dtype=float),
            goal=np.full(2, goal),
            error=np.zeros(2),
            joint_names=GRIPPER,
            joint_phase=np.zeros(2, dtype=np.uint8),
            command=np.zeros(2),
            delta=np.zeros(2),
            force_closure=closure,
            closure_margin=0.0,
            closure_pending=False,
            outcome=0,
            events=0,
            invalid=np.zeros(2, dtype=bool),
            rejected_samples=np.zeros(2, dtype=np.uint32),
            stiffness=1000.0,
        )
        self.add("/gripper_controller/grasp_state", kind, t, message)

    def grasp(
        self,
        start: float,
        until: float,
        goal=lambda t: sb.GOAL,
        force=sb.force,
        state: bool = True,
        rate: float = 100.0,
    ) -> None:
        """The streams of one grasp from its goal at `start` to `until` (s, bag time): the
        left finger closes 10 mm/s until the right sensor's contact (5 mm after its own)."""
        for k in range(round((until - start) * rate)):
            t = start + k / rate
            forces = [force(t, s, start) for s in range(2)]
            left = sb.left_joint(t, start)
            self.joint_states(t + 0.0003, (left, 0.03))
            self.tactile(t + 0.0005, forces)
            if k % 2 == 0:
                self.controller_state(t + 0.0007, (left - 0.002, 0.028))
            if state:
                contact = [t - start >= sb.CONTACT[s] for s in range(2)]
                self.grasp_state(t + 0.0009, forces, contact, all(contact), goal(t - start))

    def write(self, path: Path, compression: str = "none") -> Path:
        self.records.sort(key=lambda r: r[4])
        data = path.with_suffix(".records")
        with open(data, "wb") as stream:
            pickle.dump((self.records, compression), stream)
        run = subprocess.run(
            ["/usr/bin/python3", "-c", WRITER, str(data), str(path)],
            capture_output=True,
            text=True,
        )
        data.unlink()
        if run.returncode:
            raise RuntimeError(f"Debian's rosbag could not write {path}: {run.stderr}")
        return path
