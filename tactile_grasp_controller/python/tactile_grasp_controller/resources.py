"""Where the package's configuration and robot description live."""

from __future__ import annotations

import os
from pathlib import Path


def project_root() -> Path:
    """The repository root, or the package's share folder when installed by catkin
    (PREFIX/lib/python3/dist-packages/tactile_grasp_controller beside
    PREFIX/share/tactile_grasp_controller); override with TACTILE_GRASP_ROOT."""
    override = os.environ.get("TACTILE_GRASP_ROOT")
    if override:
        return Path(override)
    here = Path(__file__).resolve()
    checkout = here.parents[3]
    installed = here.parents[4] / "share" / "tactile_grasp_controller"
    if not (checkout / "package.xml").is_file() and (installed / "package.xml").is_file():
        return installed
    return checkout


def gripper_config() -> Path:
    return project_root() / "config" / "tiago_gripper.yaml"


def gripper_urdf() -> Path:
    return project_root() / "urdf" / "tiago_tactile_gripper.urdf"


def message_dir() -> Path:
    return project_root() / "msg"


def simulation_calibration() -> Path:
    return project_root() / "config" / "simulation_calibration.yaml"
