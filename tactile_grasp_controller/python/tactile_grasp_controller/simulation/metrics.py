"""Measures of simulated grasps, as the paper reports them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_grasp_controller.simulation.grasp import CONTROL_DT, GraspRun

NOISE_THRESHOLD = 0.21  # N, f_theta of the paper, for event detection in both controllers
SMOOTHING = 0.05  # s, moving average before overshoot and settling are judged
SETTLE_BAND = 0.05  # fraction of the goal


def smoothed(force: np.ndarray, window: float = SMOOTHING) -> np.ndarray:
    """Moving average per column; the load-cell noise moves the fingers by a few tenths of a
    newton, which is not the controller's overshoot."""
    n = max(1, round(window / CONTROL_DT))
    kernel = np.ones(n) / n
    padded = np.pad(force, ((n // 2, n - 1 - n // 2), (0, 0)), mode="edge")
    return np.stack(
        [np.convolve(padded[:, c], kernel, mode="valid") for c in range(force.shape[1])], axis=1
    )


@dataclass
class GraspEvents:
    first_contact: float | None  # s, a sensor reads above f_theta
    second_contact: float | None  # s, both have
    end: float  # s, FINISH success, or the trajectory's end for the baseline


def events(run: GraspRun, threshold: float = NOISE_THRESHOLD) -> GraspEvents:
    above = run.measured_force > threshold
    seen = np.maximum.accumulate(above, axis=0)
    first = np.flatnonzero(seen.any(axis=1))
    second = np.flatnonzero(seen.all(axis=1))
    done = np.flatnonzero(run.outcome == 1)
    end = run.time[done[0]] if done.size else min(run.setup.close_time, run.time[-1])
    return GraspEvents(
        first_contact=float(run.time[first[0]]) if first.size else None,
        second_contact=float(run.time[second[0]]) if second.size else None,
        end=float(end),
    )


def step_response(run: GraspRun, step_time: float, goal: float, until: float | None = None):
    """Overshoot (fraction of the goal, >= 0) and 5 % settling time after a goal step, on the
    smoothed true forces of both fingers."""
    force = smoothed(run.force)
    window = (run.time >= step_time) & (run.time < (until if until is not None else np.inf))
    f = force[window]
    t = run.time[window]
    overshoot = max(0.0, float(f.max()) / goal - 1.0)
    outside = np.flatnonzero(np.abs(f - goal).max(axis=1) > SETTLE_BAND * goal)
    settle = float(t[outside[-1]] - step_time) if outside.size else 0.0
    return overshoot, settle


def mean_std(values) -> tuple[float, float]:
    values = np.asarray(list(values), dtype=float)
    return float(values.mean()), float(values.std(ddof=1)) if values.size > 1 else 0.0
