"""Simulated grasps: the real controller core on the simulated TIAGo gripper, and the paper's
experiments on top of them."""

import os

# MuJoCo picks its GL backend when it is first imported: off-screen (EGL) for the pictures,
# never a window. Set before any of this package's modules imports mujoco; a program that
# imported mujoco itself keeps its own choice.
os.environ.setdefault("MUJOCO_GL", "egl")
