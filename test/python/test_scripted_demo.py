"""`make demo`'s scripted grasp, run as a user runs it: the real core on the spring plant."""

import re
import subprocess

DEMO = "build/devel/lib/tactile_grasp_controller/tactile_grasp_scripted_demo"


def run_demo(repo_root):
    return subprocess.run(
        [str(repo_root / DEMO), str(repo_root)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def table_row(output: str, label: str) -> list[str]:
    match = re.search(rf"^{re.escape(label)}\s+(\S+)\s+(\S+)$", output, re.MULTILINE)
    assert match, f"no row '{label}' in:\n{output}"
    return [match.group(1), match.group(2)]


def test_demo_grasps_gently_where_the_trajectory_alone_squeezes(repo_root):
    result = run_demo(repo_root)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    tactile_left, open_left = map(float, table_row(out, "final force left [N]"))
    tactile_right, open_right = map(float, table_row(out, "final force right [N]"))
    assert abs(tactile_left - 1.0) < 0.1
    assert abs(tactile_right - 1.0) < 0.1
    assert open_left > 5.0 and open_right > 5.0
    first_contact = float(table_row(out, "first contact [s]")[0])
    closure = float(table_row(out, "force closure [s]")[0])
    done = float(table_row(out, "goal reached (FINISH) [s]")[0])
    assert 0.0 < first_contact < closure < done


def test_demo_fails_clearly_without_its_config(tmp_path, repo_root):
    result = subprocess.run(
        [str(repo_root / DEMO), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 2
    assert "cannot read grasp parameters" in result.stderr
