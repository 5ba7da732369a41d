"""Where the package's configuration and robot description live."""

from __future__ import annotations

import os
from pathlib import Path


def project_root() -> Path:
    """The repository root (override with TACTILE_GRASP_ROOT)."""
    override = os.environ.get("TACTILE_GRASP_ROOT")
    if override:
        return Path(override)
    return Path(__file__).resolve().parents[3]


def gripper_config() -> Path:
    return project_root() / "config" / "tiago_gripper.yaml"


def gripper_urdf() -> Path:
    return project_root() / "urdf" / "tiago_tactile_gripper.urdf"


def message_dir() -> Path:
    return project_root() / "msg"
