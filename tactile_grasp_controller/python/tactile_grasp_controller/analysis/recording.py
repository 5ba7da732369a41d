"""A ROS 1 bag (or the parts of a split recording) into the grasps it contains.

A grasp begins with a goal (an action goal, or a trajectory on the command topic) and ends at
its own result, matched by goal id, or at the next goal (a preemption, whose result comes just
after), or at the end of the recording. Joints and sensors are matched by name, never by
position: the controlled joints are the grasp state's, else the ones given (`JointMap`, from
`--joints` or the controller's YAML), else the goal trajectory's. The streams come as numpy
columns (`column_batches`); only one grasp is held at a time, so memory is bounded by the
longest grasp, not by the recording.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from tactile_grasp_controller.analysis import column_batches, inputs
from tactile_grasp_controller.analysis.column_batches import KINDS, BagError, Names
from tactile_grasp_controller.analysis.joint_map import NO_JOINT_MAP, JointMap

__all__ = ["BagError", "Grasp", "JointMap", "Part", "TopicNames", "goal_times", "read_grasps"]

# actionlib_msgs/GoalStatus
STATUS_NAMES = {
    0: "pending",
    1: "active",
    2: "preempted",
    3: "succeeded",
    4: "aborted",
    5: "rejected",
    6: "preempting",
    7: "recalling",
    8: "recalled",
    9: "lost",
}
RESULT_WAIT = 2.0  # s after a preemption that its result may still arrive
TAIL = 1.0  # s of data kept after a result (the figures show the release begin)
# s: the tactile stamps are used when bag time minus stamp lies within this (transport and
# acquisition delay: the controller's max_sensor_latency is 0.2 s); otherwise their clock is
# not the recorder's, and bag time is used.
CLOCK_AGREEMENT = (-0.05, 0.25)
NEVER_ACTIVE = {5, 8}  # REJECTED, RECALLED: the goal preempted nothing


@dataclass(frozen=True)
class TopicNames:
    """Where the robot's launch files (and the simulation's bags) put each stream."""

    grasp_state: str = "/gripper_controller/grasp_state"
    joint_states: str = "/joint_states"
    tactile: str = "/tactile_forces"
    controller_state: str = "/gripper_controller/state"
    command: str = "/gripper_controller/command"
    action: str = "/gripper_controller/follow_joint_trajectory"
    object: str = "/simulation/object"

    @property
    def goal(self) -> str:
        return self.action + "/goal"

    @property
    def result(self) -> str:
        return self.action + "/result"

    def columns(self) -> dict[str, str]:
        return {kind: getattr(self, kind) for kind in KINDS}

    def others(self) -> list[str]:
        return [self.goal, self.result, self.command, self.object]


DEFAULT_TOPICS = TopicNames()


@dataclass
class Grasp:
    """One goal's worth of data; times in s since the goal, arrays as (samples, channels),
    channels in the order of `sensors` or `joints` (NaN where a message lacked one)."""

    bag: Path
    index: int
    start: float  # s, bag time of the goal
    end: float  # s since start: the result, the next goal, or the end of the recording
    trajectory_end: float | None  # s since start: the goal trajectory's last point
    result: int | None  # FollowJointTrajectoryResult error_code, when recorded
    goal_id: str = ""
    goal_stamp: float | None = None  # s, the goal's header stamp (its sender's clock)
    status: str = "unfinished"  # actionlib's status name, or unfinished / no result / command
    result_text: str = ""  # the status text and the result's error_string
    ended_by: str = "end of bag"  # result, next goal, end of bag
    sensors: list[str] = field(default_factory=list)
    joints: list[str] = field(default_factory=list)  # the controlled joints
    sensor_joints: list[int | None] = field(default_factory=list)  # per sensor: index in joints
    tactile_t: np.ndarray = None
    tactile: np.ndarray = None  # N, measured
    joint_t: np.ndarray = None
    joint_position: np.ndarray = None  # m or rad
    desired_t: np.ndarray = None
    desired: np.ndarray = None  # commanded by the controller (JTC state topic)
    state_t: np.ndarray = None  # the tactile controller's grasp state, if it ran
    contact: np.ndarray = None
    goal_force: np.ndarray = None
    force_closure: np.ndarray = None
    outcome: np.ndarray = None
    object_t: np.ndarray = None  # the simulation's ground truth, if present
    object_position: np.ndarray = None
    rest_diameter: np.ndarray = None
    object_gap: np.ndarray = None  # m, between the fingertips
    parts: list[Path] = field(default_factory=list)  # the bags of a split recording
    unclaimed_before: float = 0.0  # s of streams recorded before the recording's first goal
    tactile_clock_offset: float = 0.0  # s, median of bag time minus the tactile stamps

    @property
    def tactile_at_bag_time(self) -> bool:
        """The tactile stamps were on another clock: forces placed at bag time."""
        low, high = CLOCK_AGREEMENT
        return not low <= self.tactile_clock_offset <= high

    @property
    def controller(self) -> str:
        return "tactile" if self.state_t is not None and self.state_t.size else "jtc"

    def window(self, begin: float | None, until: float | None) -> Grasp:
        """This grasp with only the data in [begin, until] s since the goal, ending at `until`
        at the latest: what `--window` measures."""
        lo = -np.inf if begin is None else begin
        hi = np.inf if until is None else until
        cut = replace(self, end=min(self.end, hi))
        for times, names in (
            ("tactile_t", ("tactile",)),
            ("joint_t", ("joint_position",)),
            ("desired_t", ("desired",)),
            ("state_t", ("contact", "goal_force", "force_closure", "outcome")),
            ("object_t", ("object_position", "rest_diameter", "object_gap")),
        ):
            t = getattr(self, times)
            if t is None:
                continue
            keep = (t >= lo) & (t <= hi)
            setattr(cut, times, t[keep])
            for name in names:
                setattr(cut, name, getattr(self, name)[keep])
        return cut


COMPACTED = {"joint_states": "position", "controller_state": "desired"}  # what is used
# The grasp state first: its joint names say which joints the joint streams keep.
FILL_ORDER = ("grasp_state", "tactile", "joint_states", "controller_state")


def _by_name(columns, key: str, name_lists, order: Sequence[str]) -> np.ndarray:
    """The `key` matrix of some columns with its channels in `order`, NaN where missing."""
    values = columns[key]
    n = values.shape[0]
    fill = False if values.dtype == bool else np.nan
    out = np.full((n, len(order)), fill, dtype=values.dtype if values.dtype == bool else float)
    for u in np.unique(columns["names"]):
        names = name_lists[u]
        rows = np.flatnonzero(columns["names"] == u)
        for j, name in enumerate(order):
            if name in names:
                k = names.index(name)
                if k < values.shape[1]:
                    out[rows, j] = values[rows, k]
    return out


class _Builder:
    def __init__(self, bag: Path, index: int, start_ns: int, goal, on_command: bool):
        self.bag, self.index, self.start_ns = bag, index, start_ns
        trajectory = goal if on_command else goal.goal.trajectory
        points = trajectory.points if trajectory is not None else []
        self.trajectory_end = _seconds(points[-1].time_from_start) if points else None
        self.goal_joints = list(trajectory.joint_names) if trajectory is not None else []
        self.goal_id = "" if on_command else str(goal.goal_id.id)
        self.goal_stamp = None if on_command else _seconds(goal.header.stamp) or None
        self.on_command = on_command
        self.result = None
        self.status = "command" if on_command else "unfinished"
        self.result_text = ""
        self.end_ns: int | None = None  # of the data: result or next goal
        self.ended_by = "end of bag"
        self.slices = {kind: [] for kind in KINDS}
        self.objects: list[tuple[int, object]] = []
        self.unclaimed_before = 0.0
        self.rejected: list[_Builder] = []  # goals rejected while this grasp went on
        self.joint_order = list(self.goal_joints)  # and the grasp state's: what is kept

    @property
    def collecting_until(self) -> float:
        if self.end_ns is None:
            return np.inf
        return self.end_ns + (TAIL * 1e9 if self.ended_by == "result" else 0)

    def take_result(self, msg, t: int, current: bool) -> None:
        self.result = int(msg.result.error_code)
        self.status = STATUS_NAMES.get(int(msg.status.status), f"status {msg.status.status}")
        texts = [str(msg.status.text), str(msg.result.error_string)]
        self.result_text = "; ".join(text for text in texts if text)
        if current:
            self.end_ns, self.ended_by = t, "result"

    def add(self, kind: str, columns: dict, lo: int, hi: int, names: Names, joints) -> None:
        """Rows lo:hi of a batch's columns. Joint streams are kept for `joints` only (a
        TIAGo's /joint_states has 14 joints; the grasp needs the controlled ones)."""
        if hi <= lo:
            return
        limit = self.collecting_until
        if np.isfinite(limit):
            hi = lo + int(np.searchsorted(columns["t"][lo:hi], limit, side="right"))
        if hi <= lo:
            return
        rows = {c: a[lo:hi] for c, a in columns.items()}
        if kind == "grasp_state":
            for u in np.unique(rows["joint_names"]):
                self.joint_order += [j for j in names.lists[u] if j not in self.joint_order]
        elif kind in COMPACTED:
            key = COMPACTED[kind]
            order = list(dict.fromkeys([*joints, *self.joint_order]))
            rows = {
                "t": rows["t"],
                "names": np.full(hi - lo, names.index(order), dtype=np.int32),
                key: _by_name(rows, key, names.lists, order),
            }
        self.slices[kind].append(rows)

    def grasp(self, last_ns: int, names: Names, joint_map: JointMap, parts) -> Grasp:
        end_ns = self.end_ns if self.end_ns is not None else last_ns
        columns = {
            kind: column_batches.merge_columns(self.slices[kind])
            if self.slices[kind]
            else column_batches.empty_columns()[kind]
            for kind in KINDS
        }
        lists = names.lists
        state, tactile = columns["grasp_state"], columns["tactile"]
        # Names: the controller's own (its grasp state), else what was given, else the goal's.
        if state["t"].size:
            sensors = list(lists[state["names"][0]])
            joints = list(lists[state["joint_names"][0]]) or list(joint_map.joints)
        else:
            sensors = list(lists[tactile["names"][0]]) if tactile["t"].size else []
            joints = list(joint_map.joints)
        joints = joints or self.goal_joints
        status = self.status
        if status == "unfinished" and self.ended_by == "next goal":
            status = "no result"
        g = Grasp(
            self.bag,
            self.index,
            self.start_ns * 1e-9,
            (end_ns - self.start_ns) * 1e-9,
            self.trajectory_end,
            self.result,
            goal_id=self.goal_id,
            goal_stamp=self.goal_stamp,
            status=status,
            result_text=self.result_text,
            ended_by=self.ended_by,
            sensors=sensors,
            joints=joints,
            parts=list(parts),
            unclaimed_before=self.unclaimed_before,
        )
        g.sensor_joints = [
            joints.index(j) if (j := joint_map.joint_of(s, joints)) in joints else None
            for s in sensors
        ]

        def relative(t):
            return (t - self.start_ns) * 1e-9

        if tactile["t"].size:
            stamps = np.where(tactile["stamp"] > 0, tactile["stamp"], tactile["t"])
            # The forces at their acquisition stamps, unless those are on another clock than
            # the recording (every other stream is at bag time).
            g.tactile_clock_offset = float(np.median(tactile["t"] - stamps)) * 1e-9
            if g.tactile_at_bag_time:
                stamps = tactile["t"]
            g.tactile_t = relative(stamps)
            g.tactile = _by_name(tactile, "force", lists, sensors)
        else:  # forces from the grasp state when only that was recorded
            g.tactile_t = relative(state["t"])
            g.tactile = _by_name(state, "force", lists, sensors)
        js = columns["joint_states"]
        g.joint_t, g.joint_position = relative(js["t"]), _by_name(js, "position", lists, joints)
        cs = columns["controller_state"]
        g.desired_t, g.desired = relative(cs["t"]), _by_name(cs, "desired", lists, joints)
        if state["t"].size:
            g.state_t = relative(state["t"])
            g.contact = _by_name(state, "contact", lists, sensors)
            g.goal_force = _by_name(state, "goal", lists, sensors)
            g.force_closure = state["force_closure"].astype(bool)
            g.outcome = state["outcome"].astype(int)
        if self.objects:
            g.object_t = relative(np.asarray([t for t, _ in self.objects], dtype=np.int64))
            g.object_position = np.asarray([m.position for _, m in self.objects], dtype=float)
            g.rest_diameter = np.asarray([m.rest_diameter for _, m in self.objects], dtype=float)
            # `gap` is newer than the first simulated bags: NaN where it is missing.
            g.object_gap = np.asarray(
                [getattr(m, "gap", np.nan) for _, m in self.objects], dtype=float
            )
        return g


