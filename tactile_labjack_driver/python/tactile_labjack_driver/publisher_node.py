"""The rospy publisher: `Acquisition` in a loop, TactileForces out, a tare service, and
diagnostics. Parameters (private, SI units):

  ~device           u6 | fake                      (u6)
  ~calibration      calibration YAML; without it every sensor reads volts x 1 (a warning says so)
  ~rate             Hz, 0: as fast as the device answers           (0)
  ~smoothing        weight of a new sample in a moving average, 1: none   (1.0)
  ~topic            where TactileForces go                         (/tactile_forces)
  ~gain_index, ~resolution_index       LabJack AIN24 settings      (3: x1000, 0: default)
  ~tare_readings    readings averaged by ~tare                     (100)
  ~fake/volts, ~fake/noise, ~fake/unplug_after, ~fake/seed   the fake device's script
"""

from __future__ import annotations

import functools
import random
import threading

import rospy
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_updater import DiagnosticStatusWrapper, Updater
from std_srvs.srv import Trigger, TriggerResponse
from tactile_grasp_controller.msg import TactileForces

from .acquisition import Acquisition
from .calibration import CalibrationError, default_calibration, load_calibration
from .daq import DaqError, FakeDaq
from .labjack_u6 import GAIN_X1000, LabJackU6


def fake_device_factory(channels, volts, noise, unplug_after, seed):
    """The fake device a demo or a test asks for: constant volts plus Gaussian noise; after
    `unplug_after` readings (if >= 0) it is gone for good. One device, reopened on demand."""
    rng = random.Random(seed)
    device = FakeDaq(
        lambda _index: [v + rng.gauss(0.0, noise) for v in volts],
        channels,
        unplug_after=unplug_after if unplug_after >= 0 else None,
    )
    return lambda: device


class PublisherNode:
    def __init__(self):
        calibration_file = rospy.get_param("~calibration", "")
        if calibration_file:
            self.calibration = load_calibration(calibration_file)
        else:
            self.calibration = default_calibration()
            rospy.logwarn(
                "labjack_publisher: no ~calibration file: forces are raw volts (scale 1 N/V, "
                "bias 0); run `tactile-labjack scale` and `bias` first"
            )
        channels = self.calibration.channels
        device = rospy.get_param("~device", "u6")
        if device == "u6":
            gain = int(rospy.get_param("~gain_index", GAIN_X1000))
            resolution = int(rospy.get_param("~resolution_index", 0))
            LabJackU6(channels, gain, resolution)  # validates the settings now
            factory = functools.partial(LabJackU6, channels, gain, resolution)
        elif device == "fake":
            volts = [float(v) for v in rospy.get_param("~fake/volts", [0.0] * len(channels))]
            if len(volts) != len(channels):
                raise ValueError(f"~fake/volts: {len(channels)} values, one per sensor")
            factory = fake_device_factory(
                channels,
                volts,
                float(rospy.get_param("~fake/noise", 0.0)),
                int(rospy.get_param("~fake/unplug_after", -1)),
                int(rospy.get_param("~fake/seed", 1)),
            )
        else:
            raise ValueError(f"~device must be 'u6' or 'fake', not {device!r}")
        self.rate = float(rospy.get_param("~rate", 0.0))
        if self.rate < 0:
            raise ValueError("~rate: >= 0 Hz")
        self.tare_readings = int(rospy.get_param("~tare_readings", 100))
        self.acquisition = Acquisition(
            factory, self.calibration, rospy.get_time, float(rospy.get_param("~smoothing", 1.0))
        )
        self.lock = threading.Lock()  # the loop and the tare service share the device
        self.publisher = rospy.Publisher(
            rospy.get_param("~topic", "/tactile_forces"), TactileForces, queue_size=10
        )
        self.tare_service = rospy.Service("~tare", Trigger, self.tare)
        self.updater = Updater()
        self.updater.setHardwareID(f"LabJack U6 ({device})")
        self.updater.add("tactile sensors", self.diagnose)
        self.published = 0
        self.rate_window = (rospy.get_time(), 0)
        self.measured_rate = 0.0
        self.reported_gap = None

    def tare(self, _request):
        with self.lock:
            try:
                biases = self.acquisition.tare(self.tare_readings)
            except DaqError as error:
                return TriggerResponse(success=False, message=f"tare failed: {error}")
        text = ", ".join(
            f"{n} {b:.6g} V" for n, b in zip(self.calibration.names, biases, strict=True)
        )
        return TriggerResponse(success=True, message=f"bias now {text}")

    def diagnose(self, status: DiagnosticStatusWrapper):
        now = rospy.get_time()
        last = self.acquisition.last_sample
        age = now - last.stamp if last else float("inf")
        if self.acquisition.state != "connected":
            status.summary(DiagnosticStatus.ERROR, f"device down: {self.acquisition.last_error}")
        elif age > 0.5:
            status.summary(DiagnosticStatus.WARN, f"no sample for {age:.2f} s")
        else:
            status.summary(DiagnosticStatus.OK, "publishing")
        status.add("state", self.acquisition.state)
        status.add("rate [Hz]", f"{self.measured_rate:.1f}")
        status.add("age of last sample [s]", f"{age:.3f}")
        status.add("samples", str(self.acquisition.samples))
        if self.acquisition.last_gap:
            gap = self.acquisition.last_gap
            status.add("last gap [s]", f"{gap.end - gap.start:.3f} ({gap.reason})")
        return status

    def step(self):
        with self.lock:
            sample = self.acquisition.poll()
        gap = self.acquisition.last_gap
        if gap is not None and gap is not self.reported_gap:
            self.reported_gap = gap
            rospy.logwarn(
                f"labjack_publisher: readings resumed after a {gap.end - gap.start:.2f} s gap "
                f"({gap.reason})"
            )
        if sample is None:
            rospy.logerr_throttle(5, f"labjack_publisher: {self.acquisition.last_error}")
            return False
        message = TactileForces()
        message.header.stamp = rospy.Time.from_sec(sample.stamp)
        message.names = self.calibration.names
        message.forces = sample.forces
        self.publisher.publish(message)
        self.published += 1
        start, count = self.rate_window
        if sample.stamp - start >= 1.0:
            self.measured_rate = (self.published - count) / (sample.stamp - start)
            self.rate_window = (sample.stamp, self.published)
        return True

    def spin(self):
        rate = rospy.Rate(self.rate) if self.rate > 0 else None
        while not rospy.is_shutdown():
            published = self.step()
            self.updater.update()
            if rate is not None:
                rate.sleep()
            elif not published:
                rospy.sleep(0.01)  # the device is down: do not spin on it
        self.acquisition.close()


def main():
    rospy.init_node("labjack_publisher")
    try:
        node = PublisherNode()
    except (CalibrationError, ValueError) as error:
        rospy.logfatal(f"labjack_publisher: {error}")
        return 1
    node.spin()
    return 0
