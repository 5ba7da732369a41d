"""The analysis on bags written by Debian's rosbag as a TIAGo records them (tiago_bags): all 14
joints in /joint_states, goals preempted by the next one, goal steps within a grasp, a
recording split by `rosbag record --split`; each measure against its known truth, with the
compiled reader and with rosbags."""

import csv
import math
import re

import numpy as np
import pytest
import synthetic_bags as sb
import tiago_bags as tb
from bag_readers import READERS
from tactile_grasp_controller.analysis import (
    analyze,
    column_batches,
    figures,
    grasp_metrics,
    inputs,
    recording,
)

from tactile_grasp_controller import cli


def session(path, compression="none"):
    return three_goals().save(path, compression)


def three_goals():
    """Three goals: one succeeds; one is preempted by the next, whose result arrives just
    after the new goal; the last has no result when the recording stops."""
    s = tb.Session()
    s.goal(0.0, "/pick-1-1700000000.0")
    s.grasp(0.0, 5.0)
    s.result(4.0, "/pick-1-1700000000.0", status=3)
    s.goal(10.0, "/pick-2-1700000010.0")
    s.grasp(10.0, 13.0)
    s.goal(13.0, "/pick-3-1700000013.0")
    s.result(13.005, "/pick-2-1700000010.0", status=2, text="preempted by a new goal")
    s.grasp(13.0, 16.5)
    s.records.sort(key=lambda r: r[4])
    return s


def measure_all(path, compiled, **kwargs):
    grasps = list(recording.read_grasps(path, compiled=compiled, **kwargs))
    return grasps, [grasp_metrics.measure(g)[1] for g in grasps]


@READERS
def test_travel_is_measured_on_the_sensors_own_joint_not_on_the_first_of_14(tmp_path, compiled):
    grasps, rows = measure_all(session(tmp_path / "tiago.bag"), compiled)
    assert grasps[0].joints == tb.GRIPPER  # the controller's, not /joint_states' 14
    assert grasps[0].sensor_joints == [0, 1]
    assert rows[0].travel_after_first_contact == pytest.approx(sb.TRAVEL, abs=1e-4)
    assert grasps[0].joint_position.shape[1] == 2


@READERS
def test_results_are_matched_to_their_goals_by_id(tmp_path, compiled):
    _, rows = measure_all(session(tmp_path / "tiago.bag"), compiled)
    assert [r.status for r in rows] == ["succeeded", "preempted", "unfinished"]
    assert [r.ended_by for r in rows] == ["result", "next goal", "end of bag"]
    assert [r.goal_id for r in rows] == [
        f"/pick-{k}-17000000{s}.0" for k, s in ((1, "00"), (2, "10"), (3, "13"))
    ]
    assert rows[0].duration == pytest.approx(4.0, abs=1e-6)
    assert rows[1].duration == pytest.approx(3.0, abs=1e-6)
    assert rows[1].result_text == "preempted by a new goal"
    # The preempted goal's result, 5 ms into the next grasp, does not end that grasp.
    assert rows[2].duration == pytest.approx(3.5, abs=0.02)
    for r in rows:
        assert r.contact
        assert r.time_to_first_contact == pytest.approx(0.5, abs=0.011)
        assert r.peak_force == pytest.approx(1.2 * sb.GOAL, abs=0.01)
    assert rows[2].overshoot == pytest.approx(0.2, abs=0.01)
    assert rows[0].start == pytest.approx(tb.EPOCH, abs=1e-3)
    assert rows[0].goal_stamp == pytest.approx(tb.EPOCH, abs=1e-3)


