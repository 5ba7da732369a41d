#!/usr/bin/env python3
"""rostest: swap_controller.py replaces the running stock gripper_controller by the tactile
controller under the same name; clients of its action keep working and now grasp by touch. A
swap to a controller that cannot load fails loudly and leaves nothing half-started."""

import os
import subprocess
import unittest

import actionlib
import roslib.packages
import rospkg
import rospy
import rostest
import yaml
from actionlib_msgs.msg import GoalStatus
from control_msgs.msg import FollowJointTrajectoryAction
from controller_manager_msgs.srv import ListControllers
from ros_test_support import trajectory_goal, wait_for

STOCK = "position_controllers/JointTrajectoryController"
TACTILE = "tactile_grasp_controller/TactileGraspController"


def package_path(*parts):
    return os.path.join(rospkg.RosPack().get_path("tactile_grasp_controller"), *parts)


def load_yaml(relative):
    with open(package_path(relative)) as stream:
        return yaml.safe_load(stream)


def swap_controller():
    # The node as roslaunch finds it: catkin's relay in a devel space, the installed script in an
    # install space, the source file otherwise.
    script = roslib.packages.find_node("tactile_grasp_controller", "swap_controller.py")[0]
    return subprocess.run(
        [script, "gripper_controller", "--timeout", "10"],
        capture_output=True,
        text=True,
        timeout=60,
    )


class ControllerSwap(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.wait_for_service("/controller_manager/list_controllers", 30)
        cls.list_controllers = rospy.ServiceProxy(
            "/controller_manager/list_controllers", ListControllers
        )

    def gripper_controller(self):
        for controller in self.list_controllers().controller:
            if controller.name == "gripper_controller":
                return controller.state, controller.type
        return None, None

    def test_1_the_stock_controller_is_replaced_and_its_clients_now_grasp_by_touch(self):
        wait_for(lambda: self.gripper_controller() == ("running", STOCK), 30, "stock JTC running")
        # What the TIAGo launch loads over the stock controller's parameters.
        rospy.set_param(
            "/gripper_controller",
            load_yaml("config/tiago_gripper_controllers.yaml")["gripper_controller"],
        )
        rospy.set_param("/gripper_controller/grasp", load_yaml("config/tiago_gripper.yaml"))
        swapped = swap_controller()
        self.assertEqual(swapped.returncode, 0, swapped.stderr + swapped.stdout)
        self.assertEqual(self.gripper_controller(), ("running", TACTILE))

        client = actionlib.SimpleActionClient(
            "/gripper_controller/follow_joint_trajectory", FollowJointTrajectoryAction
        )
        self.assertTrue(client.wait_for_server(rospy.Duration(10)))
        client.send_goal(trajectory_goal([0.0, 0.0], 2.0))
        self.assertTrue(client.wait_for_result(rospy.Duration(20)))
        self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED)
        self.assertIn("goal force", client.get_result().error_string)

    def test_2_a_replacement_that_cannot_load_fails_loudly(self):
        rospy.set_param("/gripper_controller/type", "no_such_package/NoSuchController")
        swapped = swap_controller()
        self.assertEqual(swapped.returncode, 1)
        self.assertIn("could not load gripper_controller", swapped.stderr + swapped.stdout)
        self.assertEqual(self.gripper_controller(), (None, None))


if __name__ == "__main__":
    rospy.init_node("test_controller_swap")
    rostest.rosrun("tactile_grasp_controller", "controller_swap", ControllerSwap)
