"""`tactile-grasp analyze` and its library on bags whose grasps are known in advance: written
with rosbags here, with Debian's rosbag where it is installed (robot bags come from it), and by
the simulation; and one test per kind of bad bag."""

import csv
import importlib.util
import math
import os
import random
import subprocess
import sys

import pytest
import synthetic_bags as sb
from tactile_grasp_controller.analysis import analyze, column_batches, grasp_metrics, recording
from tactile_grasp_controller.simulation.bag_writer import write_bag
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.objects import TAPE_ROLL

from tactile_grasp_controller import cli


def comparable(metrics):
    """A row in which NaN equals NaN."""
    return {
        k: ("nan" if isinstance(v, float) and math.isnan(v) else v)
        for k, v in metrics.row().items()
    }


def measured(path, **kwargs):
    return [grasp_metrics.measure(g, **kwargs) for g in recording.read_grasps(path)]


def test_events_and_measures_from_the_controllers_grasp_state(tmp_path):
    [(e, m)] = measured(sb.write_grasp_bag(tmp_path / "g.bag"))
    assert e.first_contact == pytest.approx(list(sb.CONTACT), abs=1e-6)
    assert e.force_closure == pytest.approx(sb.CONTACT[1], abs=1e-6)
    assert e.end == pytest.approx(sb.END, abs=1e-6)  # the action result
    assert sb.CONTACT[1] < e.target_reached < sb.CONTACT[1] + sb.RAMP
    assert m.controller == "tactile"
    assert m.time_to_first_contact == pytest.approx(sb.CONTACT[0], abs=1e-6)
    assert m.travel_after_first_contact == pytest.approx(sb.TRAVEL, abs=1e-6)
    assert m.peak_force == pytest.approx(1.2 * sb.GOAL)
    assert m.goal_force == pytest.approx(sb.GOAL)
    assert m.overshoot == pytest.approx(0.2, abs=1e-6)
    assert m.rise_time == pytest.approx(sb.RISE, abs=0.011)  # one 10 ms sample
    assert m.settling_time == pytest.approx(sb.SETTLING, abs=0.011)
    assert m.steady_error_mean == pytest.approx(sb.STEADY_OFFSET, abs=1e-3)
    assert m.steady_error_std == pytest.approx(0.01, rel=0.02)
    assert math.isnan(m.object_displacement)


def test_without_grasp_state_contact_is_the_first_force_above_f_theta(tmp_path):
    [(e, m)] = measured(sb.write_grasp_bag(tmp_path / "g.bag", with_state=False), goal=sb.GOAL)
    # The ramps cross 0.21 N 23 ms after contact: the next 10 ms sample, 30 ms after.
    assert e.first_contact == pytest.approx([c + 0.03 for c in sb.CONTACT], abs=1e-6)
    assert e.force_closure == pytest.approx(sb.CONTACT[1] + 0.03, abs=1e-6)
    assert m.controller == "jtc"
    assert m.overshoot == pytest.approx(0.2, abs=1e-6)
    # Without a goal there is nothing to overshoot.
    [(_, m)] = measured(tmp_path / "g.bag")
    assert math.isnan(m.overshoot) and m.peak_force == pytest.approx(1.8)


def test_a_release_goal_is_a_second_grasp_without_new_contact(tmp_path):
    grasps = measured(sb.write_grasp_bag(tmp_path / "g.bag", release=True))
    assert [m.contact for _, m in grasps] == [True, False]
    assert grasps[0][0].end == pytest.approx(sb.END, abs=1e-6)


def test_topic_names_are_configurable(tmp_path):
    path = sb.write_grasp_bag(tmp_path / "g.bag", with_state=False, tactile_topic="/hand/forces")
    with pytest.raises(recording.BagError, match="no forces recorded"):
        list(recording.read_grasps(path))
    topics = recording.TopicNames(tactile="/hand/forces")
    [grasp] = list(recording.read_grasps(path, topics))
    assert grasp.tactile.shape == (401, 2)


