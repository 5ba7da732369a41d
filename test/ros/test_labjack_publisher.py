#!/usr/bin/env python3
"""rostest: the LabJack publisher on the fake device publishes TactileForces at the configured
rate with increasing stamps, its frame and forces in newtons; its tare service zeroes a biased
signal while publication goes on, and refuses a loaded sensor; a saturated bridge is NaN and
an ERROR; a device failure shows in diagnostics and stops publication instead of repeating old
values."""

import itertools
import math
import os
import shutil
import subprocess
import tempfile
import threading
import unittest

import rospkg
import rospy
import rostest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from ros_test_support import wait_for
from std_srvs.srv import Trigger
from tactile_grasp_controller.msg import TactileForces

RATE = 200.0  # Hz, as in labjack_publisher.test


def package_file(relative):
    return os.path.join(rospkg.RosPack().get_path("tactile_grasp_controller"), relative)


EXPECTED = [10.0 * (0.5 - 0.1), 20.0 * (-0.25 - 0.0)]  # N, from the test calibration


class Listener:
    def __init__(self, topic):
        self.lock = threading.Lock()
        self.messages = []
        rospy.Subscriber(topic, TactileForces, self._add, queue_size=1000)

    def _add(self, message):
        with self.lock:
            self.messages.append(message)

    def count(self):
        with self.lock:
            return len(self.messages)

    def since(self, index):
        with self.lock:
            return list(self.messages[index:])


class LabJackPublisher(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.healthy = Listener("/tactile_forces")
        cls.failing = Listener("/failing/tactile_forces")
        cls.saturated = Listener("/saturated/tactile_forces")
        cls.diagnostics = []
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.diagnostics.append)
        wait_for(lambda: cls.healthy.count() > 0, 20, "the first tactile message")

    def test_1_publishes_newtons_at_the_configured_rate_with_increasing_stamps(self):
        start = self.healthy.count()
        wait_for(lambda: self.healthy.count() - start >= 2 * RATE, 10, "two seconds of samples")
        messages = self.healthy.since(start)
        stamps = [m.header.stamp.to_sec() for m in messages]
        self.assertTrue(all(b > a for a, b in itertools.pairwise(stamps)))
        rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        self.assertAlmostEqual(rate, RATE, delta=0.1 * RATE)
        for message in messages:
            self.assertEqual(list(message.names), ["left", "right"])
            self.assertEqual(message.header.frame_id, "bench_frame")
            for force, expected in zip(message.forces, EXPECTED, strict=True):
                self.assertAlmostEqual(force, expected, delta=0.02)

    def test_2_tare_zeroes_a_biased_signal_while_publication_goes_on(self):
        rospy.wait_for_service("/labjack/tare", 10)
        before = self.healthy.count()
        response = rospy.ServiceProxy("/labjack/tare", Trigger)()
        during = self.healthy.count() - before
        self.assertTrue(response.success, response.message)
        # 100 readings at 200 Hz: about 0.5 s in which the loop kept publishing (before, the
        # tare held the device and nothing was published).
        self.assertGreaterEqual(during, 60, "messages published while the tare ran")
        start = self.healthy.count()
        wait_for(lambda: self.healthy.count() - start >= 20, 5, "samples after the tare")
        for message in self.healthy.since(start + 2):  # one may have been read before
            for force in message.forces:
                self.assertAlmostEqual(force, 0.0, delta=0.02)

    def test_4_a_tare_on_a_loaded_sensor_is_refused(self):
        rospy.wait_for_service("/loaded_labjack/tare", 10)
        response = rospy.ServiceProxy("/loaded_labjack/tare", Trigger)()
        self.assertFalse(response.success)
        self.assertIn("left reads 4 N", response.message)
        self.assertIn("right reads -5 N", response.message)

    def test_5_a_saturated_bridge_is_nan_and_an_error(self):
        wait_for(lambda: self.saturated.count() >= 10, 10, "messages from saturated_labjack")
        for message in self.saturated.since(0):
            self.assertTrue(math.isnan(message.forces[0]))
            self.assertAlmostEqual(message.forces[1], 20.0 * 0.001, delta=1e-9)

        def saturation_errors():
            for array in list(self.diagnostics):
                for status in array.status:
                    if status.name.startswith("saturated_labjack") and (
                        status.level == DiagnosticStatus.ERROR
                    ):
                        yield status

        wait_for(lambda: any(saturation_errors()), 10, "an ERROR from saturated_labjack")
        self.assertIn("left at the limit of the input range", next(saturation_errors()).message)

    def test_6_the_rate_is_checked_against_the_configured_one(self):
        def frequency():
            for array in list(self.diagnostics):
                for status in array.status:
                    if status.name == "labjack: FrequencyStatus":
                        yield status

        wait_for(lambda: any(frequency()), 10, "the frequency status of labjack")
        self.assertEqual(list(frequency())[-1].level, DiagnosticStatus.OK)

    def test_7_a_tare_can_be_saved_to_the_calibration_file(self):
        # A node of its own on a copy of the calibration, so that the package's stays as it is.
        directory = tempfile.mkdtemp(prefix="tgc_tare_")
        path = os.path.join(directory, "calibration.yaml")
        shutil.copy(package_file("test/ros/labjack_calibration.yaml"), path)
        node = subprocess.Popen(
            [
                "rosrun",
                "tactile_grasp_controller",
                "labjack_publisher.py",
                "__name:=saving_labjack",
                "_device:=fake",
                f"_calibration:={path}",
                "_save_tare:=true",
                "_tare_max_force:=10.0",
                "_gain_index:=0",
                "_topic:=/saving/tactile_forces",
                "_fake/volts:=[0.5, -0.25]",
            ]
        )
        try:
            rospy.wait_for_service("/saving_labjack/tare", 20)
            response = rospy.ServiceProxy("/saving_labjack/tare", Trigger)()
            self.assertTrue(response.success, response.message)
            self.assertIn(f"saved to {path}", response.message)
            with open(path) as stream:
                saved = yaml.safe_load(stream)["sensors"]
            self.assertAlmostEqual(saved[0]["bias"], 0.5, delta=1e-9)
            self.assertAlmostEqual(saved[1]["bias"], -0.25, delta=1e-9)
            self.assertTrue(os.path.exists(path + ".previous"))  # the one before, kept
        finally:
            node.terminate()
            node.wait(timeout=20)
            shutil.rmtree(directory)

    def test_3_a_device_failure_shows_in_diagnostics_and_stops_publication(self):
        def failing_status():
            for array in list(self.diagnostics):
                for status in array.status:
                    if status.name.startswith("failing_labjack"):
                        yield status

        wait_for(
            lambda: any(s.level == DiagnosticStatus.ERROR for s in failing_status()),
            15,
            "an ERROR status from failing_labjack",
        )
        error = next(s for s in failing_status() if s.level == DiagnosticStatus.ERROR)
        self.assertIn("device down", error.message)
        self.assertLessEqual(self.failing.count(), 101)  # its readings before the unplug
        stopped_at = self.failing.count()
        # A negative result needs time: nothing more may arrive while the device is gone.
        rospy.sleep(1.0)
        self.assertEqual(self.failing.count(), stopped_at)
        self.assertGreater(self.failing.count(), 0)


if __name__ == "__main__":
    rospy.init_node("test_labjack_publisher")
    rostest.rosrun("tactile_grasp_controller", "labjack_publisher", LabJackPublisher)
