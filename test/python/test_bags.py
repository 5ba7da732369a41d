"""Every simulated run becomes a ROS 1 bag with the robot's topics, readable by rosbags and,
where installed, by ROS's own rosbag."""

import importlib.util
import subprocess
import sys

import numpy as np
import pytest
from rosbags.rosbag1 import Reader
from tactile_grasp_controller.simulation import bag_writer
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.objects import TAPE_ROLL

from tactile_grasp_controller import messages


@pytest.fixture(scope="module")
def run():
    return run_grasp(GraspSetup(TAPE_ROLL, offset=0.012, duration=4.0))


def read_all(path):
    store = messages.typestore()
    out = {}
    with Reader(path) as reader:
        for connection, timestamp, raw in reader.messages():
            msg = store.deserialize_ros1(raw, connection.msgtype)
            out.setdefault(connection.topic, []).append((timestamp, msg))
    return out


def test_bag_has_the_robot_topics(run, tmp_path):
    path = bag_writer.write_bag(run, tmp_path / "grasp.bag")
    topics = read_all(path)
    assert set(topics) == {
        bag_writer.TOPIC_JOINT_STATES,
        bag_writer.TOPIC_TACTILE,
        bag_writer.TOPIC_GRASP_STATE,
        bag_writer.TOPIC_CONTROLLER_STATE,
        bag_writer.TOPIC_COMMAND,
        bag_writer.TOPIC_OBJECT,
    }
    assert len(topics[bag_writer.TOPIC_JOINT_STATES]) == 400  # 4 s at 100 Hz
    tactile = topics[bag_writer.TOPIC_TACTILE]
    assert 390 <= len(tactile) <= 400  # the load cells' 100 Hz, after their latency
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for _, m in tactile]
    assert np.all(np.diff(stamps) > 0)


def test_bag_contents_match_the_run(run, tmp_path):
    topics = read_all(bag_writer.write_bag(run, tmp_path / "grasp.bag"))
    states = topics[bag_writer.TOPIC_GRASP_STATE]
    i = 250  # the 251st state message is cycle 2500
    _, state = states[i]
    assert list(state.force) == pytest.approx(run.measured_force[2500])
    assert list(state.command) == pytest.approx(run.command[2500])
    assert list(state.joint_phase) == list(run.joint_phase[2500])
    assert list(state.sensor_names) == ["left", "right"]
    _, joints = topics[bag_writer.TOPIC_JOINT_STATES][i]
    assert list(joints.position) == pytest.approx(run.position[2500])
    _, command = topics[bag_writer.TOPIC_COMMAND][0]
    assert command.points[-1].positions.tolist() == pytest.approx([0.0, 0.0])


def test_write_is_atomic(run, tmp_path):
    target = tmp_path / "grasp.bag"
    (tmp_path / "grasp.bag.partial").write_bytes(b"left over from a crash")
    bag_writer.write_bag(run, target)
    assert target.exists()
    assert not (tmp_path / "grasp.bag.partial").exists()


def test_baseline_bag_has_no_grasp_state(tmp_path):
    baseline = run_grasp(GraspSetup(TAPE_ROLL, controller="baseline", duration=1.0))
    topics = read_all(bag_writer.write_bag(baseline, tmp_path / "jtc.bag"))
    assert bag_writer.TOPIC_GRASP_STATE not in topics
    assert bag_writer.TOPIC_CONTROLLER_STATE in topics


@pytest.mark.skipif(importlib.util.find_spec("rosbag") is None, reason="no python3-rosbag")
def test_ros_rosbag_reads_it(run, tmp_path):
    path = bag_writer.write_bag(run, tmp_path / "grasp.bag")
    script = (
        "import rosbag, sys\n"
        "bag = rosbag.Bag(sys.argv[1])\n"
        "n = sum(1 for _ in bag.read_messages(topics=['/gripper_controller/grasp_state']))\n"
        "print(n)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", script, str(path)], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "400"