def test_tables_group_trials_and_report_mean_and_std(tmp_path):
    bags = tmp_path / "bags"
    bags.mkdir()
    for seed in (1, 2, 3):
        sb.write_grasp_bag(bags / f"roll_tactile_seed{seed}.bag", start=0.01 * seed)
        sb.write_grasp_bag(bags / f"roll_jtc_seed{seed}.bag", with_state=False)
    out = tmp_path / "out"
    assert cli.main(["analyze", str(bags), "--out", str(out), "--goal", "1.5"]) == 0
    with open(out / "summary.csv") as stream:
        rows = {r["group"]: r for r in csv.DictReader(stream)}
    assert set(rows) == {"roll_tactile", "roll_jtc"}
    assert rows["roll_tactile"]["grasps"] == "3"
    assert float(rows["roll_tactile"]["time_to_first_contact_mean"]) == pytest.approx(0.5)
    assert float(rows["roll_jtc"]["time_to_first_contact_mean"]) == pytest.approx(0.53)
    assert float(rows["roll_jtc"]["time_to_first_contact_std"]) == pytest.approx(0.0, abs=1e-9)
    with open(out / "grasps.csv") as stream:
        assert len(list(csv.DictReader(stream))) == 6
    report = (out / "analysis.md").read_text()
    assert "| roll_tactile | 3 | 3 succeeded | 0.50 ± 0.00 |" in report
    assert (out / "figures" / "comparison.png").stat().st_size > 10_000
    assert len(list((out / "figures").glob("*_grasp0.png"))) == 6


def test_a_group_pattern_names_the_groups(tmp_path):
    for name in ("a_bottle_tactile_1", "b_bottle_tactile_2"):
        sb.write_grasp_bag(tmp_path / f"{name}.bag")
    result = analyze.analyze(
        sorted(tmp_path.glob("*.bag")),
        tmp_path / "out",
        analyze.Settings(grasp_figures=False),
        group_pattern=r"_(bottle)_",
    )
    assert "| bottle (tactile) | 2 |" in result.report.read_text()


@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("svg", b"<?xml"), ("pdf", b"%PDF")])
def test_figures_in_every_format(tmp_path, fmt, magic):
    sb.write_grasp_bag(tmp_path / "g.bag")
    result = analyze.analyze([tmp_path / "g.bag"], tmp_path / "out", analyze.Settings(fmt=fmt))
    assert len(result.figures) == 2  # the grasp's Fig. 4 and the comparison
    for figure in result.figures:
        assert figure.suffix == f".{fmt}"
        assert figure.read_bytes().startswith(magic)


def test_a_simulated_grasp_is_measured_as_the_simulation_saw_it(tmp_path):
    run = run_grasp(GraspSetup(TAPE_ROLL, offset=0.012, duration=4.0))
    [(e, m)] = measured(write_bag(run, tmp_path / "sim.bag"))
    assert m.object_displacement == pytest.approx(abs(run.displacement), abs=1e-6)
    assert m.rest_diameter == pytest.approx(run.rest_diameter, abs=1e-6)
    contact_cycle = next(i for i, c in enumerate(run.contact.any(axis=1)) if c)
    assert e.first == pytest.approx(run.time[contact_cycle], abs=0.011)  # 100 Hz state


ROSBAG_WRITER = """
import sys
import rosbag, rospy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from tactile_grasp_controller.msg import TactileForces
bag = rosbag.Bag(sys.argv[1], "w")
t0 = 1000.0
goal = JointTrajectory(joint_names=["gripper_left_finger_joint", "gripper_right_finger_joint"])
goal.points = [JointTrajectoryPoint(positions=[0, 0], time_from_start=rospy.Duration(2))]
bag.write("/gripper_controller/command", goal, rospy.Time(t0))
for k in range(301):
    t = rospy.Time(t0 + k * 0.01)
    f = [0.0 if k < 50 else 1.0, 0.0 if k < 100 else 1.0]
    m = TactileForces(names=["left", "right"], forces=f)
    m.header.stamp = t
    bag.write("/tactile_forces", m, t)
    j = JointState(name=goal.joint_names, position=[0.04 - 0.0001 * min(k, 100), 0.03])
    bag.write("/joint_states", j, t)
bag.close()
"""


