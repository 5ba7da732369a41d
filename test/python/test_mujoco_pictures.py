"""Pictures of a grasp on the MuJoCo plant: the storyboard's moments in order, the images and
the animation written, and a clear error for a run without the scene."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from tactile_grasp_controller.simulation import pictures
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.objects import GLASS_BOTTLE


@pytest.fixture(scope="module")
def lifted():
    setup = GraspSetup(
        GLASS_BOTTLE, offset=0.012, plant_kind="mujoco", lift_start=5.0, duration=7.0
    )
    return run_grasp(setup)


def test_the_storyboard_moments_come_in_the_grasps_order(lifted):
    moments = pictures.key_moments(lifted)
    assert list(moments) == ["approach", "first contact", "force closure", "lift"]
    assert list(moments.values()) == sorted(moments.values())


def test_the_storyboard_and_the_animation_are_rendered(lifted, tmp_path):
    assert pictures.renderer_available() is None  # EGL is a setup dependency
    board = Image.open(pictures.storyboard(lifted, tmp_path / "storyboard.png"))
    assert board.size[0] > 3 * board.size[1]  # four panels side by side
    frames = pictures.render_frames(lifted, [0, len(lifted.time) - 1])
    assert frames[0].shape == (pictures.HEIGHT, pictures.WIDTH, 3)
    # The scene changed between the approach and the lifted end: the pictures show the run.
    assert np.abs(frames[0].astype(int) - frames[1].astype(int)).mean() > 1.0
    gif = Image.open(pictures.animation(lifted, tmp_path / "grasp.gif", fps=5))
    # 7 s at 5 frames per simulated second: 35, less the still ones GIF merges (the hold)
    assert 10 < gif.n_frames <= 35


def test_a_run_without_the_scene_has_no_pictures(tmp_path):
    line = run_grasp(GraspSetup(GLASS_BOTTLE, duration=0.1))
    with pytest.raises(ValueError, match="MuJoCo plant"):
        pictures.storyboard(line, Path(tmp_path / "x.png"))


def test_simulate_grasp_lifts_and_draws_on_request(tmp_path, capsys):
    from tactile_grasp_controller import cli

    argv = ["simulate", "grasp", "--plant", "mujoco", "--lift", "5", "--pictures"]
    assert cli.main([*argv, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "lift: held" in out
    name = "grasp_tape_roll_tactile_mujoco_seed1"
    assert (tmp_path / f"{name}_storyboard.png").exists() and (tmp_path / f"{name}.gif").exists()
