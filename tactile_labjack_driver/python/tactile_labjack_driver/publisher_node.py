"""The rospy publisher: `Acquisition` in a loop, TactileForces out, a tare service, and
diagnostics. Parameters (private, SI units; see publisher_settings.py, checked at start):

  ~device           u6 | fake                                       (u6)
  ~mode             stream (the U6 scans on its clock) | command (polled)   (stream)
  ~scan_rate        Hz, the U6's scan rate in stream mode, 25 up to its limit (150)
  ~calibration      calibration YAML; without it every sensor reads volts x 1 (a warning says so)
  ~rate             Hz, in (0, 1000]: the loop (a reading each in command mode)  (150)
  ~smoothing        weight of a new sample in a moving average, 1: none   (1.0)
  ~topic            where TactileForces go                          (/tactile_forces)
  ~frame_id         header.frame_id                                  (gripper_link)
  ~serial           the U6's serial number; unset: the first found
  ~gain_index, ~resolution_index       LabJack AIN24 settings       (3: x1000, 0: default)
  ~tare_readings    readings averaged by ~tare                      (100)
  ~tare_max_force   N: a tare that would move a zero further is refused (0.5)
  ~save_tare        write a successful tare into ~calibration       (false)
  ~fake/volts, ~fake/noise, ~fake/unplug_after, ~fake/seed   the fake device's script

A reading at the limit of the gain's input range is published as NaN (the controller takes
it as invalid and holds that chain) and named in diagnostics.
"""

from __future__ import annotations

import functools
import random

import rospy
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_updater import (
    DiagnosticStatusWrapper,
    FrequencyStatus,
    FrequencyStatusParam,
    Updater,
)
from std_srvs.srv import Trigger, TriggerResponse
from tactile_grasp_controller.msg import TactileForces

from .acquisition import Acquisition
from .calibration import CalibrationError, default_calibration, load_calibration, save_calibration
from .daq import FakeDaq
from .labjack_u6 import RANGE_VOLTS, LabJackU6
from .labjack_u6_stream import LabJackU6Stream
from .publisher_settings import read_settings


def fake_device_factory(channels, volts, noise, unplug_after, seed, range_volts):
    """The fake device a demo or a test asks for: constant volts plus Gaussian noise, clipped
    at +-range_volts; after `unplug_after` readings (if >= 0) it is gone for good. One
    device, reopened on demand."""
    rng = random.Random(seed)
    device = FakeDaq(
        lambda _index: [v + rng.gauss(0.0, noise) for v in volts],
        channels,
        unplug_after=unplug_after if unplug_after >= 0 else None,
        range_volts=range_volts,
    )
    return lambda: device


