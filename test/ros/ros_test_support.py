"""Helpers shared by the rostest scripts in this folder (each imports it from its own
directory)."""

import time

import rospy


def wait_for(condition, timeout, message):
    """Polls `condition` until it is true; fails with `message` after `timeout` seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if condition():
            return
        time.sleep(0.01)  # polling interval of the condition, not a wait for an effect
    raise AssertionError(f"timed out after {timeout} s: {message}")