def _seconds(stamp) -> float:
    """A time or duration of rosbags (sec, nanosec) or of genpy (secs, nsecs)."""
    if hasattr(stamp, "nanosec"):
        return stamp.sec + stamp.nanosec * 1e-9
    return stamp.secs + stamp.nsecs * 1e-9


@dataclass(frozen=True)
class Part:
    """The grasps of a bag from the goal at `start` (ns, bag time) to the one at `stop`
    (exclusive; None: the end), numbered from `first_index`."""

    start: int | None = None
    stop: int | None = None
    first_index: int = 0


WHOLE = Part()


def read_grasps(
    path: str | Path | Sequence[str | Path],
    topics: TopicNames = DEFAULT_TOPICS,
    part: Part = WHOLE,
    joints: JointMap = NO_JOINT_MAP,
    compiled: bool | None = None,
) -> Iterator[Grasp]:
    """The grasps of one bag, or of the parts of one split recording given in order (a grasp
    across a split is one grasp), or of one part of a bag. Raises BagError, one line, for a
    bag that cannot be read or lacks what every analysis needs (a goal and forces).

    compiled: None uses the compiled reader where it was built; True or False forces one."""
    paths = [Path(p) for p in ([path] if isinstance(path, (str, Path)) else path)]
    yield from _Segmenter(paths, topics, part, joints).run(compiled)


