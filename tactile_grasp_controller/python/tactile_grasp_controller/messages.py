"""The ROS 1 message types of the project's bags, for rosbags (no ROS installation needed).

The package's own messages are read from msg/ (the same files the catkin build uses);
control_msgs/JointTrajectoryControllerState, which rosbags' Noetic store lacks, is declared
here with the definition of control_msgs 1.5.2.
"""

from __future__ import annotations

from functools import cache

from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from tactile_grasp_controller import resources

PACKAGE = "tactile_grasp_controller"
OWN_MESSAGES = ("TactileForces", "GraspState", "SimulatedObject")

CONTROLLER_STATE = "control_msgs/msg/JointTrajectoryControllerState"
CONTROLLER_STATE_DEFINITION = """\
Header header
string[] joint_names
trajectory_msgs/JointTrajectoryPoint desired
trajectory_msgs/JointTrajectoryPoint actual
trajectory_msgs/JointTrajectoryPoint error
"""


def own_type(name: str) -> str:
    return f"{PACKAGE}/msg/{name}"


@cache
def typestore():
    """Noetic's standard messages plus this package's and the JTC state."""
    store = get_typestore(Stores.ROS1_NOETIC)
    types = {}
    for name in OWN_MESSAGES:
        text = (resources.message_dir() / f"{name}.msg").read_text()
        types.update(get_types_from_msg(text, own_type(name)))
    types.update(get_types_from_msg(CONTROLLER_STATE_DEFINITION, CONTROLLER_STATE))
    store.register(types)
    return store
