#!/usr/bin/env python3
"""rostest: swap_controller.py replaces the running stock gripper_controller by the tactile
controller under the same name; clients of its action keep working and now grasp by touch. A
replacement that cannot load (a sensor frame the URDF lacks, an unknown type) fails loudly and
leaves the stock controller running; with --stay, shutting the swap down brings the stock
controller back."""

import os
import signal
import subprocess
import sys
import unittest

import roslib.packages
import rospkg
import rospy
import rostest
import yaml
from controller_manager_msgs.srv import ListControllers
from ros_test_support import wait_for

STOCK = "position_controllers/JointTrajectoryController"
TACTILE = "tactile_grasp_controller/TactileGraspController"


def package_path(*parts):
    return os.path.join(rospkg.RosPack().get_path("tactile_grasp_controller"), *parts)


def load_yaml(relative):
    with open(package_path(relative)) as stream:
        return yaml.safe_load(stream)


# The node as roslaunch finds it: catkin's relay in a devel space, the installed script in an
# install space, the source file otherwise.
SCRIPT = roslib.packages.find_node("tactile_grasp_controller", "swap_controller.py")[0]
PROBE = "gripper_controller_swap_probe"


# A new client, as one started after the swap: it waits for the action server, sends a goal
# and prints the goal's final state and error string. In a fresh process, because rospy shares one
# subscription per topic within a process, and one whose publisher was replaced reconnects
# with rospy's backoff (up to 32 s between attempts): that is this test process's history,
# not what a client sees.
GOAL_CLIENT = """
import sys
import actionlib, rospy
from control_msgs.msg import FollowJointTrajectoryAction
from ros_test_support import trajectory_goal
rospy.init_node("goal_client", anonymous=True)
client = actionlib.SimpleActionClient(
    "/gripper_controller/follow_joint_trajectory", FollowJointTrajectoryAction)
if not client.wait_for_server(rospy.Duration(30)):
    raise SystemExit("no action server")
position, duration = float(sys.argv[1]), float(sys.argv[2])
client.send_goal(trajectory_goal([position, position], duration))
if not client.wait_for_result(rospy.Duration(20)):
    raise SystemExit("no result")
print(client.get_state())
print(client.get_result().error_string)
"""


def goal_from_a_new_client(position, duration):
    """(final GoalStatus, error_string) of a goal to both fingers sent by a new client, or
    (its error text, "")."""
    here = os.path.dirname(os.path.abspath(__file__))
    environment = dict(os.environ, PYTHONPATH=here + os.pathsep + os.environ.get("PYTHONPATH", ""))
    run = subprocess.run(
        [sys.executable, "-c", GOAL_CLIENT, str(position), str(duration)],
        capture_output=True,
        text=True,
        timeout=90,
        env=environment,
    )
    if run.returncode != 0:
        return run.stderr.strip()[-500:], ""
    state, _, error = run.stdout.strip().partition("\n")
    return state, error


def swap_controller():
    return subprocess.run(
        [SCRIPT, "gripper_controller", "--timeout", "10"],
        capture_output=True,
        text=True,
        timeout=60,
    )


def load_tactile_parameters(sensor_frame=None, sensors=None):
    """What the TIAGo launch loads over the stock controller's parameters; `sensor_frame`
    replaces the left sensor's frame, `sensors` (a YAML file) the sensors."""
    rospy.set_param(
        "/gripper_controller",
        load_yaml("config/tiago_gripper_controllers.yaml")["gripper_controller"],
    )
    grasp = load_yaml("config/tiago_gripper.yaml")
    if sensor_frame:
        grasp["sensors"][0]["frame"] = sensor_frame
    if sensors:
        grasp.update(load_yaml(sensors))
    # Two cores shared by the fake robot, rostest and this node delay samples now and then by
    # more than the 0.1 s a real robot allows (as in fake_gripper.test).
    grasp["sensor_timeout"] = 0.3
    rospy.set_param("/gripper_controller/grasp", grasp)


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

    def controllers(self):
        return {c.name: (c.state, c.type) for c in self.list_controllers().controller}

    def assert_stock_controller_runs_and_serves_goals(self, output):
        self.assertEqual(self.gripper_controller(), ("running", STOCK), output)
        self.assertNotIn(PROBE, self.controllers())
        self.assertFalse(rospy.has_param(f"/{PROBE}"))
        state, _ = goal_from_a_new_client(0.04, 0.5)  # open: no object in the way
        self.assertEqual(state, "3", output)  # GoalStatus.SUCCEEDED

    def test_1_a_replacement_with_a_missing_sensor_frame_leaves_the_stock_controller(self):
        wait_for(lambda: self.gripper_controller() == ("running", STOCK), 30, "stock JTC running")
        load_tactile_parameters(sensor_frame="no_such_link")
        swapped = swap_controller()
        output = swapped.stderr + swapped.stdout
        self.assertEqual(swapped.returncode, 1, output)
        self.assertIn(f"the replacement {TACTILE} does not load", output)
        self.assertIn("gripper_controller was not touched", output)
        self.assert_stock_controller_runs_and_serves_goals(output)

    def test_2_a_replacement_of_unknown_type_leaves_the_stock_controller(self):
        load_tactile_parameters()
        rospy.set_param("/gripper_controller/type", "no_such_package/NoSuchController")
        swapped = swap_controller()
        output = swapped.stderr + swapped.stdout
        self.assertEqual(swapped.returncode, 1, output)
        self.assertIn("the replacement no_such_package/NoSuchController does not load", output)
        self.assert_stock_controller_runs_and_serves_goals(output)

    def test_3_staying_swap_restores_the_stock_controller_on_shutdown(self):
        # With the real TIAGo's sensors (parent finger links and origins, which this URDF has
        # too): the parameters of the TIAGo launch load through the parameter server.
        load_tactile_parameters(sensors="config/tiago_gripper_stock_urdf.yaml")
        self.assertEqual(
            rospy.get_param("/gripper_controller/grasp/sensors")[0]["parent"],
            "gripper_left_finger_link",
        )
        stay = subprocess.Popen(
            [SCRIPT, "gripper_controller", "--timeout", "10", "--stay"],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        try:
            wait_for(
                lambda: self.gripper_controller() == ("running", TACTILE), 30, "tactile running"
            )
            self.assertIsNone(stay.poll())
            stay.send_signal(signal.SIGINT)
            output, _ = stay.communicate(timeout=30)
        finally:
            if stay.poll() is None:
                stay.kill()
        self.assertEqual(stay.returncode, 0, output)
        self.assertEqual(rospy.get_param("/gripper_controller/type"), STOCK)
        self.assert_stock_controller_runs_and_serves_goals(output)

    def test_4_the_stock_controller_is_replaced_and_its_clients_now_grasp_by_touch(self):
        wait_for(lambda: self.gripper_controller() == ("running", STOCK), 30, "stock JTC running")
        load_tactile_parameters()
        swapped = swap_controller()
        self.assertEqual(swapped.returncode, 0, swapped.stderr + swapped.stdout)
        self.assertEqual(self.gripper_controller(), ("running", TACTILE))
        self.assertNotIn(PROBE, self.controllers())

        state, error = goal_from_a_new_client(0.0, 2.0)
        self.assertEqual(state, "3")  # GoalStatus.SUCCEEDED
        self.assertIn("goal force", error)


if __name__ == "__main__":
    rospy.init_node("test_controller_swap")
    rostest.rosrun("tactile_grasp_controller", "controller_swap", ControllerSwap)
