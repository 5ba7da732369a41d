#!/usr/bin/env python3
"""rostest: TactileGraspController on the fake gripper, driven through its ROS interfaces.

Every wait is on a condition with a timeout; nothing sleeps for a fixed time to let things
happen. Each test starts from an open gripper with the tape roll placed 12 mm towards the left
finger, in FINISH mode with a 1 N goal.

Private parameters: `~cases`, the test names to run (default: all of them); `~tactile_source`,
how the controller is expected to read the forces (`topic`, the default, or `hardware`).
"""

import math
import threading
import time
import unittest

import actionlib
import dynamic_reconfigure.client
import rosgraph
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from control_msgs.msg import (
    FollowJointTrajectoryAction,
    FollowJointTrajectoryResult,
    JointTrajectoryControllerState,
)
from controller_manager_msgs.srv import ListControllers, SwitchController
from ros_test_support import trajectory_goal, wait_for
from sensor_msgs.msg import JointState
from tactile_grasp_controller.msg import GraspState, SimulatedObject
from tactile_grasp_controller.srv import (
    InjectSensorFault,
    PlaceObject,
    SetGains,
    SetMode,
    SetNoiseThreshold,
    SetStiffness,
    SetTargetForce,
)

CONTROLLER = "/gripper_controller"
TAPE_ROLL = dict(mass=0.049, diameter=0.051, stiffness=1000.0)
OFFSET = 0.012
PHASE_CONTACT, PHASE_FORCE = 2, 3


class Recorder:
    """The latest messages of the topics the tests look at, with their arrival times."""

    def __init__(self):
        self.lock = threading.Lock()
        self.states, self.objects, self.joints, self.jtc = [], [], [], []
        rospy.Subscriber(CONTROLLER + "/grasp_state", GraspState, self._add, self.states)
        rospy.Subscriber(CONTROLLER + "/state", JointTrajectoryControllerState, self._add, self.jtc)
        rospy.Subscriber("/simulation/object", SimulatedObject, self._add, self.objects)
        rospy.Subscriber("/joint_states", JointState, self._add, self.joints)

    def _add(self, msg, store):
        with self.lock:
            store.append((time.monotonic(), msg))
            del store[:-3000]

    def since(self, store, start):
        with self.lock:
            return [m for t, m in store if t >= start]

    def latest(self, store):
        with self.lock:
            return store[-1][1] if store else None


def smoothed_contact_forces(objects, window=5):
    """Moving average over `window` object messages (100 Hz) of the true contact forces."""
    out = []
    for i in range(len(objects) - window + 1):
        chunk = objects[i : i + window]
        out.append([sum(m.contact_forces[f] for m in chunk) / window for f in range(2)])
    return out


