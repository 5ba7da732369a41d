"""The ROS 1 message types of the project's bags, for rosbags (no ROS installation needed).

The package's own messages are read from msg/ (the same files the catkin build uses);
control_msgs' JointTrajectoryControllerState and FollowJointTrajectory action messages, which
rosbags' Noetic store lacks, are declared here with the definitions of control_msgs 1.5.2.
(Reading a robot's bag needs none of this: a ROS 1 bag carries its own definitions.)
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

ACTION_GOAL = "control_msgs/msg/FollowJointTrajectoryActionGoal"
ACTION_RESULT = "control_msgs/msg/FollowJointTrajectoryActionResult"
ACTION_DEFINITIONS = {
    "control_msgs/msg/JointTolerance": """\
string name
float64 position
float64 velocity
float64 acceleration
""",
    "control_msgs/msg/FollowJointTrajectoryGoal": """\
trajectory_msgs/JointTrajectory trajectory
control_msgs/JointTolerance[] path_tolerance
control_msgs/JointTolerance[] goal_tolerance
duration goal_time_tolerance
""",
    "control_msgs/msg/FollowJointTrajectoryResult": """\
int32 SUCCESSFUL = 0
int32 INVALID_GOAL = -1
int32 INVALID_JOINTS = -2
int32 OLD_HEADER_TIMESTAMP = -3
int32 PATH_TOLERANCE_VIOLATED = -4
int32 GOAL_TOLERANCE_VIOLATED = -5
int32 error_code
string error_string
""",
    ACTION_GOAL: """\
Header header
actionlib_msgs/GoalID goal_id
control_msgs/FollowJointTrajectoryGoal goal
""",
    ACTION_RESULT: """\
Header header
actionlib_msgs/GoalStatus status
control_msgs/FollowJointTrajectoryResult result
""",
}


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
    for name, definition in ACTION_DEFINITIONS.items():  # dependencies first
        types.update(get_types_from_msg(definition, name))
        store.register(types)
    store.register(types)
    return store