@READERS
def test_two_publishers_of_different_joints_on_joint_states(tmp_path, compiled):
    s = tb.Session()
    s.goal(0.0, "g")
    s.grasp(0.0, 4.5)
    s.result(4.0, "g", status=3)
    # Instead of one publisher of all 14: the arm's and the gripper's, interleaved.
    records = []
    for r in s.records:
        if r[0] != "/joint_states":
            records.append(r)
    s.records = records
    for k in range(450):
        t = k / 100
        s.joint_states(t + 0.0002, (0.0, 0.0), names=tb.TIAGO_JOINTS[:7])
        s.joint_states(t + 0.0004, (sb.left_joint(t), 0.03), names=tb.GRIPPER)
    _, rows = measure_all(s.save(tmp_path / "two.bag"), compiled)
    assert rows[0].travel_after_first_contact == pytest.approx(sb.TRAVEL, abs=1e-4)


def step_force(t, s, start=0.0):
    """Goal 1 N, stepped to 2 N at 3 s (10 % overshoot, in the band 0.3 s later), and a push
    to 3 N at 5-5.2 s."""
    t -= start
    contact = sb.CONTACT[s]
    if t < contact:
        return 0.0
    if t < contact + 0.2:
        return (t - contact) / 0.2
    if t < 3.0:
        return 1.0
    if t < 3.1:
        return 1.0 + 1.2 * (t - 3.0) / 0.1
    if t < 3.3:
        return 2.2
    if 5.0 <= t < 5.2:
        return 3.0
    return 2.0


def step_session(path):
    s = tb.Session()
    s.goal(0.0, "hold")
    s.grasp(0.0, 7.0, goal=lambda t: 1.0 if t < 3.0 else 2.0, force=step_force)
    s.goal(7.0, "release")
    s.result(7.004, "hold", status=2)
    s.grasp(7.0, 8.0, force=lambda t, s_, start: 0.0)
    s.result(8.0, "release", status=3)
    return s.save(path)


@READERS
def test_a_goal_step_is_measured_per_segment_and_within_the_window(tmp_path, compiled):
    path = step_session(tmp_path / "step.bag")
    [hold, _] = list(recording.read_grasps(path, compiled=compiled))
    _, m = grasp_metrics.measure(hold)
    # The first segment against its own goal, 1 N, until the step.
    assert m.goal_force == pytest.approx(1.0)
    assert m.overshoot == pytest.approx(0.0, abs=1e-6)
    assert m.steady_error_mean == pytest.approx(0.0, abs=1e-6)
    # Without a window the push counts as the step's overshoot (documented).
    assert m.step_overshoot == pytest.approx(0.5, abs=1e-6)
    _, w = grasp_metrics.measure(hold, window=(0.0, 4.5))
    assert w.step_overshoot == pytest.approx(0.1, abs=1e-6)
    assert w.step_settling == pytest.approx(0.3, abs=0.04)
    e, _ = grasp_metrics.measure(hold)
    segments = grasp_metrics.segment_measures(hold, e)
    assert [round(s.goal_force, 6) for s in segments] == [1.0, 2.0]
    assert segments[1].start == pytest.approx(3.0, abs=0.011)
    assert segments[1].steady_error_mean == pytest.approx(0.0, abs=1e-6)


