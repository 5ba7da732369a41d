"""Events and measures of one grasp, from what a bag records.

Events (s since the goal): first contact per sensor (the controller's own contact flags when
its grasp state was recorded, otherwise the first force above f_theta; a sensor already in
contact when the goal came counts only once it has let go), force closure (the controller's
flag, otherwise every sensor in contact), target reached (every smoothed force
within the tolerance of its goal), goal end.

Measures: time from the goal to the first contact; the travel of the first-touching finger's
joint between its contact and force closure (what pushes an object when nothing measures it);
on the forces smoothed over 50 ms: peak, rise time (10 % to 90 % of the goal after closure),
overshoot, 5 % settling time after closure, and the steady-state error's mean and standard
deviation over the last second before the goal's end (on the raw forces). With the
simulation's ground truth: the object's displacement, its diameter at rest and as held. After
each change of the goal within a grasp (HOLD mode, a service call): the overshoot and the
settling time of the new goal.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from tactile_grasp_controller.analysis.recording import Grasp

NOISE_THRESHOLD = 0.21  # N, f_theta of the paper
SMOOTHING = 0.05  # s
SETTLE_BAND = 0.05  # fraction of the goal
REACHED_TOLERANCE = 0.1  # N, as the controller's goal_tolerance
STEADY_WINDOW = 1.0  # s before the goal's end


@dataclass
class GraspEvents:
    first_contact: list[float | None]  # s per sensor
    force_closure: float | None
    target_reached: float | None
    end: float

    @property
    def first(self) -> float | None:
        times = [t for t in self.first_contact if t is not None]
        return min(times) if times else None


@dataclass
class GraspMetrics:
    bag: str
    grasp: int
    controller: str
    contact: bool
    time_to_first_contact: float  # s; NaN without contact, likewise below
    travel_after_first_contact: float  # m
    peak_force: float  # N
    goal_force: float  # N
    rise_time: float  # s
    overshoot: float  # fraction of the goal
    settling_time: float  # s after force closure
    steady_error_mean: float  # N, force - goal
    steady_error_std: float  # N
    step_overshoot: float  # fraction, the largest after a goal change within the grasp
    step_settling: float  # s, the longest after a goal change
    object_displacement: float  # m, simulation only
    rest_diameter: float  # m, simulation only
    held_diameter: float  # m, simulation only: the gap between the fingertips at the end

    def row(self) -> dict:
        return asdict(self)


def smoothed(t: np.ndarray, values: np.ndarray, window: float = SMOOTHING) -> np.ndarray:
    """Moving average over `window` seconds, for samples at their median spacing."""
    if values.shape[0] < 2:
        return values.copy()
    dt = float(np.median(np.diff(t))) or window
    n = max(1, round(window / dt))
    kernel = np.ones(n) / n
    padded = np.pad(values, ((n // 2, n - 1 - n // 2), (0, 0)), mode="edge")
    return np.stack(
        [np.convolve(padded[:, c], kernel, mode="valid") for c in range(values.shape[1])], axis=1
    )


def _first(t: np.ndarray, mask: np.ndarray) -> float | None:
    hits = np.flatnonzero(mask)
    return float(t[hits[0]]) if hits.size else None


def _onset(t: np.ndarray, mask: np.ndarray) -> float | None:
    """The first rise of `mask`: a sensor already in contact when the goal came (a release,
    or a new goal while holding) has no new contact until it has let go."""
    if not mask.size:
        return None
    rises = np.flatnonzero(mask[1:] & ~mask[:-1]) + 1
    return float(t[rises[0]]) if rises.size else None


def goal_forces(grasp: Grasp, default: float | None) -> np.ndarray | None:
    """The goal per sensor: the controller's (at the end), else `default` for all."""
    if grasp.goal_force is not None and grasp.goal_force.size:
        return grasp.goal_force[-1]
    if default is not None:
        return np.full(len(grasp.sensors), default)
    return None


@dataclass
class GoalForces:
    """The forces of a grasp up to its end (what follows, the release, must not leak into
    the smoothing): times, raw and smoothed, computed once per grasp."""

    t: np.ndarray
    raw: np.ndarray
    smooth: np.ndarray

    @classmethod
    def of(cls, grasp: Grasp) -> GoalForces:
        during = grasp.tactile_t <= grasp.end
        t, raw = grasp.tactile_t[during], grasp.tactile[during]
        return cls(t, raw, smoothed(t, raw))


def events(
    grasp: Grasp,
    threshold: float = NOISE_THRESHOLD,
    goal: float | None = None,
    forces: GoalForces | None = None,
):
    n = len(grasp.sensors)
    if grasp.contact is not None:
        first = [_onset(grasp.state_t, grasp.contact[:, s]) for s in range(n)]
        closure = _onset(grasp.state_t, grasp.force_closure)
    else:
        above = grasp.tactile > threshold
        first = [_onset(grasp.tactile_t, above[:, s]) for s in range(n)]
        closure = None if None in first else max(first)
    goals = goal_forces(grasp, goal)
    reached = None
    forces = forces or GoalForces.of(grasp)
    if goals is not None and forces.t.size:
        within = (np.abs(forces.smooth - goals) <= REACHED_TOLERANCE).all(axis=1)
        reached = _first(forces.t, within & (forces.t >= (closure or 0.0)))
    return GraspEvents(first, closure, reached, grasp.end)


def _interp_joint(grasp: Grasp, joint: int, t: float) -> float:
    return float(np.interp(t, grasp.joint_t, grasp.joint_position[:, joint]))


