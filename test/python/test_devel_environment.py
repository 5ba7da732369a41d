"""The processes catkin starts for the rostests see the project's venv, whatever PATH the caller
had: catkin runs every test through build/catkin_generated/env_cached.sh, and its relays of Python
nodes run /usr/bin/python3 (tools/50.tactile_grasp_venv.sh.develspace.in)."""

import os
import subprocess

import pytest

PROBE = """
import shutil
import LabJackPython  # the venv's, for labjack_publisher.py _device:=u6
import tactile_labjack_driver.publisher_node  # catkin's relay package
import tactile_grasp_controller.msg  # generated in the devel space
print(shutil.which("python3"))
"""


def test_catkins_test_environment_sees_the_venv_without_it_on_path(repo_root):
    env_cached = repo_root / "build" / "catkin_generated" / "env_cached.sh"
    venv = repo_root / ".venv"
    if not env_cached.exists() or not venv.is_dir():
        pytest.skip("no build/ or .venv (run through tools/setup.sh)")
    # The environment a rostest node would have had if .venv/bin was not on PATH.
    environment = {"HOME": os.environ.get("HOME", "/tmp"), "PATH": "/usr/bin:/bin"}
    for interpreter in ("/usr/bin/python3", "python3"):
        result = subprocess.run(
            [str(env_cached), interpreter, "-c", PROBE],
            env=environment,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        assert result.returncode == 0, result.stderr
        assert result.stdout.strip().splitlines()[-1] == str(venv / "bin" / "python3")
