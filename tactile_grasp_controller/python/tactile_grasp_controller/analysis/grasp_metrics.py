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
deviation over the last second before the goal's end (on the raw forces), all against the goal
of the segment in which force closure came and within that segment. With the simulation's
ground truth: the object's displacement, its diameter at rest and as held. After each change
of the goal within a grasp (HOLD mode, a service call): the overshoot and the settling time of
the new goal, judged until the next change (`segment_measures`: every segment's own row).
"""

from __future__ import annotations

import itertools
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
    goal_id: str  # actionlib's goal id ("" for a trajectory on the command topic)
    start: float  # s, bag time of the goal
    goal_stamp: float  # s, the goal's header stamp (NaN: none)
    duration: float  # s, from the goal to its result, the next goal or the recording's end
    status: str  # succeeded, preempted, aborted, ... (actionlib), unfinished, no result, command
    result_code: int | None  # FollowJointTrajectoryResult error_code
    result_text: str  # the status text and error_string
    ended_by: str  # result, next goal, end of bag
    controller: str
    contact: bool
    time_to_first_contact: float  # s; NaN without contact, likewise below
    travel_after_first_contact: float  # m (or rad): the first-touching sensor's joint
    peak_force: float  # N
    goal_force: float  # N, of the goal segment in which force closure came
    rise_time: float  # s
    overshoot: float  # fraction of the goal
    settling_time: float  # s after force closure
    steady_error_mean: float  # N, force - goal, the last second of that segment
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
    if values.shape[0] < 2 or values.shape[1] == 0:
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


@dataclass
class GoalSegment:
    """A stretch of a grasp with one goal: from a change of the goal (or the goal) to the
    next change (or the grasp's end)."""

    start: float  # s since the goal
    end: float
    goals: np.ndarray  # N per sensor
    last: bool = True  # no change of the goal after it

    @property
    def judged_until(self) -> float:
        """The end, less half the smoothing before a change: the moving average there
        already sees the next goal's response."""
        return self.end if self.last else max(self.start, self.end - SMOOTHING / 2)


def goal_segments(grasp: Grasp, default: float | None = None) -> list[GoalSegment]:
    """The controller's goal segments (its grasp state), else one of `default` for all."""
    if grasp.goal_force is not None and grasp.goal_force.size:
        goal = grasp.goal_force
        same = np.isclose(goal[1:], goal[:-1], rtol=0.0, atol=0.0, equal_nan=True)
        changes = np.flatnonzero(~same.all(axis=1)) + 1
        starts = [0, *changes.tolist()]
        times = [0.0] + [float(grasp.state_t[i]) for i in changes] + [grasp.end]
        segments = [
            GoalSegment(times[k], max(times[k], times[k + 1]), goal[i])
            for k, i in enumerate(starts)
            if times[k] <= grasp.end
        ]
        for segment in segments[:-1]:
            segment.last = False
        return segments
    if default is not None and grasp.sensors:
        return [GoalSegment(0.0, grasp.end, np.full(len(grasp.sensors), default))]
    return []


def segment_at(segments: list[GoalSegment], t: float | None) -> GoalSegment | None:
    """The segment in which `t` lies (the first one before it begins)."""
    if not segments:
        return None
    if t is None:
        return segments[0]
    for segment in segments:
        if segment.start <= t < segment.end:
            return segment
    return segments[-1] if t >= segments[-1].start else segments[0]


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
        closure = None if not first or None in first else max(first)
    segment = segment_at(goal_segments(grasp, goal), closure)
    reached = None
    forces = forces or GoalForces.of(grasp)
    if segment is not None and forces.t.size:
        within = (np.abs(forces.smooth - segment.goals) <= REACHED_TOLERANCE).all(axis=1)
        during = (forces.t >= (closure or 0.0)) & (forces.t <= segment.judged_until)
        reached = _first(forces.t, within & during)
    return GraspEvents(first, closure, reached, grasp.end)


def _joint_at(grasp: Grasp, joint: int, t: float) -> float:
    """The joint's position at `t`, over the samples that have it (two publishers of
    different joints on /joint_states leave NaN in each other's rows)."""
    values = grasp.joint_position[:, joint]
    known = np.isfinite(values)
    if not known.any():
        return math.nan
    return float(np.interp(t, grasp.joint_t[known], values[known]))


def travel_after_first_contact(grasp: Grasp, e: GraspEvents) -> float:
    """How far the first-touching sensor's joint moved between its contact and force closure;
    NaN when no joint is known to carry that sensor."""
    if e.first is None or e.force_closure is None or grasp.joint_t is None:
        return math.nan
    sensor = int(np.nanargmin([t if t is not None else np.inf for t in e.first_contact]))
    joint = grasp.sensor_joints[sensor] if sensor < len(grasp.sensor_joints) else None
    if joint is None or not grasp.joint_t.size:
        return math.nan
    return abs(_joint_at(grasp, joint, e.force_closure) - _joint_at(grasp, joint, e.first))


def windowed(grasp: Grasp, window: tuple[float | None, float | None] | None):
    """(the grasp up to the window's end, the grasp within the window): the events come
    from the first, the measures from the second."""
    if window is None:
        return grasp, grasp
    return grasp.window(None, window[1]), grasp.window(*window)


def _nan_if_none(x) -> float:
    return math.nan if x is None else float(x)


def measure(
    grasp: Grasp,
    threshold: float = NOISE_THRESHOLD,
    goal: float | None = None,
    window: tuple[float | None, float | None] | None = None,
) -> tuple[GraspEvents, GraspMetrics]:
    """The events and measures of one grasp; `window` (s since the goal), as `--window`: the
    events are found up to its end, the measures only on the data within it."""
    full, grasp = windowed(grasp, window)
    forces = GoalForces.of(grasp)
    e = events(full, threshold, goal)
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
        values["travel_after_first_contact"] = travel_after_first_contact(full, e)
    segments = goal_segments(grasp, goal)
    if np.isfinite(forces.smooth).any():  # samples of at least one sensor
        values["peak_force"] = float(np.nanmax(forces.smooth))
        segment = segment_at(segments, e.force_closure)
        if segment is not None and e.force_closure is not None:
            begin = max(e.force_closure, window[0] or 0.0) if window else e.force_closure
            values.update(
                _force_response(
                    forces.t,
                    forces.smooth,
                    forces.raw,
                    segment.goals,
                    begin,
                    segment.judged_until,
                )
            )
    steps = goal_steps(grasp, forces=forces)
    if steps:
        values["step_overshoot"] = max(step.overshoot for step in steps)
        values["step_settling"] = max(step.settling for step in steps)
    metrics = GraspMetrics(
        str(grasp.bag),
        grasp.index,
        grasp.goal_id,
        grasp.start,
        _nan_if_none(grasp.goal_stamp),
        grasp.end,
        grasp.status,
        grasp.result,
        grasp.result_text,
        grasp.ended_by,
        grasp.controller,
        contact,
        **values,
    )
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
    if tt.size < 2 or not np.isfinite(ff).any():
        return math.nan, math.nan
    with np.errstate(divide="ignore", invalid="ignore"):  # a goal of 0 N: a release
        beyond = ff / goals - 1.0 if rising else 1.0 - ff / goals
    beyond = beyond[np.isfinite(beyond)]
    overshoot = max(0.0, float(beyond.max())) if beyond.size else math.nan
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
    segments = goal_segments(grasp)
    forces = forces or GoalForces.of(grasp)
    last = grasp.end if until is None else min(until, grasp.end)
    steps = []
    for before, segment in itertools.pairwise(segments):
        if segment.start > last:
            break
        rising = bool((segment.goals >= before.goals).all())
        overshoot, settling = step_response(
            forces.t,
            forces.smooth,
            segment.goals,
            segment.start,
            min(segment.judged_until, last),
            rising,
        )
        steps.append(GoalStep(segment.start, float(np.mean(segment.goals)), overshoot, settling))
    return steps


@dataclass
class SegmentMeasures:
    """One row of segments.csv: a goal segment's response."""

    bag: str
    grasp: int
    goal_id: str
    segment: int
    start: float  # s since the goal
    end: float
    goal_force: float  # N, mean over the sensors
    overshoot: float  # fraction of the goal: after force closure in the first segment
    settling_time: float  # s after the segment's start (the first: after force closure)
    steady_error_mean: float  # N, the segment's last second
    steady_error_std: float  # N

    def row(self) -> dict:
        return asdict(self)


def segment_measures(
    grasp: Grasp, e: GraspEvents, goal: float | None = None, forces: GoalForces | None = None
) -> list[SegmentMeasures]:
    """Each goal segment's overshoot, settling and steady error (the first one from force
    closure on; none before force closure)."""
    if e.force_closure is None:
        return []
    forces = forces or GoalForces.of(grasp)
    rows = []
    segments = goal_segments(grasp, goal)
    for k, segment in enumerate(segments):
        if segment.end <= e.force_closure:
            continue
        begin = max(segment.start, e.force_closure)
        rising = k == 0 or bool((segment.goals >= segments[k - 1].goals).all())
        until = segment.judged_until
        overshoot, settling = step_response(
            forces.t, forces.smooth, segment.goals, begin, until, rising
        )
        steady = (forces.t >= max(begin, until - STEADY_WINDOW)) & (forces.t <= until)
        error = (forces.raw[steady] - segment.goals).ravel()
        rows.append(
            SegmentMeasures(
                str(grasp.bag),
                grasp.index,
                grasp.goal_id,
                k,
                segment.start,
                segment.end,
                float(np.mean(segment.goals)),
                overshoot,
                settling,
                float(error.mean()) if error.size else math.nan,
                float(error.std(ddof=1)) if error.size > 1 else math.nan,
            )
        )
    return rows


def _slowest(times: list[float | None]) -> float:
    return math.nan if not times or None in times else max(times)


def _force_response(t, force, raw, goals, closure, end):
    """On the smoothed `force`: rise, overshoot, settling; on the `raw` one: the steady
    error, whose spread is the noise the grasp really holds with."""
    after = (t >= closure) & (t <= end)
    tt, ff, rr = t[after], force[after], raw[after]
    if tt.size < 2 or not np.isfinite(ff).any():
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