def measure(
    grasp: Grasp, threshold: float = NOISE_THRESHOLD, goal: float | None = None
) -> tuple[GraspEvents, GraspMetrics]:
    forces = GoalForces.of(grasp)
    e = events(grasp, threshold, goal, forces)
    nan = math.nan
    values = dict(
        time_to_first_contact=nan,
        travel_after_first_contact=nan,
        peak_force=nan,
        goal_force=nan,
        rise_time=nan,
        overshoot=nan,
        settling_time=nan,
        steady_error_mean=nan,
        steady_error_std=nan,
        step_overshoot=nan,
        step_settling=nan,
        object_displacement=nan,
        rest_diameter=nan,
        held_diameter=nan,
    )
    if grasp.object_t is not None and grasp.object_position.size:
        values["object_displacement"] = float(
            abs(grasp.object_position[-1] - grasp.object_position[0])
        )
        values["held_diameter"] = float(grasp.object_gap[-1])
        values["rest_diameter"] = float(grasp.rest_diameter[-1])
    contact = e.first is not None
    if contact:
        values["time_to_first_contact"] = e.first
        finger = int(np.nanargmin([t if t is not None else np.inf for t in e.first_contact]))
        # The first sensor's finger: sensor k on joint k when a gripper has one per finger.
        if e.force_closure is not None and grasp.joint_t.size and finger < len(grasp.joints):
            values["travel_after_first_contact"] = abs(
                _interp_joint(grasp, finger, e.force_closure)
                - _interp_joint(grasp, finger, e.first)
            )
    if forces.t.size:
        values["peak_force"] = float(forces.smooth.max())
        goals = goal_forces(grasp, goal)
        if goals is not None and e.force_closure is not None:
            values.update(
                _force_response(forces.t, forces.smooth, forces.raw, goals, e.force_closure, e.end)
            )
    steps = goal_steps(grasp, forces=forces)
    if steps:
        values["step_overshoot"] = max(step.overshoot for step in steps)
        values["step_settling"] = max(step.settling for step in steps)
    metrics = GraspMetrics(str(grasp.bag), grasp.index, grasp.controller, contact, **values)
    return e, metrics


def step_response(
    t: np.ndarray,
    force: np.ndarray,
    goals: np.ndarray,
    start: float,
    until: float,
    rising: bool = True,
) -> tuple[float, float]:
    """Overshoot (fraction of the goal beyond it, in the step's direction, >= 0) and the 5 %
    settling time after `start` (NaN: still outside at `until`) of forces (samples x sensors)
    after a step to `goals`, within [start, until]."""
    window = (t >= start) & (t <= until)
    tt, ff = t[window], force[window]
    if tt.size < 2:
        return math.nan, math.nan
    beyond = ff / goals - 1.0 if rising else 1.0 - ff / goals
    overshoot = max(0.0, float(beyond.max()))
    outside = np.flatnonzero((np.abs(ff - goals) > SETTLE_BAND * goals).any(axis=1))
    if outside.size and outside[-1] == tt.size - 1:
        return overshoot, math.nan  # never settled
    return overshoot, float(tt[outside[-1]] - start) if outside.size else 0.0


@dataclass
class GoalStep:
    time: float  # s since the goal: the controller's goal changed (a service call)
    goal: float  # N, the new goal (mean over sensors)
    overshoot: float  # fraction of the new goal
    settling: float  # s after the step


def goal_steps(
    grasp: Grasp, until: float | None = None, forces: GoalForces | None = None
) -> list[GoalStep]:
    """The responses to goal changes within a grasp (the paper's experiment 3), on the
    smoothed measured forces, each judged until the next change, `until` or the end."""
    if grasp.goal_force is None or grasp.state_t.size < 2 or not grasp.tactile.size:
        return []
    changes = np.flatnonzero((np.diff(grasp.goal_force, axis=0) != 0).any(axis=1)) + 1
    times = [float(grasp.state_t[i]) for i in changes]
    forces = forces or GoalForces.of(grasp)
    last = grasp.end if until is None else min(until, grasp.end)
    steps = []
    for k, i in enumerate(changes):
        stop = min(times[k + 1], last) if k + 1 < len(times) else last
        goals = grasp.goal_force[i]
        rising = bool((goals >= grasp.goal_force[i - 1]).all())
        overshoot, settling = step_response(forces.t, forces.smooth, goals, times[k], stop, rising)
        steps.append(GoalStep(times[k], float(np.mean(goals)), overshoot, settling))
    return steps


def _slowest(times: list[float | None]) -> float:
    return math.nan if None in times else max(times)


def _force_response(t, force, raw, goals, closure, end):
    """On the smoothed `force`: rise, overshoot, settling; on the `raw` one: the steady
    error, whose spread is the noise the grasp really holds with."""
    after = (t >= closure) & (t <= end)
    tt, ff, rr = t[after], force[after], raw[after]
    if tt.size < 2:
        return {}
    goal = float(np.mean(goals))
    # The slowest sensor decides: every sensor has to get there.
    low = _slowest([_first(tt, ff[:, s] >= 0.1 * goals[s]) for s in range(len(goals))])
    high = _slowest([_first(tt, ff[:, s] >= 0.9 * goals[s]) for s in range(len(goals))])
    overshoot, settling = step_response(tt, ff, goals, closure, end)
    steady = tt >= end - STEADY_WINDOW
    error = (rr[steady] - goals).ravel()
    return dict(
        goal_force=goal,
        rise_time=float(high - low) if not math.isnan(high) else math.nan,
        overshoot=overshoot,
        settling_time=settling,
        steady_error_mean=float(error.mean()) if error.size else math.nan,
        steady_error_std=float(error.std(ddof=1)) if error.size > 1 else math.nan,
    )
