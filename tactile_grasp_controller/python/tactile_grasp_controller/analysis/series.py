"""One grasp's time series as CSV files, for a notebook or a spreadsheet: the forces, the
controller's goals and contact flags, and the controlled joints' actual and commanded
positions, each with its own time column (the streams have their own rates)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from tactile_grasp_controller.analysis.recording import Grasp


def _write(path: Path, t: np.ndarray, columns: dict[str, np.ndarray]) -> Path:
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["t [s since the goal]", *columns])
        values = [np.asarray(v, dtype=float) for v in columns.values()]
        for i in range(t.size):
            writer.writerow([f"{t[i]:.9g}", *(f"{v[i]:.9g}" for v in values)])
    return path


def export(grasp: Grasp, folder: Path, stem: str) -> list[Path]:
    """<stem>_forces.csv, _state.csv (with a grasp state), _joints.csv and _commanded.csv
    (where recorded), in `folder`; the paths written."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    if grasp.tactile_t is not None and grasp.tactile_t.size:
        written.append(
            _write(
                folder / f"{stem}_forces.csv",
                grasp.tactile_t,
                {f"{s} [N]": grasp.tactile[:, k] for k, s in enumerate(grasp.sensors)},
            )
        )
    if grasp.state_t is not None and grasp.state_t.size:
        columns = {f"{s} goal [N]": grasp.goal_force[:, k] for k, s in enumerate(grasp.sensors)}
        columns |= {f"{s} contact": grasp.contact[:, k] for k, s in enumerate(grasp.sensors)}
        columns["force closure"] = grasp.force_closure
        columns["outcome"] = grasp.outcome
        written.append(_write(folder / f"{stem}_state.csv", grasp.state_t, columns))
    for name, t, values in (
        ("joints", grasp.joint_t, grasp.joint_position),
        ("commanded", grasp.desired_t, grasp.desired),
    ):
        if t is not None and t.size:
            written.append(
                _write(
                    folder / f"{stem}_{name}.csv",
                    t,
                    {f"{j} [m or rad]": values[:, k] for k, j in enumerate(grasp.joints)},
                )
            )
    return written
