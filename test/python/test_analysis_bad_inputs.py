"""`tactile-grasp analyze` on inputs it cannot analyse: each is named in one line, the exit
code is 1, the other bags are still analysed, and nothing of a bad bag reaches the tables."""

import csv
import sqlite3
from pathlib import Path

import numpy as np
import pytest
import synthetic_bags as sb
from bag_readers import READERS
from tactile_grasp_controller.analysis import column_batches

from tactile_grasp_controller import cli


@pytest.fixture
def reader(monkeypatch, compiled):
    """Every read in this process through one reader (analyze runs one bag in-process)."""
    original = column_batches.batches

    def forced(*args, **kwargs):
        kwargs["compiled"] = compiled
        return original(*args, **kwargs)

    monkeypatch.setattr(column_batches, "batches", forced)
    return compiled


def run(capsys, *args):
    code = cli.main(["analyze", *map(str, args)])
    captured = capsys.readouterr()
    return code, captured.err.splitlines(), captured.out


def bags_in(out):
    with open(out / "grasps.csv") as stream:
        return [r["bag"] for r in csv.DictReader(stream)]


def ros2_folder(tmp_path):
    folder = tmp_path / "rosbag2_2026_12_15"
    folder.mkdir()
    (folder / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  version: 5\n")
    sqlite3.connect(folder / "rosbag2_2026_12_15_0.db3").execute("create table t (x)").close()
    return folder


def test_an_unfinished_recording_in_a_folder_is_named(tmp_path, capsys):
    folder = tmp_path / "bags"
    folder.mkdir()
    good = sb.write_grasp_bag(folder / "good.bag")
    active = sb.unfinished(good, folder / "later.bag.active")
    code, err, _ = run(capsys, folder, "--out", tmp_path / "out")
    assert code == 1
    [line] = [e for e in err if str(active) in e]
    assert "unfinished recording" in line and f"rosbag reindex {active}" in line
    assert bags_in(tmp_path / "out") == [str(good)]


def test_a_reindexed_active_recording_is_analysed(tmp_path, capsys):
    """`rosbag reindex` rewrites a .bag.active in place: then it is a bag like any other."""
    indexed = tmp_path / "done.bag.active"
    indexed.write_bytes(sb.write_grasp_bag(tmp_path / "src.bag").read_bytes())
    code, _, _ = run(capsys, indexed, "--out", tmp_path / "out")
    assert code == 0
    assert bags_in(tmp_path / "out") == [str(indexed)]


def test_an_empty_folder_is_an_error(tmp_path, capsys):
    (tmp_path / "none").mkdir()
    code, err, _ = run(capsys, tmp_path / "none", "--out", tmp_path / "out")
    assert code == 1
    assert any("no bags in it" in e for e in err)


def test_a_ros2_bag_folder_is_not_supported(tmp_path, capsys):
    folder = ros2_folder(tmp_path)
    code, err, _ = run(capsys, folder, "--out", tmp_path / "out")
    assert code == 1
    [line] = [e for e in err if str(folder) in e]
    assert "ROS 2 bag: not supported" in line


@pytest.mark.parametrize("suffix", [".db3", ".mcap"])
def test_a_ros2_file_is_not_supported(tmp_path, capsys, suffix):
    path = tmp_path / f"r{suffix}"
    if suffix == ".db3":
        sqlite3.connect(path).execute("create table t (x)").close()
    else:
        path.write_bytes(b"\x89MCAP0\r\n" + bytes(100))
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    code, err, _ = run(capsys, path, good, "--out", tmp_path / "out")
    assert code == 1
    [line] = [e for e in err if str(path) in e]
    assert "ROS 2 bag: not supported" in line
    assert bags_in(tmp_path / "out") == [str(good)]


@READERS
def test_a_wrong_type_on_the_tactile_topic_is_named(tmp_path, capsys, reader):
    bag = sb.BagBuilder(tmp_path / "w.bag")
    bag.goal(0.0, [0.0, 0.0])
    for k in range(50):
        bag.write(
            "/tactile_forces",
            "std_msgs/msg/Float64",
            k * 0.01,
            bag.types["std_msgs/msg/Float64"](data=1.0),
        )
    bag.close()
    code, err, _ = run(capsys, tmp_path / "w.bag", "--out", tmp_path / "out")
    assert code == 1
    [line] = err[-1:]
    assert "/tactile_forces is std_msgs/msg/Float64, expected" in line
    assert "TactileForces" in line


@READERS
def test_a_truncated_bag_suggests_reindexing(tmp_path, capsys, reader):
    path = sb.write_grasp_bag(tmp_path / "t.bag")
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    code, err, _ = run(capsys, path, "--out", tmp_path / "out")
    assert code == 1
    [line] = [e for e in err if str(path) in e]
    assert f"rosbag reindex {path}" in line


@READERS
def test_nothing_of_a_bag_corrupt_after_some_grasps_reaches_the_tables(tmp_path, capsys, reader):
    bad = sb.write_grasps_bag(tmp_path / "late.bag", count=12)
    data = bytearray(bad.read_bytes())
    at = int(len(data) * 0.8)
    data[at : at + 4000] = bytes(range(256)) * 15 + bytes(160)  # a chunk's middle overwritten
    bad.write_bytes(bytes(data))
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    out = tmp_path / "out"
    code, err, stdout = run(capsys, bad, good, "--out", out)
    assert code == 1
    assert len([e for e in err if str(bad) in e]) == 1
    assert bags_in(out) == [str(good)]
    assert not list((out / "figures").glob("late_*"))
    assert "1 grasps from 1 bags" in stdout


def test_out_naming_a_file_is_one_line(tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("")
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    code, err, _ = run(capsys, good, "--out", target)
    assert code == 1
    assert err[-1] == f"error: --out {target}: a file, not a folder"


def test_with_nothing_analysed_the_report_is_well_formed(tmp_path, capsys):
    out = tmp_path / "out"
    code, _, _ = run(capsys, tmp_path / "absent.bag", "--out", out)
    assert code == 1
    report = (out / "analysis.md").read_text()
    assert "| group |" not in report and "No grasp with contact was analysed." in report
    with open(out / "grasps.csv") as stream:
        header = next(csv.reader(stream))
    assert header[:4] == ["bag", "grasp", "goal_id", "start"]


@pytest.mark.parametrize("window", ["4:2", "a:b", "1"])
def test_a_bad_window_is_refused(tmp_path, capsys, window):
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    with pytest.raises(SystemExit) as exit_:
        cli.main(["analyze", str(good), "--window", window])
    assert exit_.value.code == 2
    assert "--window" in capsys.readouterr().err


@pytest.mark.parametrize("joints", ["left=", "a,b=c", ","])
def test_bad_joints_are_refused(tmp_path, capsys, joints):
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    code, err, _ = run(capsys, good, "--joints", joints, "--out", tmp_path / "out")
    assert code == 1 and err[-1].startswith("error: --joints")


def test_a_controller_yaml_without_joints_is_refused(tmp_path, capsys):
    yaml = tmp_path / "c.yaml"
    yaml.write_text("gripper_controller: {type: x}\n")
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    code, err, _ = run(capsys, good, "--controller-config", yaml, "--out", tmp_path / "out")
    assert code == 1 and "no `joints` list" in err[-1]


def tiago_session():
    import tiago_bags as tb

    return tb.Session()


@READERS
def test_a_grasp_without_forces_is_measured_as_such(tmp_path, capsys, reader):
    """The tactile driver down during the second grasp; two goals at the same time."""
    s = tiago_session()
    s.goal(0.0, "g1")
    s.grasp(0.0, 4.0)
    s.result(4.0, "g1", status=3)
    s.goal(5.0, "g2")
    s.records += [r for r in _joints_only(5.0, 9.0)]
    s.goal(9.5, "g3")
    s.goal(9.5, "g4")
    path = s.save(tmp_path / "driver_down.bag")
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    out = tmp_path / "out"
    code, err, _ = run(capsys, path, good, "--out", out)
    assert code == 0, err
    with open(out / "grasps.csv") as stream:
        rows = [r for r in csv.DictReader(stream) if r["bag"] == str(path)]
    assert [r["goal_id"] for r in rows] == ["g1", "g2", "g3", "g4"]
    assert rows[0]["contact"] == "True" and rows[1]["contact"] == "False"
    assert rows[1]["peak_force"] == "nan"


def _joints_only(start, stop):
    import tiago_bags as tb

    s = tb.Session()
    for k in range(round((stop - start) * 100)):
        s.joint_states(start + k / 100, (0.04, 0.03))
    return s.records


@READERS
def test_tactile_messages_without_names(tmp_path, capsys, reader):
    bag = sb.BagBuilder(tmp_path / "nameless.bag")
    bag.goal(0.0, [0.0, 0.0])
    for k in range(100):
        message = bag.types["tactile_grasp_controller/msg/TactileForces"](
            header=bag._header(k * 0.01), names=[], forces=np.zeros(0)
        )
        bag.write(
            "/tactile_forces", "tactile_grasp_controller/msg/TactileForces", k * 0.01, message
        )
    bag.close()
    code, err, _ = run(capsys, tmp_path / "nameless.bag", "--out", tmp_path / "out")
    assert code == 0  # a grasp without contact: a row, measured as such
    assert not any("Traceback" in e for e in err)
    assert bags_in(tmp_path / "out") == [str(tmp_path / "nameless.bag")]


@pytest.mark.parametrize("kind", ["name too long", "unreadable"])
def test_an_unreadable_input_is_one_line(tmp_path, capsys, kind):
    bad = tmp_path / ("x" * 300 + ".bag") if kind == "name too long" else Path("/proc/self/mem")
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    code, err, _ = run(capsys, bad, good, "--out", tmp_path / "out")
    assert code == 1
    [line] = [e for e in err if str(bad) in e]
    assert "cannot be read" in line or "no such file" in line or "not a ROS 1 bag" in line
    assert bags_in(tmp_path / "out") == [str(good)]


def test_the_compiled_reader_asked_for_where_it_was_not_built(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(column_batches, "compiled_reader_available", lambda: False)
    good = sb.write_grasp_bag(tmp_path / "good.bag")
    code, err, _ = run(capsys, good, "--reader", "compiled", "--out", tmp_path / "out")
    assert code == 1 and err[-1].startswith("error: --reader compiled")