class GraspActions(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.recorder = Recorder()
        cls.client = actionlib.SimpleActionClient(
            CONTROLLER + "/follow_joint_trajectory", FollowJointTrajectoryAction
        )
        assert cls.client.wait_for_server(rospy.Duration(30)), "no action server"
        for name in ("/controller_manager/list_controllers", "/fake_gripper/place_object"):
            rospy.wait_for_service(name, 30)
        cls.list_controllers = rospy.ServiceProxy(
            "/controller_manager/list_controllers", ListControllers
        )
        cls.switch = rospy.ServiceProxy("/controller_manager/switch_controller", SwitchController)
        cls.place = rospy.ServiceProxy("/fake_gripper/place_object", PlaceObject)
        cls.fault = rospy.ServiceProxy("/fake_gripper/inject_sensor_fault", InjectSensorFault)
        cls.set_target = rospy.ServiceProxy(CONTROLLER + "/set_target_force", SetTargetForce)
        cls.set_gains = rospy.ServiceProxy(CONTROLLER + "/set_gains", SetGains)
        cls.set_stiffness = rospy.ServiceProxy(CONTROLLER + "/set_stiffness", SetStiffness)
        cls.set_threshold = rospy.ServiceProxy(
            CONTROLLER + "/set_noise_threshold", SetNoiseThreshold
        )
        cls.set_mode = rospy.ServiceProxy(CONTROLLER + "/set_mode", SetMode)
        wait_for(
            lambda: cls.controller_state("gripper_controller") == "running",
            30,
            "gripper_controller running",
        )

    @classmethod
    def controller_state(cls, name):
        for c in cls.list_controllers().controller:
            if c.name == name:
                return c.state
        return None

    def setUp(self):
        # Open (a release goal, plain JTC), then a fresh object, FINISH mode, 1 N.
        self.fault("left", "none", 0.0)
        self.fault("right", "none", 0.0)
        self.assertTrue(self.set_mode("finish").success)
        self.assertTrue(self.set_target([], [1.0]).success)
        self.client.send_goal(trajectory_goal([0.044, 0.044], 1.0))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(10)))
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED)
        self.assertTrue(self.place(offset=OFFSET, **TAPE_ROLL).success)
        wait_for(self.object_at_rest, 5, "object placed")

    def object_at_rest(self):
        latest = self.recorder.latest(self.recorder.objects)
        return latest is not None and abs(latest.position - OFFSET) < 1e-6

    def grasp(self, timeout=20.0):
        self.client.send_goal(trajectory_goal([0.0, 0.0], 2.0))
        return self.client.wait_for_result(rospy.Duration(timeout))

    def held(self):
        """(commanded positions, largest true force, rest diameter) now."""
        state = self.recorder.latest(self.recorder.jtc)
        obj = self.recorder.latest(self.recorder.objects)
        return list(state.desired.positions), max(obj.contact_forces), obj.rest_diameter

    def assert_release_never_squeezes(self):
        """Opens the gripper after a grasp: no closing step is commanded, the true force stays
        within 0.1 N of the held force and the object keeps its shape."""
        positions, force, rest = self.held()
        self.assertGreater(force, 0.5, "the object must be held before the release")
        # HOLD's force loop moves the command between the 50 Hz state message read here and
        # the release: by its jitter on the sensor noise (Kp x noise / k, about 0.1 mm a
        # sample). Its range over the last second bounds where the release may start.
        recent = self.recorder.since(self.recorder.jtc, time.monotonic() - 1.0)
        commanded = [[s.desired.positions[f] for s in recent] for f in range(2)]
        jitter = [max(c) - min(c) if c else 0.0 for c in commanded]
        start = time.monotonic()
        self.client.send_goal(trajectory_goal([0.044, 0.044], 1.0))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(10)))
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED)
        wait_for(lambda: self.recorder.since(self.recorder.jtc, start), 2, "state after opening")
        for state in self.recorder.since(self.recorder.jtc, start):
            for f in range(2):
                # 0.2 mm beyond that jitter (test_release checks the release to 1e-9 m on
                # synthetic time); the defect this guards against jumped 29 mm.
                self.assertGreaterEqual(state.desired.positions[f], positions[f] - jitter[f] - 2e-4)
        peak = max(max(m.contact_forces) for m in self.recorder.since(self.recorder.objects, start))
        self.assertLessEqual(peak, force + 0.1)
        self.assertAlmostEqual(
            self.recorder.latest(self.recorder.objects).rest_diameter, rest, delta=1e-4
        )
        self.assertAlmostEqual(rest, TAPE_ROLL["diameter"], delta=1e-4)

    def wait_forces_near(self, goal, timeout=15):
        def near():
            objects = self.recorder.since(self.recorder.objects, time.monotonic() - 0.2)
            return len(objects) >= 5 and all(
                abs(f - goal) < 0.1 for f in smoothed_contact_forces(objects)[-1]
            )

        wait_for(near, timeout, f"forces at {goal} N")

    def test_release_after_finish_never_squeezes(self):
        self.assertTrue(self.grasp())
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED)
        self.assert_release_never_squeezes()

    def test_release_after_a_cancelled_hold_never_squeezes(self):
        self.assertTrue(self.set_mode("hold").success)
        self.client.send_goal(trajectory_goal([0.0, 0.0], 2.0))
        self.wait_forces_near(1.0)
        self.client.cancel_goal()
        wait_for(lambda: self.client.get_state() == GoalStatus.PREEMPTED, 5, "cancelled")
        self.assert_release_never_squeezes()

    def test_release_after_a_preempted_hold_never_squeezes(self):
        self.assertTrue(self.set_mode("hold").success)
        self.client.send_goal(trajectory_goal([0.0, 0.0], 2.0))
        self.wait_forces_near(1.0)
        # The release itself preempts the holding goal.
        self.assert_release_never_squeezes()

    def test_01_loaded_and_running_beside_a_stopped_stock_jtc(self):
        self.assertEqual(self.controller_state("gripper_controller"), "running")
        self.assertIn(self.controller_state("gripper_jtc"), ("initialized", "stopped"))
        # The forces come the configured way: the controller (in the fake_gripper node)
        # subscribes to the tactile topic only when it reads the topic.
        _, subscribers, _ = rosgraph.Master(rospy.get_name()).getSystemState()
        readers = dict((topic, nodes) for topic, nodes in subscribers).get("/tactile_forces", [])
        expect_topic = rospy.get_param("~tactile_source", "topic") == "topic"
        self.assertEqual("/fake_gripper" in readers, expect_topic, readers)

    def test_closer_finger_stops_at_first_touch_and_the_grasp_succeeds(self):
        start = time.monotonic()
        feedback = []
        self.client.send_goal(trajectory_goal([0.0, 0.0], 2.0), feedback_cb=feedback.append)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(20)))
        # JTC's action feedback flows during the grasp, with the commanded (tactile) desired
        # and the error of it. 0.5 mm: JTC sends its one preallocated feedback message from
        # another thread while the loop fills the next, so a message can mix two cycles; an
        # error measured against the trajectory instead of the command is off by centimetres.
        self.assertGreater(len(feedback), 50)
        for fb in feedback:
            for f in range(2):
                self.assertAlmostEqual(
                    fb.error.positions[f],
                    fb.desired.positions[f] - fb.actual.positions[f],
                    delta=5e-4,
                )
        held = feedback[-1].desired.positions
        self.assertGreater(held[0], 0.02, "the last feedback shows the fingers held on the roll")
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED)
        result = self.client.get_result()
        self.assertEqual(result.error_code, FollowJointTrajectoryResult.SUCCESSFUL)
        self.assertIn("settled", result.error_string)

        states = self.recorder.since(self.recorder.states, start)
        left = next(i for i, s in enumerate(states) if s.joint_phase[0] >= PHASE_CONTACT)
        right = next(i for i, s in enumerate(states) if s.joint_phase[1] >= PHASE_CONTACT)
        self.assertGreater(right - left, 20, "the right finger should arrive >0.2 s later")
        # While the left finger waits it does not push on: a compliant servo holding the touch
        # position relaxes and may let go of a light touch, but the finger closes again only at
        # rejoin_speed, a fraction of a millimetre, while the trajectory moves >10 mm.
        touched = states[left].command[0]
        for s in states[left:right]:
            self.assertGreater(s.command[0], touched - 0.001)
        self.assertLess(states[right].command[1], states[left].command[1] - 0.005)
        # The object moved much less than the 12 mm the trajectory alone pushes it.
        final = self.recorder.latest(self.recorder.objects)
        self.assertLess(abs(final.position - OFFSET), 0.7 * OFFSET)
        for f in range(2):
            self.assertAlmostEqual(final.contact_forces[f], 1.0, delta=0.2)

    def test_hold_keeps_the_goal_active_and_follows_a_new_target_without_overshoot(self):
        self.assertTrue(self.set_mode("hold").success)
        self.client.send_goal(trajectory_goal([0.0, 0.0], 2.0))

        def forces_near(goal):
            objects = self.recorder.since(self.recorder.objects, time.monotonic() - 0.2)
            return len(objects) >= 5 and all(
                abs(f - goal) < 0.1 for f in smoothed_contact_forces(objects)[-1]
            )

        wait_for(lambda: forces_near(1.0), 15, "forces at 1 N")
        finished = self.client.wait_for_result(rospy.Duration(1.5))
        self.assertFalse(
            finished, f"HOLD goal ended: {self.client.get_state()} {self.client.get_result()}"
        )
        self.assertEqual(self.client.get_state(), GoalStatus.ACTIVE)

        step = time.monotonic()
        self.assertTrue(self.set_target([], [2.0]).success)
        wait_for(lambda: forces_near(2.0), 15, "forces at 2 N after the step")
        # Let the response settle, then judge the overshoot over the whole step.
        wait_for(lambda: time.monotonic() - step > 4.0, 6, "settling")
        peak = max(
            max(f)
            for f in smoothed_contact_forces(self.recorder.since(self.recorder.objects, step))
        )
        self.assertLessEqual(peak, 2.0 * 1.05)
        self.assertEqual(self.client.get_state(), GoalStatus.ACTIVE)

        # Cancel: the goal ends, the fingers stay where they are.
        self.client.cancel_goal()
        wait_for(lambda: self.client.get_state() == GoalStatus.PREEMPTED, 5, "cancelled")
        before = self.recorder.latest(self.recorder.joints).position
        wait_for(
            lambda: len(self.recorder.since(self.recorder.joints, time.monotonic() - 1.0)) >= 90,
            3,
            "a second of joint states",
        )
        after = self.recorder.latest(self.recorder.joints).position
        for f in range(2):
            self.assertAlmostEqual(after[f], before[f], delta=3e-4)

    def test_a_new_goal_preempts_a_holding_grasp(self):
        self.assertTrue(self.set_mode("hold").success)
        first = actionlib.SimpleActionClient(
            CONTROLLER + "/follow_joint_trajectory", FollowJointTrajectoryAction
        )
        self.assertTrue(first.wait_for_server(rospy.Duration(5)))
        first.send_goal(trajectory_goal([0.0, 0.0], 2.0))
        wait_for(lambda: first.get_state() == GoalStatus.ACTIVE, 5, "first goal active")
        self.client.send_goal(trajectory_goal([0.0, 0.0], 1.0))
        wait_for(lambda: first.get_state() == GoalStatus.PREEMPTED, 5, "first goal preempted")
        wait_for(lambda: self.client.get_state() == GoalStatus.ACTIVE, 5, "second goal active")
        self.client.cancel_goal()
        wait_for(lambda: self.client.get_state() == GoalStatus.PREEMPTED, 5, "second cancelled")

    def test_invalid_goals_are_rejected_with_jtc_error_codes(self):
        cases = [
            (
                trajectory_goal([0.0, 0.0], 1.0, names=["gripper_left_finger_joint", "thumb"]),
                FollowJointTrajectoryResult.INVALID_JOINTS,
            ),
            (trajectory_goal([math.nan, 0.0], 1.0), FollowJointTrajectoryResult.INVALID_GOAL),
        ]
        velocity = trajectory_goal([0.0, 0.0], 1.0)
        velocity.trajectory.points[0].velocities = [0.0, math.inf]
        cases.append((velocity, FollowJointTrajectoryResult.INVALID_GOAL))
        nameless = trajectory_goal([0.0, 0.0], 1.0, names=[])
        nameless.trajectory.points = []
        cases.append((nameless, FollowJointTrajectoryResult.INVALID_JOINTS))  # as JTC answers
        for goal, code in cases:
            self.client.send_goal(goal)
            self.assertTrue(self.client.wait_for_result(rospy.Duration(5)))
            self.assertEqual(self.client.get_state(), GoalStatus.REJECTED)
            self.assertEqual(self.client.get_result().error_code, code)

    def test_stale_tactile_data_aborts_and_holds(self):
        self.assertTrue(self.fault("left", "stale", 0.0).success)
        self.assertTrue(self.grasp())
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertIn("'left' is stale", self.client.get_result().error_string)
        before = self.recorder.latest(self.recorder.joints).position
        wait_for(
            lambda: len(self.recorder.since(self.recorder.joints, time.monotonic() - 0.5)) >= 45,
            3,
            "half a second of joint states",
        )
        after = self.recorder.latest(self.recorder.joints).position
        for f in range(2):
            self.assertAlmostEqual(after[f], before[f], delta=3e-4)

    def test_nan_tactile_data_aborts(self):
        self.assertTrue(self.fault("right", "nan", 0.0).success)
        self.assertTrue(self.grasp())
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertIn("'right' gave a non-finite force", self.client.get_result().error_string)

    def test_trajectory_without_contact_is_judged_by_jtc(self):
        # No contact: JTC's goal tolerances and goal_time decide, as for plain JTC.
        self.assertTrue(self.place(mass=0.0, diameter=0.05, stiffness=1000.0, offset=0.0).success)
        self.assertTrue(self.grasp())
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED)
        self.assertEqual(
            self.client.get_result().error_code, FollowJointTrajectoryResult.SUCCESSFUL
        )

    def test_an_empty_goal_stops_as_in_jtc(self):
        empty = trajectory_goal([0.0, 0.0], 1.0)
        empty.trajectory.points = []
        self.client.send_goal(empty)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(5)))
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED)

    def test_invalid_service_values_are_rejected_and_change_nothing(self):
        bad = [
            (self.set_target([], [50.0]), "goal_force"),
            (self.set_target(["left", "thumb"], [1.0, 1.0]), "'thumb' is not a configured sensor"),
            (self.set_target([], []), "one force"),
            (self.set_gains(-1.0, 3.2), "kp"),
            (self.set_gains(0.0, 0.0), "cannot both be 0"),
            (self.set_stiffness(0.0), "stiffness"),
            (self.set_stiffness(math.nan), "stiffness"),
            (self.set_threshold(5.0), "noise_threshold"),
            # Judged as the YAML is: f_theta at the release threshold, a goal below f_theta.
            (self.set_threshold(0.05), "release_threshold"),
            (self.set_target([], [0.1]), "must be above noise_threshold"),
            (self.set_mode("sometimes"), "hold, finish"),
        ]
        for response, fragment in bad:
            self.assertFalse(response.success, fragment)
            self.assertIn(fragment, response.message)
        for response in (
            self.set_gains(1.9, 3.2),
            self.set_stiffness(1000.0),
            self.set_threshold(0.21),
            self.set_target(["left"], [1.0]),
        ):
            self.assertTrue(response.success, response.message)
        # Still grasps as configured.
        self.assertTrue(self.grasp())
        self.assertEqual(
            self.client.get_state(), GoalStatus.SUCCEEDED, self.client.get_result().error_string
        )

    def test_dynamic_reconfigure_sets_the_same_parameters(self):
        client = dynamic_reconfigure.client.Client(CONTROLLER, timeout=10)
        try:
            config = client.update_configuration({"kp": 2.5, "ki": 3.0})
            self.assertAlmostEqual(config["kp"], 2.5)
            self.assertAlmostEqual(config["ki"], 3.0)
            # A value the core rejects leaves what is in force, and says so.
            config = client.update_configuration({"mode": "sometimes"})
            self.assertEqual(config["mode"], "finish")
            config = client.update_configuration({"target_force": 9.0})  # above max_force 8 N
            self.assertAlmostEqual(config["target_force"], 1.0)
            # A service call shows up in dynamic_reconfigure too.
            self.assertTrue(self.set_gains(1.7, 3.1).success)
            wait_for(
                lambda: abs(client.get_configuration(timeout=5)["kp"] - 1.7) < 1e-9,
                5,
                "service value in dynamic_reconfigure",
            )
        finally:
            self.assertTrue(self.set_gains(1.9, 3.2).success)
            client.close()

    def test_switch_to_the_stock_jtc_and_back(self):
        response = self.switch(
            start_controllers=["gripper_jtc"], stop_controllers=["gripper_controller"], strictness=2
        )
        self.assertTrue(response.ok)
        self.assertEqual(self.controller_state("gripper_jtc"), "running")
        jtc = actionlib.SimpleActionClient(
            "/gripper_jtc/follow_joint_trajectory", FollowJointTrajectoryAction
        )
        self.assertTrue(jtc.wait_for_server(rospy.Duration(5)))
        jtc.send_goal(trajectory_goal([0.03, 0.03], 1.0))
        self.assertTrue(jtc.wait_for_result(rospy.Duration(10)))
        self.assertEqual(jtc.get_state(), GoalStatus.SUCCEEDED)
        response = self.switch(
            start_controllers=["gripper_controller"], stop_controllers=["gripper_jtc"], strictness=2
        )
        self.assertTrue(response.ok)
        self.assertEqual(self.controller_state("gripper_controller"), "running")