@pytest.mark.skipif(importlib.util.find_spec("rosbag") is None, reason="no python3-rosbag")
def test_a_bag_recorded_by_rosbag_is_analysed(tmp_path, repo_root):
    devel = repo_root / "build" / "devel" / "lib" / "python3" / "dist-packages"
    env = dict(os.environ, PYTHONPATH=str(devel))
    path = tmp_path / "robot.bag"
    run = subprocess.run(
        ["/usr/bin/python3", "-c", ROSBAG_WRITER, str(path)],
        env=env,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    [(e, m)] = measured(path, goal=1.0)
    assert e.first_contact == pytest.approx([0.5, 1.0], abs=1e-6)
    assert m.travel_after_first_contact == pytest.approx(0.005, abs=1e-6)
    assert m.overshoot == pytest.approx(0.0)


# ---- Bad bags: one line each, the others go on ---------------------------------------------


def truncated(tmp_path):
    good = sb.write_grasp_bag(tmp_path / "t.bag")
    data = good.read_bytes()
    good.write_bytes(data[: len(data) // 2])
    return good


def active(tmp_path):
    path = sb.unfinished(sb.write_grasp_bag(tmp_path / "r_src.bag"), tmp_path / "r.bag.active")
    (tmp_path / "r_src.bag").unlink()
    return path


def empty(tmp_path):
    path = tmp_path / "e.bag"
    path.write_bytes(b"")
    return path


def corrupt(tmp_path):
    path = sb.write_grasp_bag(tmp_path / "c.bag")
    data = bytearray(path.read_bytes())
    data[4000:9000] = random.Random(1).randbytes(5000)  # seeded: the same damage every run
    path.write_bytes(bytes(data))
    return path


def no_forces(tmp_path):
    return sb.write_grasp_bag(tmp_path / "n.bag", with_state=False, topics=("joints",))


def missing(tmp_path):
    return tmp_path / "absent.bag"


@pytest.mark.parametrize(
    "make, reason",
    [
        (truncated, "cannot be read"),
        (active, "unfinished recording"),
        (empty, "empty file"),
        (corrupt, ""),
        (no_forces, "no forces recorded"),
        (missing, "no such file"),
    ],
)
def test_a_bad_bag_is_one_line_and_the_others_go_on(tmp_path, capsys, make, reason):
    bad = make(tmp_path)
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    code = cli.main(["analyze", str(bad), str(good), "--out", str(tmp_path / "out")])
    err = [line for line in capsys.readouterr().err.splitlines() if str(bad) in line]
    assert code == 1
    assert len(err) == 1 and reason in err[0]
    with open(tmp_path / "out" / "grasps.csv") as stream:
        assert [r["bag"] for r in csv.DictReader(stream)] == [str(good)]


def test_analysis_runs_without_rospy():
    code = "import sys, tactile_grasp_controller.analysis.analyze; print('rospy' in sys.modules)"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.stdout.strip() == "False", run.stderr


def test_a_long_bag_split_across_workers_gives_the_same_grasps(tmp_path, monkeypatch):
    path = sb.write_grasps_bag(tmp_path / "long.bag", count=9)
    # Only the rosbags reader splits a bag (the compiled one reads it in one pass).
    monkeypatch.setattr(column_batches, "compiled_reader_available", lambda: False)
    monkeypatch.setattr(column_batches, "_bag_columns", None)
    no_figures = analyze.Settings(grasp_figures=False)
    whole = analyze.analyze([path], tmp_path / "one", no_figures, workers=1)
    monkeypatch.setattr(analyze, "SPLIT_BYTES", 1)  # split even this small bag
    parts = analyze._parts([path], recording.DEFAULT_TOPICS, workers=2)  # listed in-process
    assert len(parts) == 4 and parts[0].start is None and parts[-1].stop is None
    split = analyze.analyze([path], tmp_path / "two", no_figures, workers=2)
    assert [m.grasp for m in split.metrics] == list(range(9))
    assert [comparable(m) for m in split.metrics] == [comparable(m) for m in whole.metrics]
    # The grasps differ (forces scaled per grasp), so a shifted split would show.
    assert len({round(m.peak_force, 6) for m in whole.metrics}) == 9


def test_a_goal_change_within_a_grasp_is_measured_as_a_step(tmp_path):
    bag = sb.BagBuilder(tmp_path / "step.bag")
    bag.goal(0.0, [0.0, 0.0])
    for k in range(601):
        t = k * 0.01
        goal = 1.0 if t < 2.0 else 2.0
        value = 0.0 if t < 0.5 else (1.0 if t < 2.0 else (2.2 if t < 2.5 else 2.0))
        bag.tactile(t, [value, value])
        bag.grasp_state(t, [value, value], [t >= 0.5] * 2, t >= 0.5, goal=goal)
    bag.close()
    [grasp] = list(recording.read_grasps(tmp_path / "step.bag"))
    [step] = grasp_metrics.goal_steps(grasp)
    assert step.time == pytest.approx(2.0, abs=1e-6)
    assert step.goal == pytest.approx(2.0)
    assert step.overshoot == pytest.approx(0.1, abs=1e-6)
    assert step.settling == pytest.approx(0.5, abs=0.03)  # the 50 ms smoothing's edge
    _, m = grasp_metrics.measure(grasp)
    assert m.step_overshoot == pytest.approx(0.1, abs=1e-6)
    # Judged only until `until`: a step still outside its band then has not settled.
    [early] = grasp_metrics.goal_steps(grasp, until=2.3)
    assert math.isnan(early.settling)