def test_the_window_option_and_segments_csv(tmp_path):
    path = step_session(tmp_path / "step.bag")
    out = tmp_path / "out"
    assert cli.main(["analyze", str(path), "--out", str(out), "--window", "0:4.5"]) == 0
    with open(out / "grasps.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert float(rows[0]["step_overshoot"]) == pytest.approx(0.1, abs=1e-6)
    assert rows[0]["status"] == "preempted" and rows[1]["status"] == "succeeded"
    with open(out / "segments.csv") as stream:
        segments = list(csv.DictReader(stream))
    assert [s["segment"] for s in segments] == ["0", "1"]
    assert "Window: 0 s to 4.5 s." in (out / "analysis.md").read_text()


def test_rows_are_traceable_and_times_carry_no_float_noise(tmp_path):
    path = session(tmp_path / "tiago.bag")
    out = tmp_path / "out"
    assert cli.main(["analyze", str(path), "--out", str(out), "--export", "csv"]) == 0
    with open(out / "grasps.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert [r["bag"] for r in rows] == [str(path)] * 3
    assert rows[1]["goal_id"] == "/pick-2-1700000010.0"
    assert rows[1]["duration"] == "3.0"
    assert rows[0]["result_code"] == "0"
    for r in rows:
        for key in ("time_to_first_contact", "duration", "start"):
            assert not re.search(r"\d{11,}", r[key]), r[key]  # 0.51, not 0.5100000000000001
    report = (out / "analysis.md").read_text()
    assert "| tiago (tactile) | 3 | 1 succeeded, 1 preempted, 1 unfinished |" in report
    forces = out / "series" / "tiago_grasp1_forces.csv"
    with open(forces) as stream:
        table = list(csv.reader(stream))
    assert table[0] == ["t [s since the goal]", "left [N]", "right [N]"]
    assert len(table) - 1 == 300  # 3 s at 100 Hz, until the next goal
    assert (out / "series" / "tiago_grasp1_joints.csv").exists()


def test_a_group_of_one_shows_no_spread_and_every_group_its_count(tmp_path):
    bags = [session(tmp_path / "tiago.bag"), sb.write_grasp_bag(tmp_path / "single.bag")]
    result = analyze.analyze(bags, tmp_path / "out", analyze.Settings(grasp_figures=False))
    rows = {line.split(" | ")[0]: line for line in result.report.read_text().splitlines()}
    single = rows["| single (tactile)"]
    assert "| 1 | 1 succeeded |" in single and "±" not in single
    assert "| 3 | 1 succeeded, 1 preempted, 1 unfinished |" in rows["| tiago (tactile)"]


def test_figure_functions_return_figures_with_only_the_controlled_joints(tmp_path):
    path = session(tmp_path / "tiago.bag")
    grasp = next(recording.read_grasps(path))
    e, _ = grasp_metrics.measure(grasp)
    kinds = figures.joint_kinds_from_urdf(
        __import__("tactile_grasp_controller.resources").resources.gripper_urdf()
    )
    fig = figures.figure_grasp(grasp, e, 0.21, joint_kinds=kinds)
    top, bottom = fig.axes[:2]
    labels = [
        line.get_label() for line in bottom.get_lines() if not line.get_label().startswith("_")
    ]
    assert sorted(labels) == sorted(f"{j} {w}" for j in tb.GRIPPER for w in ("actual", "commanded"))
    assert bottom.get_ylabel() == "joint position [mm]"
    actual = next(
        line for line in bottom.get_lines() if line.get_label().endswith("left_finger_joint actual")
    )
    assert np.nanmax(actual.get_ydata()) == pytest.approx(40.0, abs=0.01)  # 0.04 m in mm
    # Events 1 ms apart share one label.
    texts = [t.get_text() for t in top.texts]
    assert len(texts) == len(set(texts))
    figures.save(fig, tmp_path / "g.png")
    assert (tmp_path / "g.png").stat().st_size > 10_000


def test_the_comparison_cuts_each_grasp_at_its_end_and_styles_each_group(tmp_path):
    traces = {f"group {g}": [(np.linspace(0, 3, 30), np.full(30, float(g)))] for g in range(12)}
    fig = figures.figure_comparison(traces, 0.21)
    means = [line for line in fig.axes[0].get_lines() if line.get_linewidth() == 2.0]
    styles = {(line.get_color(), line.get_linestyle()) for line in means}
    assert len(means) == 12 and len(styles) == 12
    # analyze's traces end at each grasp's end: the first grasp's result at 4 s, not its tail.
    path = session(tmp_path / "tiago.bag")
    grasps = list(recording.read_grasps(path))
    assert grasps[0].tactile_t[-1] > 4.5  # the data goes on after the result
    part = analyze._analyze_part(
        [path], recording.WHOLE, analyze.Settings(grasp_figures=False), tmp_path
    )
    assert part.traces[0][1][-1] <= 4.0 + 1e-9


@READERS
def test_a_split_recording_given_together_is_one_recording(tmp_path, compiled):
    whole = session(tmp_path / "whole.bag")
    # Split at 11.5 s, mid-grasp, as `rosbag record --split` would.
    names = ["rec_2026-12-15-10-00-00_0.bag", "rec_2026-12-15-10-00-11_1.bag"]
    a, b = _split(three_goals(), tmp_path, names, [11.5])
    [joined], _ = inputs.recordings([b, a])
    assert joined == [a, b]
    _, together = measure_all([a, b], compiled)
    _, reference = measure_all(whole, compiled)
    for x, y in zip(together, reference, strict=True):
        assert x.travel_after_first_contact == pytest.approx(y.travel_after_first_contact)
        assert x.overshoot == pytest.approx(y.overshoot)
        assert x.status == y.status and x.duration == pytest.approx(y.duration)
    # The second part alone: the rest of the grasp begun in the first is named, not measured.
    [alone, *_] = list(recording.read_grasps(b, compiled=compiled))
    assert alone.unclaimed_before == pytest.approx(1.5, abs=0.011)
    assert [w for w in analyze._cut_warnings([b], alone) if "split recording" in w]


def test_the_first_part_alone_warns_that_its_last_grasp_is_cut(tmp_path, capsys):
    full = tb.Session()
    full.goal(0.0, "g1")
    full.grasp(0.0, 3.0)
    full.records = [r for r in full.records if r[4] < round((tb.EPOCH + 1.5) * 1e9)]
    a = full.save(tmp_path / "rec_2026-12-15-10-00-00_0.bag")
    assert cli.main(["analyze", str(a), "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "grasp 0 cut by the end of the recording" in err and "split recording" in err


@READERS
def test_lz4_and_bz2_bags_from_rosbag(tmp_path, compiled):
    reference = measure_all(session(tmp_path / "plain.bag"), compiled)[1]
    for compression in ("lz4", "bz2"):
        rows = measure_all(session(tmp_path / f"{compression}.bag", compression), compiled)[1]
        assert [r.peak_force for r in rows] == [r.peak_force for r in reference]


def comparable(m):
    return {k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in m.row().items()}


@pytest.mark.skipif(not column_batches.compiled_reader_available(), reason="_bag_columns not built")
def test_the_compiled_reader_gives_every_measure_of_the_rosbags_reader(tmp_path):
    bags = [session(tmp_path / "tiago.bag"), step_session(tmp_path / "step.bag")]
    bags.append(sb.write_grasp_bag(tmp_path / "sim.bag", release=True))
    for bag in bags:
        compiled = measure_all(bag, True)[1]
        fallback = measure_all(bag, False)[1]
        assert [comparable(m) for m in compiled] == [comparable(m) for m in fallback]


def preempting_session(count=6):
    """`count` goals, each preempted by the next 3 s later, its result 3 ms after that."""
    s = tb.Session()
    for g in range(count):
        start = 10.0 * g
        s.goal(start, f"g{g}")
        s.grasp(start, start + 3.0)
        if g:
            s.result(start + 0.003, f"g{g - 1}", status=2)
        s.goal(start + 3.0, f"release{g}")
        s.result(start + 3.003, f"g{g}", status=2)
        s.grasp(start + 3.0, start + 4.0, force=lambda t, s_, start: 0.0)
        s.result(start + 4.0, f"release{g}", status=3)
    return s


def test_a_long_bag_split_at_goals_keeps_every_preempted_result(tmp_path, monkeypatch):
    path = preempting_session().save(tmp_path / "long.bag")
    monkeypatch.setattr(analyze, "SPLIT_BYTES", 1)  # split even this small bag
    monkeypatch.setattr(column_batches, "compiled_reader_available", lambda: False)
    settings = analyze.Settings(grasp_figures=False, compiled=False)
    whole = analyze.analyze([path], tmp_path / "one", settings, workers=1)
    split = analyze.analyze([path], tmp_path / "two", settings, workers=2)
    statuses = [m.status for m in whole.metrics]
    assert statuses == ["preempted", "succeeded"] * 6
    assert [m.status for m in split.metrics] == statuses
    assert [m.ended_by for m in split.metrics] == [m.ended_by for m in whole.metrics]
    assert not split.warnings


@READERS
def test_a_rejected_goal_does_not_end_the_active_grasp(tmp_path, compiled):
    s = tb.Session()
    s.goal(0.0, "g1")
    s.grasp(0.0, 4.5)
    s.goal(2.0, "bad")
    s.result(2.001, "bad", status=5, text="joints do not match")
    s.result(4.0, "g1", status=3)
    _, rows = measure_all(s.save(tmp_path / "rejected.bag"), compiled)
    assert [(r.goal_id, r.status) for r in rows] == [("g1", "succeeded"), ("bad", "rejected")]
    assert rows[0].duration == pytest.approx(4.0, abs=1e-6)
    assert rows[0].steady_error_mean == pytest.approx(sb.STEADY_OFFSET, abs=1e-3)
    assert rows[1].result_text == "joints do not match" and not rows[1].contact


@READERS
def test_tactile_stamps_on_another_clock_fall_back_to_bag_time(tmp_path, compiled):
    s = three_goals()
    offset = round(0.3e9)
    s.records = [
        (*r[:5], _restamped(r[5], offset)) if r[0] == "/tactile_forces" else r for r in s.records
    ]
    grasps, rows = measure_all(s.save(tmp_path / "clock.bag"), compiled)
    assert grasps[0].tactile_at_bag_time
    assert grasps[0].tactile_clock_offset == pytest.approx(-0.3, abs=0.002)
    reference = measure_all(session(tmp_path / "same.bag"), compiled)[1]
    assert rows[0].settling_time == pytest.approx(reference[0].settling_time, abs=0.002)
    warnings = analyze._cut_warnings([tmp_path / "clock.bag"], grasps[0])
    assert any("not synchronised" in w for w in warnings)


def _restamped(raw: bytes, offset_ns: int) -> bytes:
    """A message whose header stamp is `offset_ns` later (its sender's clock ahead)."""
    import struct

    data = bytearray(raw)
    sec, nsec = struct.unpack_from("<II", data, 4)
    ns = sec * 10**9 + nsec + offset_ns
    struct.pack_into("<II", data, 4, ns // 10**9, ns % 10**9)
    return bytes(data)


def test_a_window_after_contact_keeps_the_grasp_and_its_step(tmp_path):
    path = step_session(tmp_path / "step.bag")
    [hold, _] = list(recording.read_grasps(path))
    _, m = grasp_metrics.measure(hold, window=(2.5, 4.5))
    assert m.contact and m.time_to_first_contact == pytest.approx(0.5, abs=0.011)
    assert m.step_overshoot == pytest.approx(0.1, abs=1e-6)


def test_rosbag_split_parts_with_their_own_dates_are_joined(tmp_path):
    """rosbag record --split stamps each part with the time it was opened."""
    names = ["session_2026-12-15-10-00-00_0.bag", "session_2026-12-15-10-00-11_1.bag"]
    a, b = _split(three_goals(), tmp_path, names, [11.5])
    runs, warnings = inputs.recordings([a, b])
    assert runs == [[a, b]] and not warnings
    out = tmp_path / "out"
    assert cli.main(["analyze", str(tmp_path), "--out", str(out)]) == 0
    with open(out / "grasps.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert [r["status"] for r in rows] == ["succeeded", "preempted", "unfinished"]


def test_separate_trials_named_like_parts_are_not_joined(tmp_path):
    a = tb.Session()
    a.goal(0.0, "g")
    a.grasp(0.0, 4.0)
    a.result(4.0, "g", status=3)
    b = tb.Session()
    b.epoch = tb.EPOCH + 600  # ten minutes later
    b.goal(0.0, "g")
    b.grasp(0.0, 4.0)
    b.result(4.0, "g", status=3)
    first, second = a.save(tmp_path / "trial_1.bag"), b.save(tmp_path / "trial_2.bag")
    runs, _ = inputs.recordings([first, second])
    assert runs == [[first], [second]]


def test_a_missing_middle_part_is_named(tmp_path):
    full = preempting_session(3)
    parts = [tb.Session() for _ in range(3)]
    for r in full.records:
        parts[min(2, int((r[4] * 1e-9 - tb.EPOCH) // 10))].records.append(r)
    dates = ("10-00-00", "10-00-10", "10-00-20")
    paths = [
        p.save(tmp_path / f"s_2026-12-15-{d}_{k}.bag")
        for k, (p, d) in enumerate(zip(parts, dates, strict=True))
    ]
    runs, warnings = inputs.recordings([paths[0], paths[2]])
    assert runs == [[paths[0]], [paths[2]]]
    [warning] = warnings
    assert "part 1 of the split recording is missing" in warning


def test_recordings_of_the_same_name_in_two_folders_keep_their_own_files(tmp_path):
    bags = []
    for day in ("dayA", "dayB"):
        (tmp_path / day).mkdir()
        bags.append(session(tmp_path / day / "trial.bag"))
    out = tmp_path / "out"
    settings = analyze.Settings(export=True)
    result = analyze.analyze(bags, out, settings, workers=1)
    names = sorted(p.name for p in result.figures if "comparison" not in p.name)
    assert names == sorted(f"{d}_trial_grasp{k}.png" for d in ("dayA", "dayB") for k in range(3))
    assert all(p.exists() for p in result.figures + result.series)


def test_a_pal_style_controller_file_gives_the_tactile_controllers_joints(tmp_path):
    yaml = tmp_path / "controllers.yaml"
    yaml.write_text(
        "arm_controller:\n  type: position_controllers/JointTrajectoryController\n"
        "  joints: [arm_1_joint, arm_2_joint]\n"
        "gripper_controller:\n  type: tactile_grasp_controller/TactileGraspController\n"
        "  joints: [gripper_left_finger_joint, gripper_right_finger_joint]\n"
    )
    assert recording.JointMap.from_controller_yaml(yaml).joints == tuple(tb.GRIPPER)
    yaml.write_text(
        yaml.read_text().replace("tactile_grasp_controller/TactileGraspController", "x")
    )
    with pytest.raises(ValueError, match="several controllers with joints"):
        recording.JointMap.from_controller_yaml(yaml)


def test_a_misspelt_joint_is_named(tmp_path):
    s = tb.Session()
    s.goal(0.0, "g")
    s.grasp(0.0, 4.5, state=False)
    s.result(4.0, "g", status=3)
    path = s.save(tmp_path / "jtc.bag")
    joints = recording.JointMap.parse("gripper_left_fingr_joint,gripper_right_finger_joint")
    [grasp] = list(recording.read_grasps(path, joints=joints))
    assert any(
        "gripper_left_fingr_joint is never" in w for w in analyze._cut_warnings([path], grasp)
    )


def _split(full, tmp_path, names, at):
    """`full`'s records in parts cut at bag times `at` (s), saved under `names`."""
    cuts = [round((tb.EPOCH + a) * 1e9) for a in at]
    parts = [tb.Session() for _ in names]
    for r in full.records:
        parts[sum(r[4] >= c for c in cuts)].records.append(r)
    return [p.save(tmp_path / n) for p, n in zip(parts, names, strict=True)]


def test_two_split_sessions_with_one_prefix_are_two_recordings(tmp_path):
    a = _split(
        three_goals(),
        tmp_path,
        ["s_2026-12-15-10-00-00_0.bag", "s_2026-12-15-10-00-11_1.bag"],
        [11.5],
    )
    later = three_goals()
    later.records = [(*r[:4], r[4] + 3600 * 10**9, r[5]) for r in later.records]
    b = _split(
        later, tmp_path, ["s_2026-12-15-11-00-00_0.bag", "s_2026-12-15-11-00-11_1.bag"], [3611.5]
    )
    runs, warnings = inputs.recordings(sorted([*a, *b]))
    assert runs == [a, b] and not warnings


def test_rosbags_default_names_and_a_reindexed_last_part_are_joined(tmp_path):
    """rosbag record --split without -o: DATE_N.bag; killed: the last part .bag.active."""
    parts = _split(three_goals(), tmp_path, ["2026-12-15-10-00-00_0.bag", "p1"], [11.5])
    last = parts[1].rename(tmp_path / "2026-12-15-10-00-11_1.bag.active")
    runs, _ = inputs.recordings([parts[0], last])
    assert runs == [[parts[0], last]]
    for compiled in (False, True) if column_batches.compiled_reader_available() else (False,):
        _, rows = measure_all([parts[0], last], compiled)
        assert [r.status for r in rows] == ["succeeded", "preempted", "unfinished"]


def test_trials_recorded_back_to_back_are_not_joined(tmp_path):
    first = tb.Session()
    first.goal(0.0, "g")
    first.grasp(0.0, 4.0)
    first.result(4.0, "g", status=3)
    second = tb.Session()
    second.epoch = tb.EPOCH + 6.0  # 2 s after the first trial's last message
    second.goal(0.0, "g")
    second.grasp(0.0, 4.0)
    second.result(4.0, "g", status=3)
    a, b = first.save(tmp_path / "trial_1.bag"), second.save(tmp_path / "trial_2.bag")
    assert inputs.recordings([a, b])[0] == [[a], [b]]


def test_a_bag_with_rejected_goals_split_across_workers(tmp_path, monkeypatch):
    s = tb.Session()
    for g in range(4):
        start = 10.0 * g
        s.goal(start, f"g{g}")
        s.grasp(start, start + 9.5)
        s.goal(start + 2.0, f"bad{g}")
        s.result(start + 2.001, f"bad{g}", status=5)
        s.result(start + 9.5, f"g{g}", status=3)
    path = s.save(tmp_path / "rejected.bag")
    assert len(recording.goal_times(path)) == 4
    monkeypatch.setattr(analyze, "SPLIT_BYTES", 1)
    monkeypatch.setattr(column_batches, "compiled_reader_available", lambda: False)
    settings = analyze.Settings(grasp_figures=False, compiled=False)
    whole = analyze.analyze([path], tmp_path / "one", settings, workers=1)
    split = analyze.analyze([path], tmp_path / "two", settings, workers=2)
    assert [m.status for m in whole.metrics] == ["succeeded", "rejected"] * 4
    assert [comparable(m) for m in split.metrics] == [comparable(m) for m in whole.metrics]


@READERS
def test_stamps_far_behind_bag_time_fall_back_too(tmp_path, compiled):
    s = three_goals()
    s.records = [
        (*r[:5], _restamped(r[5], -round(0.3e9))) if r[0] == "/tactile_forces" else r
        for r in s.records
    ]
    grasps, _ = measure_all(s.save(tmp_path / "late.bag"), compiled)
    assert grasps[0].tactile_at_bag_time


def test_forces_that_name_no_sensor_are_named(tmp_path):
    s = tb.Session()
    s.goal(0.0, "g")
    s.grasp(0.0, 4.5)
    s.result(4.0, "g", status=3)
    kind = "tactile_grasp_controller/msg/TactileForces"
    renamed = []
    for r in s.records:
        if r[0] == "/tactile_forces":
            message = s.store.deserialize_ros1(r[5], kind)
            message.names = ["a", "b"]
            r = (*r[:5], bytes(s.store.serialize_ros1(message, kind)))
        renamed.append(r)
    s.records = renamed
    path = s.save(tmp_path / "renamed.bag")
    [grasp] = list(recording.read_grasps(path))
    [warning] = [w for w in analyze._cut_warnings([path], grasp) if "name none" in w]
    assert "left, right" in warning
    _, m = grasp_metrics.measure(grasp)
    assert math.isnan(m.settling_time) and math.isnan(m.peak_force)


def test_the_same_warning_for_many_grasps_is_one_line():
    lines = [f"b.bag: grasp {k}: joint x is never in the joint states" for k in range(3)]
    assert analyze.collapse([*lines, "other"]) == [
        "b.bag: grasps 0, 1, 2: joint x is never in the joint states",
        "other",
    ]
