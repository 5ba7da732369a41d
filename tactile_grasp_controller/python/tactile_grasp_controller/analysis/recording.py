"""Streams a ROS 1 bag into the grasps it contains, with rosbags (no ROS installation).

A grasp begins with a goal (an action goal, or a trajectory on the command topic) and ends at
the goal's result, at the next goal, or at the end of the bag. Only the numbers the analysis
needs are kept, one grasp at a time, so memory is bounded by the longest grasp, not by the bag.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

from tactile_grasp_controller import messages
from tactile_grasp_controller.analysis import own_messages


class BagError(RuntimeError):
    """A bag that cannot be analysed; str() is one line naming the bag and the reason."""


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


DEFAULT_TOPICS = TopicNames()


class _Series:
    """Rows of (time, values...) appended one message at a time."""

    def __init__(self):
        self.t: list[float] = []
        self.rows: list = []

    def add(self, t: float, row) -> None:
        self.t.append(t)
        self.rows.append(row)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.t, dtype=float), np.asarray(self.rows, dtype=float)


@dataclass
class Grasp:
    """One goal's worth of data; times in s since the goal, arrays as (samples, channels)."""

    bag: Path
    index: int
    start: float  # s, bag time of the goal
    end: float  # s since start: result, next goal, or end of the bag
    trajectory_end: float | None  # s since start: the goal trajectory's last point
    result: int | None  # FollowJointTrajectoryResult error_code, when recorded
    sensors: list[str] = field(default_factory=list)
    joints: list[str] = field(default_factory=list)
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

    @property
    def controller(self) -> str:
        return "tactile" if self.state_t is not None and self.state_t.size else "jtc"


def _seconds(stamp) -> float:
    """A time or duration of rosbags (sec, nanosec) or of genpy (secs, nsecs)."""
    if hasattr(stamp, "nanosec"):
        return stamp.sec + stamp.nanosec * 1e-9
    return stamp.secs + stamp.nsecs * 1e-9


_duration = _seconds


class _Builder:
    def __init__(self, bag: Path, index: int, start: float, trajectory):
        self.bag, self.index, self.start = bag, index, start
        points = trajectory.points if trajectory is not None else []
        self.trajectory_end = _duration(points[-1].time_from_start) if points else None
        self.result = None
        self.end = None
        self.sensors: list[str] = []
        self.joints: list[str] = []
        self.tactile, self.joint, self.desired = _Series(), _Series(), _Series()
        self.state, self.object, self.state_force = _Series(), _Series(), _Series()

    def grasp(self, end: float) -> Grasp:
        g = Grasp(
            self.bag,
            self.index,
            self.start,
            (self.end or end) - self.start,
            self.trajectory_end,
            self.result,
            self.sensors,
            self.joints,
        )
        # Forces from the tactile topic; from the grasp state when only that was recorded.
        g.tactile_t, g.tactile = self._relative(
            self.tactile if self.tactile.t else self.state_force
        )
        g.joint_t, g.joint_position = self._relative(self.joint)
        g.desired_t, g.desired = self._relative(self.desired)
        state_t, state = self._relative(self.state)
        n = len(self.sensors)
        if state_t.size:
            g.state_t = state_t
            g.contact = state[:, :n] > 0.5
            g.goal_force = state[:, n : 2 * n]
            g.force_closure = state[:, 2 * n] > 0.5
            g.outcome = state[:, 2 * n + 1].astype(int)
        object_t, obj = self._relative(self.object)
        if object_t.size:
            g.object_t, g.object_position, g.rest_diameter = object_t, obj[:, 0], obj[:, 1]
            g.object_gap = obj[:, 2]
        return g

    def _relative(self, series: _Series):
        t, rows = series.arrays()
        return t - self.start, rows


def _deserialize(reader, msgtype, raw):
    return reader.deserialize(raw, msgtype)


def _reorder(names, values, order):
    """values by `order` (names of a first message), NaN where a name is missing."""
    if names == order:
        return values  # the usual case: the same order in every message
    lookup = dict(zip(names, values, strict=False))
    return [lookup.get(name, np.nan) for name in order]


@dataclass(frozen=True)
class Part:
    """The grasps of a bag from the goal at `start` (ns, bag time) to the one at `stop`
    (exclusive; None: the end), numbered from `first_index`."""

    start: int | None = None
    stop: int | None = None
    first_index: int = 0


WHOLE = Part()


def read_grasps(
    path: str | Path, topics: TopicNames = DEFAULT_TOPICS, part: Part = WHOLE
) -> Iterator[Grasp]:
    """The grasps of one bag (or of one part of it), in order. Raises BagError for a bag that
    cannot be read or lacks what every analysis needs (a goal and forces)."""
    path = Path(path)
    try:
        yield from _read(path, topics, part)
    except BagError:
        raise
    except Exception as error:  # rosbags raises many kinds on corrupt data: one line each
        reason = str(error) or type(error).__name__
        raise BagError(f"{path}: cannot be read: {reason.splitlines()[0]}") from error


