#!/usr/bin/env python3
"""rostest: the LabJack publisher in stream mode, end to end on LabJackPython's real u6.U6
over the byte-level stand-in for the Exodriver: every scan published, stamped by the scan
clock (evenly, 1 / scan_rate apart), the overflow's missed scans counted in diagnostics and
kept on the clock, and an unplugged U6 stops publication until it is plugged in again."""

import os
import threading
import unittest

import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from ros_test_support import wait_for
from tactile_grasp_controller.msg import TactileForces

RATE = 150.0  # Hz, ~scan_rate in labjack_stream.test
PERIOD = 26667 / 4e6  # s: the U6 divides its 4 MHz clock by 26667 for it (149.998 Hz)
EXPECTED = [10.0 * (0.004 - 0.1), 20.0 * (-0.002 - 0.0)]  # N, under the test calibration


class Stream(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.messages = []
        cls.statuses = []
        rospy.Subscriber("/tactile_forces", TactileForces, cls._add, queue_size=5000)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls._diagnostics)
        cls.unplug_file = rospy.get_param("/unplug_file")
        wait_for(lambda: cls.count() > 0, 30, "the first tactile message")

    @classmethod
    def _add(cls, message):
        with cls.lock:
            cls.messages.append((rospy.get_time(), message))

    @classmethod
    def _diagnostics(cls, array):
        with cls.lock:
            cls.statuses += [s for s in array.status if s.name.startswith("stream_labjack")]

    @classmethod
    def count(cls):
        with cls.lock:
            return len(cls.messages)

    def since(self, index):
        with self.lock:
            return list(self.messages[index:])

    def latest_status(self, prefix):
        with self.lock:
            found = [s for s in self.statuses if s.name.startswith(prefix)]
        return found[-1] if found else None

    def test_1_every_scan_is_published_on_the_scan_clock(self):
        wait_for(lambda: self.count() >= 3 * RATE, 20, "three seconds of scans")
        received = self.since(0)
        stamps = np.array([m.header.stamp.to_sec() for _, m in received])
        arrivals = np.array([t for t, _ in received])
        # After the anchor settled (1 s): 1 / rate apart, but for the overflow's gap of 11.
        steps = np.round(np.diff(stamps[stamps > stamps[0] + 1.0]) / PERIOD)
        gaps = np.diff(stamps[stamps > stamps[0] + 1.0])
        even = gaps[steps == 1]
        self.assertLess(np.abs(even - PERIOD).max(), 1e-6)
        self.assertTrue(set(steps.astype(int).tolist()) <= {1, 11})
        self.assertTrue((np.diff(stamps) > 0).all())
        span = stamps[-1] - stamps[0]
        self.assertAlmostEqual(len(stamps) / span, RATE, delta=0.05 * RATE)
        # Stamped before they arrive, and not long before.
        latency = arrivals - stamps
        self.assertGreater(latency.min(), -0.002)
        self.assertLess(np.percentile(latency, 95), 0.1)
        _, last = received[-1]
        self.assertEqual(last.header.frame_id, "bench_frame")
        for force, expected in zip(last.forces, EXPECTED, strict=True):
            self.assertAlmostEqual(force, expected, delta=1e-3)

    def test_2_the_overflow_is_counted_in_diagnostics(self):
        def missed():
            status = self.latest_status("stream_labjack: tactile sensors")
            values = {v.key: v.value for v in status.values} if status else {}
            return values.get("missed scans")

        wait_for(lambda: missed() == "10", 20, "10 missed scans in diagnostics")
        # The U6's serial number (the stand-in's) names the hardware.
        status = self.latest_status("stream_labjack: tactile sensors")
        self.assertEqual(status.hardware_id, "LabJack U6 360012345")
        frequency = self.latest_status("stream_labjack: FrequencyStatus")
        self.assertIsNotNone(frequency)
        self.assertEqual(frequency.level, DiagnosticStatus.OK, frequency.message)

    def test_3_unplug_stops_publication_and_replug_resumes_it(self):
        open(self.unplug_file, "w").close()
        try:
            wait_for(
                lambda: (
                    (s := self.latest_status("stream_labjack: tactile sensors")) is not None
                    and s.level == DiagnosticStatus.ERROR
                ),
                20,
                "an ERROR after the unplug",
            )
            rospy.sleep(0.5)  # what was in flight
            stopped = self.count()
            rospy.sleep(1.0)
            self.assertEqual(self.count(), stopped)  # nothing while unplugged
            last_stamp = self.since(stopped - 1)[0][1].header.stamp.to_sec()
        finally:
            os.remove(self.unplug_file)
        wait_for(lambda: self.count() >= stopped + RATE, 20, "a second of scans after replug")
        resumed = [m.header.stamp.to_sec() for _, m in self.since(stopped)]
        self.assertGreater(resumed[0], last_stamp + 1.0)  # the gap is in the stamps
        self.assertTrue((np.diff(resumed) > 0).all())


if __name__ == "__main__":
    rospy.init_node("test_labjack_stream")
    rostest.rosrun("tactile_grasp_controller", "labjack_stream", Stream)
