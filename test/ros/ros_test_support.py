"""Helpers shared by the rostest scripts in this folder (each imports it from its own
directory)."""

import time

import rospy
from trajectory_msgs.msg import JointTrajectoryPoint

JOINTS = ["gripper_left_finger_joint", "gripper_right_finger_joint"]


def wait_for(condition, timeout, message):
    """Polls `condition` until it is true; fails with `message` after `timeout` seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if condition():
            return
        time.sleep(0.01)  # polling interval of the condition, not a wait for an effect
    raise AssertionError(f"timed out after {timeout} s: {message}")


def trajectory_goal(positions, duration=2.0, names=JOINTS):
    """A FollowJointTrajectory goal to `positions` in `duration` s."""
    # Imported here: control_msgs comes with ros_control, which the LabJack rostest (a user
    # of this module too) does not need.
    from control_msgs.msg import FollowJointTrajectoryGoal

    goal = FollowJointTrajectoryGoal()
    goal.trajectory.joint_names = list(names)
    point = JointTrajectoryPoint()
    point.positions = list(positions)
    point.time_from_start = rospy.Duration(duration)
    goal.trajectory.points = [point]
    return goal