class SettleTimeoutActions(GraspActions):
    """The case that needs a short settle_timeout (fake_gripper_settle_timeout.test, 2 s): kept
    out of GraspActions, so that fake_gripper.test neither waits 15 s for it nor passes it
    skipped."""

    def test_finish_that_never_settles_is_aborted_naming_the_sensor(self):
        # k misjudged x100: the force creeps up far too slowly to settle within settle_timeout
        # (2 s in fake_gripper_settle_timeout.test); the goal is aborted and the fingers hold.
        self.assertTrue(self.set_stiffness(100000.0).success)
        try:
            self.assertTrue(self.grasp(timeout=30))
            self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
            result = self.client.get_result()
            self.assertEqual(result.error_code, FollowJointTrajectoryResult.GOAL_TOLERANCE_VIOLATED)
            self.assertIn("did not settle within settle_timeout", result.error_string)
            self.assertRegex(result.error_string, "tactile sensor '(left|right)'")
            before = self.recorder.latest(self.recorder.jtc).desired.positions
            wait_for(
                lambda: len(self.recorder.since(self.recorder.jtc, time.monotonic() - 0.5)) >= 20,
                3,
                "half a second of controller state",
            )
            after = self.recorder.latest(self.recorder.jtc).desired.positions
            self.assertEqual(list(after), list(before))
        finally:
            self.assertTrue(self.set_stiffness(1000.0).success)


def selected_cases(case_class, names):
    """The test case class with only the named tests left (all of them for no names)."""
    every = unittest.TestLoader().getTestCaseNames(case_class)
    unknown = sorted(set(names) - set(every))
    if unknown:
        raise SystemExit(f"~cases names unknown tests: {unknown}")
    dropped = {name: None for name in every if names and name not in names}
    return type(case_class.__name__, (case_class,), dropped)


if __name__ == "__main__":
    rospy.init_node("test_grasp_actions")
    suite = (
        SettleTimeoutActions if rospy.get_param("~settle_timeout_suite", False) else GraspActions
    )
    cases = selected_cases(suite, rospy.get_param("~cases", []))
    rostest.rosrun("tactile_grasp_controller", "grasp_actions", cases)