def goal_times(path: str | Path, topics: TopicNames = DEFAULT_TOPICS) -> list[int]:
    """Bag times (ns) of every goal: where a long bag can be split into parts."""
    try:
        with AnyReader([Path(path)], default_typestore=messages.typestore()) as reader:
            goals = [c for c in reader.connections if c.topic in (topics.goal, topics.command)]
            return [t for _, t, _ in reader.messages(connections=goals)] if goals else []
    except Exception as error:
        reason = str(error) or type(error).__name__
        raise BagError(f"{path}: cannot be read: {reason.splitlines()[0]}") from error


def _read(path: Path, topics: TopicNames, part: Part) -> Iterator[Grasp]:
    if not path.exists():
        raise BagError(f"{path}: no such file")
    if path.name.endswith(".active"):
        raise BagError(
            f"{path}: an unfinished recording (.active, not indexed): reindex it "
            "with `rosbag reindex` first"
        )
    if path.stat().st_size == 0:
        raise BagError(f"{path}: empty file")
    with AnyReader([path], default_typestore=messages.typestore()) as reader:
        available = {c.topic for c in reader.connections}
        wanted = {
            topics.grasp_state,
            topics.joint_states,
            topics.tactile,
            topics.controller_state,
            topics.command,
            topics.goal,
            topics.result,
            topics.object,
        }
        if not ({topics.goal, topics.command} & available):
            raise BagError(f"{path}: no goal recorded (neither {topics.goal} nor {topics.command})")
        if not ({topics.tactile, topics.grasp_state} & available):
            raise BagError(
                f"{path}: no forces recorded (neither {topics.tactile} nor {topics.grasp_state})"
            )
        connections = [c for c in reader.connections if c.topic in wanted]

        # Per connection: this package's own high-rate messages decoded directly (when the
        # bag's definition is ours), everything else by rosbags.
        decode = {}
        for c in connections:
            direct = own_messages.decoder_for(c.msgtype, c.digest)
            decode[c.id] = direct or functools.partial(_deserialize, reader, c.msgtype)

        def stream():
            for connection, timestamp, raw in reader.messages(
                connections=connections, start=part.start, stop=part.stop
            ):
                yield (
                    connection.topic,
                    timestamp * 1e-9,
                    functools.partial(decode[connection.id], raw),
                )

        end = part.stop * 1e-9 if part.stop is not None else None
        yield from segment(path, stream(), topics, part.first_index, end)


def segment(
    path: Path,
    stream: Iterable[tuple[str, float, Callable]],
    topics: TopicNames,
    first_index: int = 0,
    end: float | None = None,
):
    """Grasps from (topic, bag time s, deserialize) in time order; `deserialize()` gives the
    message, so that nothing before the first goal is deserialised. Any bag reader can feed
    it (the benchmark feeds it from Debian's rosbag). `end`: the bag time (s) at which the
    last grasp ends when no result or next goal ends it first (a part's end)."""
    current: _Builder | None = None
    index = first_index
    last_time = 0.0
    for topic, t, deserialize in stream:
        last_time = t
        if topic in (topics.goal, topics.command):
            msg = deserialize()
            trajectory = msg.goal.trajectory if topic == topics.goal else msg
            if current is not None:
                yield current.grasp(t)
                index += 1
            current = _Builder(path, index, t, trajectory)
            continue
        if current is None:
            continue  # before the first goal: not part of a grasp
        msg = deserialize()
        if topic == topics.result:
            current.result = int(msg.result.error_code)
            current.end = t
        elif topic == topics.tactile:
            if not current.sensors:
                current.sensors = list(msg.names)
            stamp = _seconds(msg.header.stamp) or t
            current.tactile.add(stamp, _reorder(msg.names, msg.forces, current.sensors))
        elif topic == topics.joint_states:
            if not current.joints:
                current.joints = list(msg.name)
            current.joint.add(t, _reorder(msg.name, msg.position, current.joints))
        elif topic == topics.controller_state:
            if not current.joints:
                current.joints = list(msg.joint_names)
            current.desired.add(t, _reorder(msg.joint_names, msg.desired.positions, current.joints))
        elif topic == topics.grasp_state:
            if not current.sensors:
                current.sensors = list(msg.sensor_names)
            contact = _reorder(msg.sensor_names, msg.contact, current.sensors)
            goal = _reorder(msg.sensor_names, msg.goal, current.sensors)
            current.state.add(t, [*contact, *goal, float(msg.force_closure), float(msg.outcome)])
            current.state_force.add(t, _reorder(msg.sensor_names, msg.force, current.sensors))
        elif topic == topics.object:
            # `gap` is newer than the first simulated bags: NaN where it is missing.
            current.object.add(t, [msg.position, msg.rest_diameter, getattr(msg, "gap", np.nan)])
    if current is not None:
        yield current.grasp(end if end is not None else last_time)
