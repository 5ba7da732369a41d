"""Pictures of a grasp on the MuJoCo plant, rendered off-screen from the recorded scene: a
storyboard (approach, first contact, force closure, lift) and an animated GIF. Rendering
needs an OpenGL context without a display (EGL, or OSMesa with MUJOCO_GL=osmesa); where there
is none, `renderer_available()` says so and the callers skip the pictures."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco  # off-screen: MUJOCO_GL is set by this package's __init__
import numpy as np

from .grasp import GraspRun, make_plant

WIDTH, HEIGHT = 480, 360


def renderer_available() -> str | None:
    """None if off-screen rendering works here, else why not (one line)."""
    backend = os.environ.get("MUJOCO_GL")
    if backend not in ("egl", "osmesa"):
        # mujoco was imported for on-screen GL (GLFW); without a display its context aborts
        # the process, which no exception handler catches.
        return f"MUJOCO_GL is {backend!r}: set it to egl or osmesa before mujoco is imported"
    try:
        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
        with mujoco.Renderer(model, 16, 16) as renderer:
            renderer.render()
    except Exception as error:  # no EGL/OSMesa library, no device
        return f"no off-screen OpenGL ({os.environ.get('MUJOCO_GL')}): {error}"
    return None


LOOK_AT_HEIGHT = 0.07  # m, above the table
TOUCH = 0.01  # N of true contact force: the physical first touch (far below any noise)


def _camera() -> mujoco.MjvCamera:
    camera = mujoco.MjvCamera()
    camera.lookat[:] = (0.0, 0.0, LOOK_AT_HEIGHT)
    camera.distance, camera.azimuth, camera.elevation = 0.34, 150.0, -15.0
    return camera


def key_moments(run: GraspRun) -> dict[str, int]:
    """Cycle indices of the storyboard's moments that happened in the run."""
    moments = {"approach": 0}
    touching = (run.force > TOUCH).any(axis=1)  # the physical touch, not its late detection
    if touching.any():
        moments["first contact"] = int(np.argmax(touching))
    if run.closure.any():
        moments["force closure"] = int(np.argmax(run.closure))
    if run.lift is not None and run.lift[-1] > 0:
        moments["lift"] = len(run.lift) - 1
    else:
        moments["end"] = len(run.time) - 1
    return moments


def render_frames(run: GraspRun, indices: list[int]) -> list[np.ndarray]:
    """RGB images of the scene at the given cycles."""
    if run.scene_qpos is None:
        raise ValueError("pictures need a run on the MuJoCo plant (plant_kind='mujoco')")
    plant = make_plant(run.setup)
    model, data = plant.model, plant.data
    frames = []
    with mujoco.Renderer(model, HEIGHT, WIDTH) as renderer:
        camera = _camera()
        for i in indices:
            # The camera follows the gripper half way up: the table and the lifted object
            # both stay in the frame.
            camera.lookat[2] = LOOK_AT_HEIGHT + 0.5 * (run.lift[i] if run.lift is not None else 0)
            data.qpos[:] = run.scene_qpos[i]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera)
            frames.append(renderer.render().copy())
    return frames


def storyboard(run: GraspRun, path: Path) -> Path:
    """One image per key moment, side by side, titled with the time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    moments = key_moments(run)
    frames = render_frames(run, list(moments.values()))
    figure, axes = plt.subplots(1, len(frames), figsize=(3.2 * len(frames), 2.8))
    for axis, (label, index), frame in zip(
        np.atleast_1d(axes), moments.items(), frames, strict=True
    ):
        axis.imshow(frame)
        axis.set_title(f"{label}, {run.time[index]:.2f} s", fontsize=9)
        axis.axis("off")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def animation(run: GraspRun, path: Path, fps: int = 12) -> Path:
    """An animated GIF of the run at `fps` frames per simulated second."""
    from PIL import Image

    step = max(1, round(1.0 / (fps * (run.time[1] - run.time[0]))))
    frames = render_frames(run, list(range(0, len(run.time), step)))
    images = [Image.fromarray(f).resize((WIDTH // 2, HEIGHT // 2)) for f in frames]
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=1000 // fps, loop=0)
    return path