class _Segmenter:
    def __init__(self, paths, topics: TopicNames, part: Part, joints: JointMap):
        self.paths, self.topics, self.part, self.joint_map = paths, topics, part, joints
        self.names = Names()
        self.current: _Builder | None = None
        self.waiting: deque[_Builder] = deque()  # ended by a next goal, their result to come
        self.index = part.first_index
        self.first_data_ns: int | None = None  # of the streams, before any goal
        self.closed = False  # a part's end reached: only results are still taken
        self.last_ns = 0

    def run(self, compiled) -> Iterator[Grasp]:
        topics = self.topics
        seen_forces = False
        # A part is read RESULT_WAIT past its end: the result of its last goal, preempted by
        # the next part's first, comes just after.
        stop = self.part.stop
        if stop is not None:
            stop += round(RESULT_WAIT * 1e9)
        for batch in column_batches.batches(
            self.paths,
            topics.columns(),
            topics.others(),
            self.names,
            self.part.start,
            stop,
            compiled=compiled,
        ):
            seen_forces = seen_forces or any(
                batch.columns[k]["t"].size for k in ("tactile", "grasp_state")
            )
            yield from self._batch(batch)
        if self.index == self.part.first_index:
            where = " nor ".join((topics.goal, topics.command))
            hint = ""
            if len(self.paths) == 1 and inputs.is_split_part(self.paths[0]):
                hint = "; a later part of a split recording? give all its parts together"
            raise BagError(f"{self._name()}: no goal recorded (neither {where}){hint}")
        if not seen_forces:
            raise BagError(
                f"{self._name()}: no forces recorded (neither {topics.tactile} "
                f"nor {topics.grasp_state})"
            )
        end = self.part.stop if self.part.stop is not None else self.last_ns
        while self.waiting:
            yield from self._finished(self.waiting.popleft())
        if self.current is not None:
            yield from self._finished(self.current, end)

    def _name(self) -> str:
        return " + ".join(str(p) for p in self.paths)

    def _finished(self, builder: _Builder, last_ns: int | None = None) -> Iterator[Grasp]:
        """The builder's grasp, then the goals rejected while it went on."""
        yield builder.grasp(
            last_ns if last_ns is not None else self.last_ns,
            self.names,
            self.joint_map,
            self.paths if len(self.paths) > 1 else [],
        )
        for rejected in builder.rejected:
            yield from self._finished(rejected, rejected.end_ns)

    def _batch(self, batch) -> Iterator[Grasp]:
        topics = self.topics
        columns = batch.columns
        cursor = dict.fromkeys(KINDS, 0)
        events = sorted(batch.messages, key=lambda m: m.t)
        last = max([events[-1].t] if events else [], default=0)
        for kind in KINDS:
            if columns[kind]["t"].size:
                last = max(last, int(columns[kind]["t"][-1]))
        self.last_ns = max(self.last_ns, last)

        def fill_until(t_ns: int) -> None:
            for kind in FILL_ORDER:
                cols = columns[kind]
                hi = int(np.searchsorted(cols["t"], t_ns, side="left"))
                if self.current is not None:
                    self.current.add(
                        kind, cols, cursor[kind], hi, self.names, self.joint_map.joints
                    )
                elif hi > cursor[kind] and self.first_data_ns is None and not self.closed:
                    self.first_data_ns = int(cols["t"][cursor[kind]])
                cursor[kind] = max(cursor[kind], hi)

        for m in events:
            if m.topic in (topics.goal, topics.command) and self.closed:
                continue  # the next part's
            if m.topic in (topics.goal, topics.command):
                fill_until(m.t)
                if self.part.stop is not None and m.t >= self.part.stop:
                    self._close(m.t)  # the next part's first goal ends this part's last
                    continue
                on_command = m.topic == topics.command
                if self.current is not None:
                    if self.current.end_ns is None:
                        self.current.end_ns, self.current.ended_by = m.t, "next goal"
                    self.waiting.append(self.current)
                first = self.current is None and not self.waiting
                self.current = _Builder(self.paths[0], self.index, m.t, m.decode(), on_command)
                if first and self.first_data_ns is not None:
                    self.current.unclaimed_before = (m.t - self.first_data_ns) * 1e-9
                self.index += 1
            elif m.topic == topics.result:
                self._result(m)
            elif m.topic == topics.object and self.current is not None:
                # The simulation's ground truth (short bags) up to the next goal, as the
                # report's displacement and held diameter have always been measured.
                self.current.objects.append((m.t, m.decode()))
            yield from self._resolved(m.t)
        fill_until(np.iinfo(np.int64).max)
        yield from self._resolved(last)

    def _close(self, t_ns: int) -> None:
        if self.current is not None:
            if self.current.end_ns is None:
                self.current.end_ns, self.current.ended_by = t_ns, "next goal"
            self.waiting.append(self.current)
        self.current = None
        self.closed = True

    def _result(self, m) -> None:
        msg = m.decode()
        goal_id = str(msg.status.goal_id.id)
        for builder in self.waiting:
            if builder.goal_id == goal_id and goal_id:
                builder.take_result(msg, m.t, current=False)
                return
        c = self.current
        # Its own result, or one without an id (a goal published by hand).
        if (
            c is not None
            and not c.on_command
            and c.end_ns is None
            and (goal_id == c.goal_id or not goal_id or not c.goal_id)
        ):
            c.take_result(msg, m.t, current=True)
            if int(msg.status.status) in NEVER_ACTIVE:
                self._resume_before(c)

    def _resume_before(self, rejected: _Builder) -> None:
        """A goal the server rejected never became active: the grasp it seemed to end goes
        on, with what was recorded meanwhile; the rejected goal is a row of its own."""
        if not self.waiting:
            return
        previous = self.waiting[-1]
        if previous.ended_by != "next goal" or previous.end_ns != rejected.start_ns:
            return
        self.waiting.pop()
        for kind in KINDS:
            previous.slices[kind] += rejected.slices[kind]
            rejected.slices[kind] = []
        previous.objects += rejected.objects
        rejected.objects = []
        previous.end_ns, previous.ended_by = None, "end of bag"
        previous.rejected.append(rejected)
        self.current = previous

    def _resolved(self, now_ns: int) -> Iterator[Grasp]:
        """Waiting grasps, in order, once their result came or cannot come any more."""
        while self.waiting:
            head = self.waiting[0]
            if head.status == "unfinished" and now_ns < head.end_ns + RESULT_WAIT * 1e9:
                return
            yield from self._finished(self.waiting.popleft())


def goal_times(path: str | Path, topics: TopicNames = DEFAULT_TOPICS) -> list[tuple[int, int]]:
    """(bag time in ns, index among all goals) of every goal that became active: where a long
    bag can be split into parts (a rejected goal ends no grasp, so no part may begin at it)."""
    names = Names()
    goals: list[tuple[int, str]] = []
    never_active: set[str] = set()
    wanted = [topics.goal, topics.command, topics.result]
    for batch in column_batches.batches([Path(path)], {}, wanted, names):
        for m in batch.messages:
            if m.topic == topics.result:
                msg = m.decode()
                if int(msg.status.status) in NEVER_ACTIVE and msg.status.goal_id.id:
                    never_active.add(str(msg.status.goal_id.id))
            elif m.topic == topics.goal:
                goals.append((m.t, str(m.decode().goal_id.id)))
            else:
                goals.append((m.t, ""))
    goals.sort(key=lambda goal: goal[0])
    return [
        (t, index)
        for index, (t, goal_id) in enumerate(goals)
        if not goal_id or goal_id not in never_active
    ]