class PublisherNode:
    def __init__(self):
        self.settings = settings = read_settings(
            lambda name, default: rospy.get_param("~" + name, default)
        )
        if settings.calibration:
            # The noise thresholds are the calibration commands' business: one that no longer
            # matches its scale is dropped with a warning, not a reason to publish nothing.
            self.calibration = load_calibration(settings.calibration, drop_bad_thresholds=True)
            for reason in self.calibration.dropped:
                rospy.logwarn(f"labjack_publisher: ignored {reason}")
        else:
            self.calibration = default_calibration()
            rospy.logwarn(
                "labjack_publisher: no ~calibration file: forces are raw volts (scale 1 N/V, "
                "bias 0); run `tactile-labjack scale` and `bias` first"
            )
        channels = self.calibration.channels
        self.streaming = settings.device == "u6" and settings.mode == "stream"
        expected_rate = settings.rate  # Hz: a reading per loop, or the stream's scans
        if self.streaming:
            arguments = dict(
                channels=channels,
                gain_index=settings.gain_index,
                scan_rate=settings.scan_rate,
                resolution_index=settings.resolution_index,
                serial=settings.serial,
                clock=rospy.get_time,
            )
            # Made now to check the settings; its scan rate is what the divider really gives.
            expected_rate = LabJackU6Stream(**arguments).scan_rate
            factory = functools.partial(LabJackU6Stream, **arguments)
        elif settings.device == "u6":
            arguments = (channels, settings.gain_index, settings.resolution_index)
            LabJackU6(*arguments, serial=settings.serial)  # validates the settings now
            factory = functools.partial(LabJackU6, *arguments, serial=settings.serial)
        else:
            volts = settings.fake_volts or [0.0] * len(channels)
            if len(volts) != len(channels):
                raise ValueError(f"~fake/volts: {len(channels)} values, one per sensor")
            factory = fake_device_factory(
                channels,
                volts,
                settings.fake_noise,
                settings.fake_unplug_after,
                settings.fake_seed,
                RANGE_VOLTS.get(settings.gain_index, float("inf")),
            )
        self.acquisition = Acquisition(
            factory, self.calibration, rospy.get_time, settings.smoothing
        )
        self.publisher = rospy.Publisher(settings.topic, TactileForces, queue_size=10)
        self.tare_service = rospy.Service("~tare", Trigger, self.tare)
        self.updater = Updater()
        self.hardware_id = f"LabJack U6 ({settings.device})"
        self.updater.setHardwareID(self.hardware_id)
        self.updater.add("tactile sensors", self.diagnose)
        # Within 10 % of the configured rate over the last 5 updates, as diagnostic_updater's
        # frequency status reports it.
        self.frequency_bounds = {"min": expected_rate, "max": expected_rate}
        self.frequency = FrequencyStatus(FrequencyStatusParam(self.frequency_bounds, 0.1, 5))
        self.updater.add(self.frequency)
        self.stream_counts = (0, 0, 0)
        self.saturated_since_report: set[str] = set()
        self.published = 0
        self.rate_window = (rospy.get_time(), 0)
        self.measured_rate = 0.0
        self.reported_gap = None

    def tare(self, _request):
        """Taken from the readings the loop publishes anyway: publication goes on meanwhile."""
        s = self.settings
        request = self.acquisition.request_tare(s.tare_readings, s.tare_max_force)
        timeout = 2.0 * s.tare_readings / s.rate + 2.0
        if not request.done.wait(timeout):
            self.acquisition.cancel_tare("no readings (the device is down?)")
            request.done.wait(1.0)
        if request.biases is None:
            return TriggerResponse(success=False, message=f"tare refused: {request.error}")
        text = ", ".join(
            f"{n} {b:.6g} V" for n, b in zip(self.calibration.names, request.biases, strict=True)
        )
        if s.save_tare:
            try:
                save_calibration(self.calibration, s.calibration)
            except (OSError, CalibrationError) as error:
                return TriggerResponse(
                    success=False,
                    message=f"bias now {text}, but not saved to {s.calibration}: {error}",
                )
            text += f" (saved to {s.calibration})"
        return TriggerResponse(success=True, message=f"bias now {text}")

    def diagnose(self, status: DiagnosticStatusWrapper):
        now = rospy.get_time()
        last = self.acquisition.last_sample
        age = now - last.stamp if last else float("inf")
        # Saturated since the last report, however briefly (diagnostics come about once a
        # second, samples 200 times).
        saturated, self.saturated_since_report = sorted(self.saturated_since_report), set()
        if self.acquisition.state != "connected":
            status.summary(DiagnosticStatus.ERROR, f"device down: {self.acquisition.last_error}")
        elif saturated:
            status.summary(
                DiagnosticStatus.ERROR,
                f"{', '.join(saturated)} at the limit of the input range: published as NaN",
            )
        elif age > 0.5:
            status.summary(DiagnosticStatus.WARN, f"no sample for {age:.2f} s")
        else:
            status.summary(DiagnosticStatus.OK, "publishing")
        status.add("state", self.acquisition.state)
        status.add("rate [Hz]", f"{self.measured_rate:.1f}")
        status.add("age of last sample [s]", f"{age:.3f}")
        status.add("samples", str(self.acquisition.samples))
        status.add("saturated samples", str(self.acquisition.saturated_samples))
        if self.streaming:
            # Since the device was last opened: scans the device skipped (buffer overflow)
            # or that were lost on USB, and the anchors of the scan clock to ROS time.
            missed, lost, anchors = self.stream_counts
            status.add("missed scans", str(missed))
            status.add("lost packets", str(lost))
            status.add("scan clock anchors", str(anchors))
        if self.acquisition.last_gap:
            gap = self.acquisition.last_gap
            status.add("last gap [s]", f"{gap.end - gap.start:.3f} ({gap.reason})")
        return status

    def step(self):
        """Publishes every sample since the last step; False when there was none."""
        samples = self.acquisition.poll_scans()
        device = self.acquisition.device
        serial = getattr(device, "serial_number", None)
        if serial is not None and self.hardware_id != f"LabJack U6 {serial}":
            self.hardware_id = f"LabJack U6 {serial}"
            self.updater.setHardwareID(self.hardware_id)
        if device is not None and hasattr(device, "missed_scans"):
            self.stream_counts = (device.missed_scans, device.lost_packets, device.anchors)
        gap = self.acquisition.last_gap
        if gap is not None and gap is not self.reported_gap:
            self.reported_gap = gap
            rospy.logwarn(
                f"labjack_publisher: readings resumed after a {gap.end - gap.start:.2f} s gap "
                f"({gap.reason})"
            )
        if not samples:
            if self.acquisition.state != "connected":
                rospy.logerr_throttle(5, f"labjack_publisher: {self.acquisition.last_error}")
            return False
        for sample in samples:
            self.publish(sample)
        return True

    def publish(self, sample):
        if any(sample.saturated):
            names = [n for n, f in zip(self.calibration.names, sample.saturated, strict=True) if f]
            self.saturated_since_report.update(names)
            rospy.logerr_throttle(
                5, f"labjack_publisher: {', '.join(names)} at the input range limit (NaN)"
            )
        message = TactileForces()
        message.header.stamp = rospy.Time.from_sec(sample.stamp)
        message.header.frame_id = self.settings.frame_id
        message.names = self.calibration.names
        message.forces = sample.forces
        self.publisher.publish(message)
        self.frequency.tick()
        self.published += 1
        start, count = self.rate_window
        if sample.stamp - start >= 1.0:
            self.measured_rate = (self.published - count) / (sample.stamp - start)
            self.rate_window = (sample.stamp, self.published)

    def spin(self):
        rate = rospy.Rate(self.settings.rate)
        while not rospy.is_shutdown():
            self.step()
            self.updater.update()
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                break
        self.acquisition.close()


def main():
    rospy.init_node("labjack_publisher")
    try:
        node = PublisherNode()
    except (CalibrationError, ValueError, TypeError) as error:
        rospy.logfatal(f"labjack_publisher: {error}")
        return 1
    node.spin()
    return 0
