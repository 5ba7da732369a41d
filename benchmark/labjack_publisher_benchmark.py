"""The LabJack publisher on the fake device: its own cost per sample (read, stamp, convert,
message, publish to one subscriber) and the highest rate it sustains, `step()` called back to
back (not paced by `~rate`).
Needs a ROS master (tools/run_labjack_benchmark.sh starts a private one)."""

from __future__ import annotations

import resource
import statistics
import threading
import time

import rospy
from tactile_grasp_controller.msg import TactileForces
from tactile_labjack_driver.publisher_node import PublisherNode

DURATION = 5.0  # s per run
RUNS = 3


def main() -> None:
    rospy.init_node("labjack_benchmark", disable_signals=True)
    rospy.set_param("~device", "fake")
    rospy.set_param("~fake/volts", [0.001, 0.002])  # within x1000's +-10 mV
    rospy.set_param("~fake/noise", 1e-4)
    rospy.set_param("~topic", "/benchmark/tactile_forces")
    received = [0]
    lock = threading.Lock()

    def count(_message):
        with lock:
            received[0] += 1

    rospy.Subscriber("/benchmark/tactile_forces", TactileForces, count, queue_size=10000)
    node = PublisherNode()
    deadline = time.monotonic() + 5.0
    while node.publisher.get_num_connections() == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    per_sample, rates, delivered = [], [], []
    for _ in range(RUNS):
        with lock:
            received[0] = 0
        steps = 0
        start = time.perf_counter()
        while time.perf_counter() - start < DURATION:
            node.step()
            steps += 1
        elapsed = time.perf_counter() - start
        time.sleep(0.5)  # let the subscriber drain before counting what arrived
        with lock:
            delivered.append(received[0] / steps)
        per_sample.append(elapsed / steps)
        rates.append(steps / elapsed)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"labjack publisher, fake device, {RUNS} x {DURATION:.0f} s: "
        f"{statistics.median(per_sample) * 1e6:.0f} us per sample (median), "
        f"sustained {statistics.median(rates):.0f} samples/s, "
        f"{min(delivered) * 100:.1f} % received by a subscriber in the same process; "
        f"peak RSS {peak_mb:.0f} MB"
    )
    rospy.signal_shutdown("benchmark done")


if __name__ == "__main__":
    main()
