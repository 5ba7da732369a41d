"""`tactile-grasp simulate`, run as a user runs it."""

import subprocess
import sys
from pathlib import Path

from tactile_grasp_controller.simulation.grasp import CONTROLLERS

from tactile_grasp_controller import cli

PNG = b"\x89PNG\r\n\x1a\n"


def tactile_grasp(*args):
    return subprocess.run(
        [str(Path(sys.executable).with_name("tactile-grasp")), *args],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def test_single_grasp_writes_its_bag_and_figure(tmp_path):
    result = tactile_grasp(
        "simulate",
        "grasp",
        "--object",
        "glass_bottle",
        "--offset",
        "0.012",
        "--duration",
        "3",
        "--out",
        str(tmp_path),
    )
    assert result.returncode == 0, result.stderr
    assert "object moved" in result.stdout
    figure = tmp_path / "grasp_glass_bottle_tactile_seed1.png"
    assert figure.read_bytes().startswith(PNG)
    assert (tmp_path / "bags" / "grasp_glass_bottle_tactile_seed1.bag").stat().st_size > 0


def test_bad_options_exit_2_with_a_message(tmp_path):
    result = tactile_grasp("simulate", "grasp", "--goal", "50", "--out", str(tmp_path))
    assert result.returncode == 2
    assert "goal_force" in result.stderr
    result = tactile_grasp("simulate", "grasp", "--object", "brick")
    assert result.returncode == 2
    assert "invalid choice" in result.stderr


def test_experiment_report_with_tables_and_figures(tmp_path):
    args = ["simulate", "experiment1", "--trials", "2", "--plant", "line", "--no-pictures"]
    assert cli.main([*args, "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report.md").read_text()
    assert "| JTC (trajectory only) |" in report
    assert "| authors' logic |" in report  # the controllers side by side
    assert "28.0 ± 1.5" in report  # the paper's number beside ours
    assert "## Calibration" in report
    assert "Pictures skipped: pictures not asked for" in report
    figure = tmp_path / "figures" / "experiment1_tape_roll_line.png"
    assert figure.read_bytes().startswith(PNG)
    assert len(list((tmp_path / "bags").glob("*.bag"))) == 2 * len(CONTROLLERS)


def test_the_lift_needs_the_mujoco_plant(tmp_path):
    args = ["simulate", "lift", "--plant", "line", "--out", str(tmp_path)]
    assert cli.main(args) == 2


def test_no_bags_option(tmp_path):
    args = ["simulate", "experiment1", "--trials", "1", "--plant", "line", "--no-bags"]
    assert cli.main([*args, "--no-pictures", "--out", str(tmp_path)]) == 0
    assert not (tmp_path / "bags").exists()
