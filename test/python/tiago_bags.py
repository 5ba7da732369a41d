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


class Session(sb.BagBuilder):
    """Messages of a recording (synthetic_bags' builder, a robot's clock), collected in time
    order and then written by Debian's rosbag."""

    epoch = EPOCH

    def __init__(self):
        self.store = messages.typestore()
        self.types = self.store.types
        self.records = []
        self._definitions = {}

    def write(self, topic: str, msgtype: str, t: float, message) -> None:
        if msgtype not in self._definitions:
            self._definitions[msgtype] = self.store.generate_msgdef(msgtype, ros_version=1)
        text, md5 = self._definitions[msgtype]
        raw = bytes(self.store.serialize_ros1(message, msgtype))
        ros1 = msgtype.replace("/msg/", "/")
        self.records.append((topic, ros1, md5, text, round((self.epoch + t) * 1e9), raw))

    def goal(self, t: float, goal_id: str, duration: float = 2.0) -> None:
        super().goal(t, [0.0, 0.0], duration, goal_id=goal_id)

    def result(self, t: float, goal_id: str, status: int, code: int = 0, text: str = "") -> None:
        super().result(t, code, status, goal_id, text)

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
        self.write("/joint_states", "sensor_msgs/msg/JointState", t, message)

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
        self.write("/gripper_controller/state", messages.CONTROLLER_STATE, t, message)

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

    def save(self, path: Path, compression: str = "none") -> Path:
        """Writes the bag with Debian's rosbag."""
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
