"""Measures of a simulated run from its ground truth (the true contact forces, which a bag
shows only on /simulation/object), for the regression guards of the simulation. They use the
bag analysis' smoothing, event rule and step response, so that both judge alike."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_grasp_controller.analysis import grasp_metrics
from tactile_grasp_controller.simulation.grasp import GraspRun

NOISE_THRESHOLD = grasp_metrics.NOISE_THRESHOLD


def smoothed(run: GraspRun, force: np.ndarray | None = None) -> np.ndarray:
    """The true contact forces (or `force`) over the analysis' 50 ms moving average."""
    return grasp_metrics.smoothed(run.time, run.force if force is None else force)


@dataclass
class GraspEvents:
    first_contact: float | None  # s, a load cell reads above f_theta
    second_contact: float | None  # s, both have


def events(run: GraspRun, threshold: float = NOISE_THRESHOLD) -> GraspEvents:
    seen = np.maximum.accumulate(run.measured_force > threshold, axis=0)
    first = np.flatnonzero(seen.any(axis=1))
    second = np.flatnonzero(seen.all(axis=1))
    return GraspEvents(
        float(run.time[first[0]]) if first.size else None,
        float(run.time[second[0]]) if second.size else None,
    )


def step_response(run: GraspRun, step_time: float, goal: float, until: float):
    """Overshoot (fraction) and 5 % settling time (s) of the true forces after a goal step."""
    return grasp_metrics.step_response(run.time, smoothed(run), np.full(2, goal), step_time, until)
