"""The compiled bag reader (tactile_grasp_controller._bag_columns) against rosbags.

Bags written with rosbags' Writer (uncompressed, bz2, lz4; chunks out of time order) and with
Debian's rosbag module are read both ways: the reader's columns and raw messages must be
rosbags' messages, in time order, batch after batch. Broken bags (truncated, unindexed,
corrupt chunks, short messages, ROS 2 and other files) must raise BagFormatError with one line
naming the problem, and random corruption must never crash the process.
"""

from __future__ import annotations

import json
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag1 import Reader as Rosbag1Reader
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from tactile_grasp_controller import messages, resources

try:
    from tactile_grasp_controller import _bag_columns
except ImportError:  # built by CMake only where Debian's rosbag_storage is installed
    _bag_columns = None

pytestmark = pytest.mark.skipif(
    _bag_columns is None,
    reason="tactile_grasp_controller._bag_columns is not built (CMake found no rosbag_storage: "
    "install librosbag-storage-dev); the analysis reads bags with rosbags",
)

STORE = messages.typestore()
T = STORE.types
EPOCH = 1_000 * 10**9  # ns
MS = 1_000_000  # ns
KINDS = ("joint_states", "controller_state", "tactile", "grasp_state")
TYPE = {
    "joint_states": "sensor_msgs/msg/JointState",
    "controller_state": messages.CONTROLLER_STATE,
    "tactile": messages.own_type("TactileForces"),
    "grasp_state": messages.own_type("GraspState"),
}
TOPIC = {
    "joint_states": "/joint_states",
    "controller_state": "/gripper_controller/state",
    "tactile": "/tactile_forces",
    "grasp_state": "/gripper_controller/grasp_state",
}
EVENTS = "/events"  # a std_msgs/String topic asked for raw
MATRICES = {
    "joint_states": ("position",),
    "controller_state": ("desired", "actual"),
    "tactile": ("force",),
    "grasp_state": ("contact", "force", "goal"),
}
VECTORS = {
    "joint_states": (),
    "controller_state": (),
    "tactile": ("stamp",),
    "grasp_state": ("stamp", "force_closure", "outcome"),
}
DTYPES = {
    "t": np.int64,
    "names": np.int32,
    "stamp": np.int64,
    "joint_names": np.int32,
    "contact": np.bool_,
    "force_closure": np.bool_,
    "outcome": np.uint8,
}


def digest(msgtype: str, store=STORE) -> str:
    return store.generate_msgdef(msgtype, ros_version=1)[1]


DIGESTS = {kind: [digest(TYPE[kind])] for kind in ("tactile", "grasp_state")}


# ---- writing bags ---------------------------------------------------------------------------


def stamp(ns: int):
    return T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def header(ns: int, seq: int = 0):
    return T["std_msgs/msg/Header"](seq=seq, stamp=stamp(ns), frame_id="base_link")


def joint_state(ns, names, position):
    return T["sensor_msgs/msg/JointState"](
        header=header(ns),
        name=list(names),
        position=np.asarray(position, dtype=float),
        velocity=np.arange(len(names), dtype=float),
        effort=np.ones(1),
    )


def point(positions, extra):
    return T["trajectory_msgs/msg/JointTrajectoryPoint"](
        positions=np.asarray(positions, dtype=float),
        velocities=np.arange(extra, dtype=float),
        accelerations=np.ones(2),
        effort=np.zeros(0),
        time_from_start=T["builtin_interfaces/msg/Duration"](sec=1, nanosec=5),
    )


def controller_state(ns, names, desired, actual):
    return T[messages.CONTROLLER_STATE](
        header=header(ns),
        joint_names=list(names),
        desired=point(desired, 3),
        actual=point(actual, 1),
        error=point(np.subtract(desired, actual), 2),
    )


def tactile(ns, names, forces):
    return T[TYPE["tactile"]](header=header(ns), names=list(names), forces=np.asarray(forces))


def grasp_state(ns, sensors, joints, contact, force, goal, closure, outcome):
    n = len(sensors)
    return T[TYPE["grasp_state"]](
        header=header(ns, seq=7),
        sensor_names=list(sensors),
        sensor_phase=np.arange(n, dtype=np.uint8),
        contact=np.asarray(contact, dtype=bool),
        stale=np.ones(n, dtype=bool),
        force=np.asarray(force, dtype=float),
        goal=np.asarray(goal, dtype=float),
        error=np.ones(3),
        joint_names=list(joints),
        joint_phase=np.full(len(joints), 2, dtype=np.uint8),
        command=np.zeros(len(joints)),
        delta=np.ones(1),
        force_closure=bool(closure),
        closure_margin=0.25,
        closure_pending=False,
        outcome=outcome,
        events=5,
        invalid=np.zeros(n, dtype=bool),
        rejected_samples=np.arange(3, dtype=np.uint32),
        stiffness=1200.0,
    )


def string(text):
    return T["std_msgs/msg/String"](data=text)


class Bag:
    """rosbags' Writer with connections made on first use."""

    def __init__(self, path: Path, compression: str | None = None, chunk_threshold=None):
        self.path = path
        self.writer = Writer(path)
        if compression:
            self.writer.set_compression(Writer.CompressionFormat[compression.upper()])
        if chunk_threshold:
            self.writer.chunk_threshold = chunk_threshold
        self.writer.open()
        self.connections = {}

    def connection(self, topic, msgtype, callerid=None, msgdef=None, md5sum=None):
        key = (topic, msgtype, callerid, md5sum)
        if key not in self.connections:
            if msgdef is None:
                made = self.writer.add_connection(
                    topic, msgtype, typestore=STORE, callerid=callerid
                )
            else:
                made = self.writer.add_connection(
                    topic, msgtype, msgdef=msgdef, md5sum=md5sum, callerid=callerid
                )
            self.connections[key] = made
        return self.connections[key]

    def write(self, topic, msgtype, ns, message, store=STORE, **connection):
        data = message if isinstance(message, bytes) else store.serialize_ros1(message, msgtype)
        self.writer.write(self.connection(topic, msgtype, **connection), ns, data)

    def close(self) -> Path:
        self.writer.close()
        return self.path


ARM = [f"arm_{i}_joint" for i in range(14)]
FINGERS = ["gripper_left_finger_joint", "gripper_right_finger_joint"]
SENSORS = ["left", "right"]


def write_mixed_bag(path: Path, compression=None, chunk_threshold=None, steps=240) -> Path:
    """Every kind, several widths, two JointState publishers, a raw topic and one not asked
    for; each message at its own time."""
    bag = Bag(path, compression, chunk_threshold)
    rng = np.random.default_rng(3)
    for k in range(steps):
        t = EPOCH + k * MS
        if k % 2 == 0:
            bag.write(
                TOPIC["joint_states"],
                TYPE["joint_states"],
                t,
                joint_state(t, ARM, rng.random(14)),
                callerid="/arm",
            )
        if k % 5 == 0:  # a second publisher; sometimes fewer positions than names
            n = 1 if k % 15 == 0 else 2
            bag.write(
                TOPIC["joint_states"],
                TYPE["joint_states"],
                t + 100_000,
                joint_state(t, FINGERS, rng.random(n)),
                callerid="/gripper",
            )
        if k % 3 == 0:
            names = [*FINGERS, "wrist"] if k % 9 == 0 else FINGERS
            bag.write(
                TOPIC["controller_state"],
                TYPE["controller_state"],
                t + 200_000,
                controller_state(t, names, rng.random(len(names)), rng.random(len(names))),
            )
        sensors = [*SENSORS, "palm"] if k % 50 == 7 else SENSORS
        bag.write(
            TOPIC["tactile"],
            TYPE["tactile"],
            t + 300_000,
            tactile(t - 1234, sensors, rng.random(len(sensors))),
        )
        if k % 2 == 1:
            contact = rng.random(len(sensors)) > 0.5
            bag.write(
                TOPIC["grasp_state"],
                TYPE["grasp_state"],
                t + 400_000,
                grasp_state(
                    t - 99,
                    sensors,
                    FINGERS,
                    contact,
                    rng.random(len(sensors)),
                    np.full(len(sensors), 1.5),
                    all(contact),
                    k % 3,
                ),
            )
        if k % 40 == 0:
            bag.write(EVENTS, "std_msgs/msg/String", t + 500_000, string(f"event {k}"))
        if k % 10 == 0:
            bag.write("/not_asked_for", "std_msgs/msg/String", t + 600_000, string("x"))
    return bag.close()


# ---- reading both ways ----------------------------------------------------------------------


def read_columns(path: Path, columns=None, raw=(EVENTS,), digests=None, **options):
    columns = dict(TOPIC) if columns is None else columns
    digests = DIGESTS if digests is None else digests
    reader = _bag_columns.Reader(str(path), columns, list(raw), digests, **options)
    batches = []
    while (batch := reader.next_batch()) is not None:
        batches.append(batch)
    assert reader.next_batch() is None  # and stays at the end
    return reader, batches


def _stamp_ns(h) -> int:
    return int(h.stamp.sec) * 10**9 + int(h.stamp.nanosec)


ROW = {
    "joint_states": lambda t, m: {"t": t, "names": tuple(m.name), "position": list(m.position)},
    "controller_state": lambda t, m: {
        "t": t,
        "names": tuple(m.joint_names),
        "desired": list(m.desired.positions),
        "actual": list(m.actual.positions),
    },
    "tactile": lambda t, m: {
        "t": t,
        "stamp": _stamp_ns(m.header),
        "names": tuple(m.names),
        "force": list(m.forces),
    },
    "grasp_state": lambda t, m: {
        "t": t,
        "stamp": _stamp_ns(m.header),
        "names": tuple(m.sensor_names),
        "joint_names": tuple(m.joint_names),
        "contact": [bool(c) for c in m.contact],
        "force": list(m.force),
        "goal": list(m.goal),
        "force_closure": bool(m.force_closure),
        "outcome": int(m.outcome),
    },
}


def expected(path: Path, columns=None, raw=(EVENTS,), digests=None, start=None, stop=None):
    """rosbags' reading: rows per kind, and (connection id, t, bytes) of the raw ones."""
    columns = dict(TOPIC) if columns is None else columns
    digests = DIGESTS if digests is None else digests
    kind_of = {topic: kind for kind, topic in columns.items()}
    builtin = {
        "joint_states": [digest(TYPE["joint_states"])],
        "controller_state": [digest(TYPE["controller_state"])],
    }
    out = {kind: [] for kind in KINDS}
    out["raw"] = []
    with AnyReader([path], default_typestore=STORE) as reader:
        wanted = [c for c in reader.connections if c.topic in kind_of or c.topic in raw]
        if not wanted:
            return out
        for c, t, data in reader.messages(connections=wanted, start=start, stop=stop):
            kind = kind_of.get(c.topic)
            accepted = builtin.get(kind, []) + list(digests.get(kind, []))
            if kind is None or c.msgtype != TYPE[kind] or c.digest not in accepted:
                out["raw"].append((c.id, t, bytes(data)))
            else:
                out[kind].append(ROW[kind](t, reader.deserialize(data, c.msgtype)))
    return out


def check_batches(batches, batch_messages=100_000):
    """Shapes, dtypes, time order within and between batches, and `end`."""
    previous_end = None
    latest = None
    for batch in batches:
        assert set(batch) == {"end", "raw", *KINDS}
        times = [t for _, t, _ in batch["raw"]]
        assert times == sorted(times)
        for kind in KINDS:
            cols = batch[kind]
            n = len(cols["t"])
            assert set(cols) == {"t", "names", *MATRICES[kind], *VECTORS[kind]} | (
                {"joint_names"} if kind == "grasp_state" else set()
            )
            assert np.all(np.diff(cols["t"]) >= 0)
            for name, array in cols.items():
                assert array.dtype == DTYPES.get(name, np.float64), (kind, name)
                if name in MATRICES[kind]:
                    assert array.ndim == 2 and array.shape[0] == n
                    if n == 0:
                        assert array.shape == (0, 0)
                else:
                    assert array.shape == (n,)
            times += list(cols["t"])
        # batch_messages, more only to keep the messages of one time in one batch
        assert len(times) > 0
        assert len(times) <= batch_messages or len(set(sorted(times)[batch_messages - 1 :])) == 1
        assert max(times) < batch["end"]
        if previous_end is not None:
            assert min(times) >= previous_end
        assert previous_end is None or batch["end"] > previous_end
        previous_end = batch["end"]
        latest = max(times) if latest is None else max(latest, max(times))
    if batches:
        assert batches[-1]["end"] == latest + 1


def assert_matches(reader, batches, want):
    """The batches hold exactly rosbags' rows, in its order, padded to each batch's widest."""
    name_sets = reader.name_sets
    assert len(set(name_sets)) == len(name_sets)
    at = dict.fromkeys(KINDS, 0)
    raw = []
    for batch in batches:
        for kind in KINDS:
            cols = batch[kind]
            n = len(cols["t"])
            rows = want[kind][at[kind] : at[kind] + n]
            at[kind] += n
            assert len(rows) == n, kind
            np.testing.assert_array_equal(cols["t"], [r["t"] for r in rows])
            assert [name_sets[i] for i in cols["names"]] == [r["names"] for r in rows]
            if kind == "grasp_state":
                assert [name_sets[i] for i in cols["joint_names"]] == [
                    r["joint_names"] for r in rows
                ]
            for name in VECTORS[kind]:
                np.testing.assert_array_equal(cols[name], [r[name] for r in rows])
            width = max(
                (max(len(r["names"]), *(len(r[m]) for m in MATRICES[kind])) for r in rows),
                default=0,
            )
            for name in MATRICES[kind]:
                assert cols[name].shape == (n, width), (kind, name)
                fill = False if name == "contact" else np.nan
                padded = np.full((n, width), fill, dtype=cols[name].dtype)
                for i, r in enumerate(rows):
                    padded[i, : len(r[name])] = r[name]
                np.testing.assert_array_equal(cols[name], padded)
        raw += [(cid, t, bytes(data)) for cid, t, data in batch["raw"]]
    assert at == {kind: len(want[kind]) for kind in KINDS}
    assert raw == want["raw"]


# ---- the same messages as rosbags -----------------------------------------------------------


@pytest.mark.parametrize("compression", [None, "bz2", "lz4"])
@pytest.mark.parametrize("chunk_threshold", [None, 3000])
def test_columns_are_rosbags_messages(tmp_path, compression, chunk_threshold):
    """rosbags' Writer, one chunk or many; rosbags' lz4 frames are not roslz4's (see
    bag_stream.cpp) and are read with liblz4."""
    path = write_mixed_bag(tmp_path / "mixed.bag", compression, chunk_threshold)
    reader, batches = read_columns(path, batch_messages=97)
    check_batches(batches, batch_messages=97)
    want = expected(path)
    assert len(want["joint_states"]) == 168 and len(want["raw"]) == 6
    assert_matches(reader, batches, want)
    # Both JointState widths on one topic: 14 joints, 2, and 2 names with 1 position (NaN).
    assert {("arm_0_joint" in s, len(s)) for s in reader.name_sets} >= {(True, 14), (False, 2)}
    first = batches[0]["joint_states"]
    assert first["position"].shape[1] == 14
    two = [i for i, n in enumerate(first["names"]) if len(reader.name_sets[n]) == 2]
    assert np.isnan(first["position"][two[0], 1:]).all()  # k = 0: one position, 2 names


def test_one_batch_holds_everything_with_a_large_batch(tmp_path):
    path = write_mixed_bag(tmp_path / "mixed.bag", "lz4", 3000)
    reader, batches = read_columns(path)
    assert len(batches) == 1
    check_batches(batches)
    assert_matches(reader, batches, expected(path))


def test_connections_are_the_bags_and_arguments_are_positional(tmp_path):
    path = write_mixed_bag(tmp_path / "mixed.bag", steps=20)
    reader = _bag_columns.Reader(str(path), dict(TOPIC), [EVENTS], DIGESTS, None, None, 5)
    with AnyReader([path], default_typestore=STORE) as bag:
        want = [
            {
                "id": c.id,
                "topic": c.topic,
                "type": c.msgtype.replace("/msg/", "/"),
                "md5sum": c.digest,
                "message_definition": c.msgdef.data,
            }
            for c in bag.connections
        ]
    assert sorted(reader.connections, key=lambda c: c["id"]) == sorted(want, key=lambda c: c["id"])
    assert reader.name_sets == []  # nothing decoded yet
    assert len(reader.next_batch()["tactile"]["t"]) <= 5
    assert ("left", "right") in reader.name_sets


def test_chunks_written_out_of_time_order_come_out_in_time_order(tmp_path):
    """Small chunks whose time ranges overlap: a streaming merge, not a sort of the bag."""
    bag = Bag(tmp_path / "late.bag", "lz4", chunk_threshold=700)
    rng = np.random.default_rng(11)
    order = np.arange(400)
    for block in range(0, 400, 40):  # shuffled within blocks of 40 ms, blocks reversed in pairs
        rng.shuffle(order[block : block + 40])
    order = np.concatenate(
        [order[i + 40 : i + 80].tolist() + order[i : i + 40].tolist() for i in range(0, 400, 80)]
    )
    for k in order:
        t = EPOCH + int(k) * MS
        bag.write(TOPIC["joint_states"], TYPE["joint_states"], t, joint_state(t, FINGERS, [k, 0]))
        bag.write(EVENTS, "std_msgs/msg/String", t + 1, string(str(k)))
    path = bag.close()
    with Rosbag1Reader(path) as r:
        starts = [c.start_time for c in r.chunk_infos]
        assert len(starts) > 20 and starts != sorted(starts)  # out of order indeed
    reader, batches = read_columns(path, batch_messages=64)
    check_batches(batches, batch_messages=64)
    assert_matches(reader, batches, expected(path))
    got = np.concatenate([b["joint_states"]["position"][:, 0] for b in batches])
    np.testing.assert_array_equal(got, np.arange(400))


def test_equal_times_come_in_file_order(tmp_path):
    """Ties (one bag time in several chunks whose ranges overlap): in the order of the file."""
    chunks = [[10, 50], [5, 50, 50], [50, 70, 10], [30, 50], [50]]
    bag = Bag(tmp_path / "ties.bag")
    i = 0
    for chunk in chunks:
        for t in chunk:
            topic = EVENTS if i % 2 else "/other_events"
            bag.write(topic, "std_msgs/msg/String", EPOCH + t, string(str(i)))
            i += 1
        bag.writer.write_chunk(bag.writer.chunks[-1])  # a chunk ends here
    path = bag.close()
    with Rosbag1Reader(path) as r:
        assert [c.start_time - EPOCH for c in r.chunk_infos] == [10, 5, 10, 30, 50]
    _, batches = read_columns(path, columns={}, raw=(EVENTS, "/other_events"), batch_messages=3)
    check_batches(batches, batch_messages=3)
    got = [
        (t - EPOCH, STORE.deserialize_ros1(d, "std_msgs/msg/String").data)
        for b in batches
        for _, t, d in b["raw"]
    ]
    written = [(t, str(i)) for i, t in enumerate(t for chunk in chunks for t in chunk)]
    assert got == sorted(written, key=lambda x: x[0])  # stable: file order among equals


DEBIAN_WRITER = """
import json, sys
import genpy, rosbag
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

path, compression, spec = sys.argv[1:]
with rosbag.Bag(path, "w", compression=compression, chunk_threshold=4096) as bag:
    for k in range(120):
        n = 14 if k % 3 else 2
        message = JointState(
            header=Header(seq=k, stamp=genpy.Time(99, k)),
            name=["j%d" % i for i in range(n)],
            position=[k + i / 10 for i in range(n)],
            velocity=[0.5] * n,
            effort=[],
        )
        bag.write("/joint_states", message, genpy.Time(1000, k * 1000000))
    for topic, msgtype, md5sum, definition, ns, data in json.load(open(spec)):
        pytype = type("Raw", (), {"_full_text": definition, "_md5sum": md5sum, "_type": msgtype})
        bag.write(topic, (msgtype, bytes.fromhex(data), md5sum, pytype),
                  genpy.Time(ns // 10**9, ns % 10**9), raw=True)
"""


def write_with_debians_rosbag(path: Path, compression: str) -> Path:
    """Debian's rosbag (Python, its roslz4): 120 JointStates of 14 and of 2 joints on one
    topic, and raw writes of types Debian has no classes for (control_msgs', this package's)."""
    probe = subprocess.run(
        ["/usr/bin/python3", "-c", "import rosbag, sensor_msgs.msg"], capture_output=True
    )
    if probe.returncode != 0:
        pytest.skip("Debian's python3-rosbag / python3-sensor-msgs are not installed")
    rng = np.random.default_rng(5)
    raws = []
    for k in range(80):
        t = EPOCH + k * MS + 500
        if k % 2:
            kind = "controller_state"
            message = controller_state(t, FINGERS, rng.random(2), rng.random(2))
        else:
            kind = "tactile"
            sensors = SENSORS if k % 8 else [*SENSORS, "palm"]
            message = tactile(t, sensors, rng.random(len(sensors)))
        msgdef, md5sum = STORE.generate_msgdef(TYPE[kind], ros_version=1)
        data = STORE.serialize_ros1(message, TYPE[kind]).hex()
        raws.append([TOPIC[kind], TYPE[kind].replace("/msg/", "/"), md5sum, msgdef, t, data])
    spec = path.with_suffix(".json")
    spec.write_text(json.dumps(raws))
    done = subprocess.run(
        ["/usr/bin/python3", "-c", DEBIAN_WRITER, str(path), compression, str(spec)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    return path


@pytest.mark.parametrize("compression", ["none", "bz2", "lz4"])
def test_a_bag_written_by_debians_rosbag(tmp_path, compression):
    path = write_with_debians_rosbag(tmp_path / f"debian_{compression}.bag", compression)
    reader, batches = read_columns(path, batch_messages=50)
    check_batches(batches, batch_messages=50)
    want = expected(path)
    assert len(want["joint_states"]) == 120 and len(want["controller_state"]) == 40
    assert_matches(reader, batches, want)
    assert {14, 2, 3} <= {len(s) for s in reader.name_sets}
    with Rosbag1Reader(path) as bag:
        assert len(bag.chunk_infos) > 5


def test_other_types_and_definitions_on_columnar_topics_come_raw(tmp_path):
    """A String on the tactile topic, a GraspState of another definition, a JointState whose
    md5 is unknown: bytes, for Python to name the mismatch; digests extend the known md5s."""
    old_text = (resources.message_dir() / "GraspState.msg").read_text().split("# Appended")[0]
    old_store = get_typestore(Stores.ROS1_NOETIC)
    old_store.register(get_types_from_msg(old_text, TYPE["grasp_state"]))
    old_def, old_md5 = old_store.generate_msgdef(TYPE["grasp_state"], ros_version=1)
    assert old_md5 != DIGESTS["grasp_state"][0]
    js_def, _ = STORE.generate_msgdef(TYPE["joint_states"], ros_version=1)
    bag = Bag(tmp_path / "foreign.bag")
    for k in range(10):
        t = EPOCH + k * MS
        bag.write(TOPIC["tactile"], "std_msgs/msg/String", t, string("not forces"))
        new = grasp_state(t, SENSORS, FINGERS, [1, 0], [1, 2], [3, 4], 0, 1)
        fields = [name for name, _ in old_store.fielddefs[TYPE["grasp_state"]][1]]
        old = old_store.types[TYPE["grasp_state"]](**{f: getattr(new, f) for f in fields})
        bag.write(
            TOPIC["grasp_state"],
            TYPE["grasp_state"],
            t + 1,
            old,
            store=old_store,
            msgdef=old_def,
            md5sum=old_md5,
        )
        bag.write(
            TOPIC["joint_states"],
            TYPE["joint_states"],
            t + 2,
            joint_state(t, FINGERS, [k, k]),
            msgdef=js_def,
            md5sum="0" * 32,
        )
        bag.write(
            TOPIC["joint_states"], TYPE["joint_states"], t + 3, joint_state(t, FINGERS, [-k, k])
        )
    path = bag.close()
    reader, batches = read_columns(path)
    check_batches(batches)
    want = expected(path)
    assert len(want["raw"]) == 30 and len(want["joint_states"]) == 10
    assert_matches(reader, batches, want)
    types = {c["id"]: (c["type"], c["md5sum"]) for c in reader.connections}
    assert {types[cid] for cid, _, _ in batches[0]["raw"]} == {
        ("std_msgs/String", digest("std_msgs/msg/String")),
        ("tactile_grasp_controller/GraspState", old_md5),
        ("sensor_msgs/JointState", "0" * 32),
    }
    # An accepted md5 is decoded (its layout is the JointState one).
    reader, batches = read_columns(path, digests={**DIGESTS, "joint_states": ["0" * 32]})
    assert len(batches[0]["joint_states"]["t"]) == 20
    # Without the caller's digests this package's messages are never guessed at.
    reader, batches = read_columns(path, digests={})
    assert len(batches[0]["grasp_state"]["t"]) == 0


@pytest.mark.parametrize(
    ("start", "stop"),
    [
        (None, None),
        (EPOCH + 50 * MS, None),
        (None, EPOCH + 100 * MS + 300_000),  # stop at a message: it is left out
        (EPOCH + 100 * MS + 300_000, EPOCH + 101 * MS),  # start at one: it is in
        (EPOCH + 60 * MS + 1, EPOCH + 60 * MS + 2),  # no message
        (0, EPOCH),  # before the bag
        (EPOCH + 10**12, None),  # after it
    ],
)
def test_start_and_stop_are_rosbags_range(tmp_path, start, stop):
    path = write_mixed_bag(tmp_path / "range.bag", "bz2", chunk_threshold=3000)
    reader, batches = read_columns(path, start=start, stop=stop, batch_messages=50)
    check_batches(batches, batch_messages=50)
    want = expected(path, start=start, stop=stop)
    assert_matches(reader, batches, want)
    every = [t for b in batches for k in KINDS for t in b[k]["t"]]
    assert all((start is None or t >= start) and (stop is None or t < stop) for t in every)


def test_chunks_without_wanted_messages_are_not_read(tmp_path):
    """Chunks of other topics only, or outside [start, stop), are skipped: corrupt ones too."""
    bag = Bag(tmp_path / "skip.bag")
    for first, topic in [(0, "js"), (10, "other"), (20, "js"), (100, "js")]:
        for k in range(first, first + 10):
            t = EPOCH + k * MS
            if topic == "js":
                bag.write(TOPIC["joint_states"], TYPE["joint_states"], t, joint_state(t, ARM, [k]))
            else:
                bag.write("/not_asked_for", "std_msgs/msg/String", t, string("x" * 50))
        bag.writer.write_chunk(bag.writer.chunks[-1])
    path = bag.close()
    with Rosbag1Reader(path) as r:
        chunks = [(r.chunks[c.pos].datapos, r.chunks[c.pos].datasize) for c in r.chunk_infos]
    data = bytearray(path.read_bytes())
    for datapos, size in (chunks[1], chunks[3]):
        data[datapos : datapos + size] = b"\xff" * size
    path.write_bytes(data)
    columns = {"joint_states": TOPIC["joint_states"]}
    _, batches = read_columns(path, columns, raw=(), stop=EPOCH + 50 * MS)
    assert len(batches[0]["joint_states"]["t"]) == 20
    with pytest.raises(_bag_columns.BagFormatError, match="record header corrupt"):
        read_columns(path, columns, raw=("/not_asked_for",), stop=EPOCH + 50 * MS)
    with pytest.raises(_bag_columns.BagFormatError, match="record header corrupt"):
        read_columns(path, columns, raw=(), start=EPOCH + 100 * MS)


def test_wrong_arguments_are_value_errors(tmp_path):
    path = write_mixed_bag(tmp_path / "mixed.bag", steps=3)
    with pytest.raises(ValueError, match="unknown kind 'joints'"):
        _bag_columns.Reader(str(path), {"joints": "/joint_states"}, [])
    with pytest.raises(ValueError, match="both in columns"):
        _bag_columns.Reader(str(path), {"joint_states": "/joint_states"}, ["/joint_states"])
    with pytest.raises(ValueError, match="two kinds"):
        _bag_columns.Reader(str(path), {"joint_states": "/x", "tactile": "/x"}, [])
    with pytest.raises(ValueError, match="batch_messages"):
        _bag_columns.Reader(str(path), {}, [], batch_messages=0)
    assert _bag_columns.Reader(path, {}, [EVENTS]).next_batch() is not None  # a Path too


# ---- broken bags ----------------------------------------------------------------------------


def bag_error(path, at_batch=False) -> str:
    with pytest.raises(_bag_columns.BagFormatError) as raised:
        reader = _bag_columns.Reader(str(path), dict(TOPIC), [EVENTS], DIGESTS)
        assert at_batch, "the reader opened a broken bag"
        while reader.next_batch() is not None:
            pass
    assert isinstance(raised.value, RuntimeError)
    message = str(raised.value)
    assert "\n" not in message and message
    return message


def small_bag(tmp_path, compression=None, name="small.bag") -> Path:
    return write_mixed_bag(tmp_path / name, compression, chunk_threshold=3000, steps=60)


def first_chunk(path):
    with Rosbag1Reader(path) as r:
        pos = r.chunk_infos[0].pos
        return pos, r.chunks[pos].datapos, r.chunks[pos].datasize


def records(chunk: bytes) -> list[tuple[int, bytes]]:
    """(offset, data) of each record of an uncompressed chunk."""
    out, at = [], 0
    while at < len(chunk):
        header_length = int.from_bytes(chunk[at : at + 4], "little")
        data_at = at + 8 + header_length
        data_length = int.from_bytes(chunk[data_at - 4 : data_at], "little")
        out.append((at, chunk[data_at : data_at + data_length]))
        at = data_at + data_length
    return out


def index_pos(data: bytes) -> int:
    at = data.index(b"index_pos=", 13) + len(b"index_pos=")
    return int.from_bytes(data[at : at + 8], "little")


def test_files_that_are_not_ros1_bags(tmp_path):
    empty = tmp_path / "empty.bag"
    empty.touch()
    assert bag_error(empty) == "empty file (0 bytes): not a bag"
    db = tmp_path / "rosbag2.db3"
    with sqlite3.connect(db) as connection:
        connection.execute("CREATE TABLE messages (id INTEGER)")
    connection.close()
    assert bag_error(db) == "a ROS 2 bag (sqlite3/mcap): not supported"
    mcap = tmp_path / "rosbag2.mcap"
    mcap.write_bytes(b"\x89MCAP0\r\n" + bytes(100))
    assert bag_error(mcap) == "a ROS 2 bag (sqlite3/mcap): not supported"
    folder = tmp_path / "rosbag2_folder"
    folder.mkdir()
    (folder / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    assert bag_error(folder) == "a ROS 2 bag (sqlite3/mcap): not supported"
    assert bag_error(tmp_path) == "a directory, not a bag file"
    garbage = tmp_path / "garbage.bag"
    garbage.write_bytes(np.random.default_rng(1).bytes(10_000))
    assert bag_error(garbage) == "not a ROS 1 bag (no '#ROSBAG V2.0' line)"
    short = tmp_path / "short.bag"
    short.write_bytes(b"#ROS")
    assert bag_error(short) == "not a ROS 1 bag (no '#ROSBAG V2.0' line)"
    old = tmp_path / "old.bag"
    old.write_bytes(b"#ROSBAG V1.2\n" + bytes(5000))
    assert bag_error(old) == "a ROS 1 bag of format V1.2: only V2.0 is supported"
    assert bag_error(tmp_path / "missing.bag") == "no such file"


def test_an_unfinished_recording_has_no_index(tmp_path):
    bag = Bag(tmp_path / "recording.bag", chunk_threshold=2000)
    for k in range(200):
        t = EPOCH + k * MS
        bag.write(TOPIC["joint_states"], TYPE["joint_states"], t, joint_state(t, ARM, range(14)))
    bag.writer.bio.flush()
    active = tmp_path / "recording.bag.active"
    shutil.copy(bag.path, active)  # what rosbag record leaves while (or when killed) recording
    bag.close()
    assert bag_error(active) == (
        "no index (index_pos 0: an unfinished recording): run `rosbag reindex` on it"
    )


def test_a_truncated_bag(tmp_path):
    path = small_bag(tmp_path)
    data = path.read_bytes()
    cut = tmp_path / "cut.bag"
    cut.write_bytes(data[: len(data) * 6 // 10])
    assert bag_error(cut) == (
        f"truncated: the index at byte {index_pos(data)} lies beyond the end of the file "
        f"({len(data) * 6 // 10} bytes): run `rosbag reindex` on it"
    )
    cut.write_bytes(data[:-5])
    assert bag_error(cut).startswith("truncated: the index record at byte ")
    assert bag_error(cut).endswith(
        f"runs past the end of the file ({len(data) - 5} bytes): run `rosbag reindex` on it"
    )


@pytest.mark.parametrize("compression", ["bz2", "lz4"])
def test_random_bytes_over_a_compressed_chunk(tmp_path, compression):
    """Chunks as ROS writes them: bz2 and roslz4 frames both carry checksums."""
    path = write_with_debians_rosbag(tmp_path / "debian.bag", compression)
    pos, datapos, size = first_chunk(path)
    data = bytearray(path.read_bytes())
    data[datapos + size // 3 : datapos + size // 3 + 64] = np.random.default_rng(2).bytes(64)
    path.write_bytes(data)
    message = bag_error(path, at_batch=True)
    assert message.startswith(f"chunk at byte {pos}: corrupt ({compression} error: "), message


def test_a_corrupt_lz4_frame_of_rosbags(tmp_path):
    """rosbags' lz4 frames (content size, no checksum: roslz4 refuses them, liblz4 reads them)."""
    path = small_bag(tmp_path, "lz4")
    pos, datapos, _ = first_chunk(path)
    data = bytearray(path.read_bytes())
    assert data[datapos : datapos + 4] == b"\x04\x22\x4d\x18" and data[datapos + 4] != 0x64
    data[datapos + 4] |= 0x02  # a reserved bit of the frame descriptor
    path.write_bytes(data)
    message = bag_error(path, at_batch=True)
    assert message.startswith(f"chunk at byte {pos}: corrupt (lz4 error: "), message


def test_random_bytes_over_an_uncompressed_chunk(tmp_path):
    path = small_bag(tmp_path)
    pos, datapos, _ = first_chunk(path)
    data = bytearray(path.read_bytes())
    data[datapos : datapos + 16] = b"\xff" * 16
    path.write_bytes(data)
    message = bag_error(path, at_batch=True)
    assert message.startswith(f"chunk at byte {pos}: record header corrupt"), message


def test_an_unknown_compression(tmp_path):
    path = small_bag(tmp_path, "lz4")
    pos, _, _ = first_chunk(path)
    data = path.read_bytes()
    path.write_bytes(data.replace(b"compression=lz4", b"compression=zst"))
    assert bag_error(path, at_batch=True) == f"chunk at byte {pos}: unknown compression 'zst'"


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("damage", ["cut", "count"])
def test_a_message_shorter_than_its_layout(tmp_path, kind, damage):
    t = EPOCH
    message = {
        "joint_states": joint_state(t, ARM, range(14)),
        "controller_state": controller_state(t, FINGERS, [1, 2], [3, 4]),
        "tactile": tactile(t, SENSORS, [1, 2]),
        "grasp_state": grasp_state(t, SENSORS, FINGERS, [1, 0], [1, 2], [3, 4], 0, 1),
    }[kind]
    data = bytes(STORE.serialize_ros1(message, TYPE[kind]))
    if damage == "cut":
        broken = data[:-3]
    else:  # the first string[] count (names) made huge
        at = 12 + 4 + len("base_link")
        broken = data[:at] + b"\xff\xff\xff\x7f" + data[at + 4 :]
    bag = Bag(tmp_path / "short.bag")
    bag.write(TOPIC[kind], TYPE[kind], t, data)
    bag.write(TOPIC[kind], TYPE[kind], t + 1, broken)
    path = bag.close()
    pos, datapos, size = first_chunk(path)
    offset = records(path.read_bytes()[datapos : datapos + size])[-1][0]
    cid = bag.connections[(TOPIC[kind], TYPE[kind], None, None)].id
    reader = _bag_columns.Reader(str(path), dict(TOPIC), [], DIGESTS)
    with pytest.raises(_bag_columns.BagFormatError) as raised:
        reader.next_batch()
    assert str(raised.value) == (
        f"message of connection {cid} at byte {offset} in the chunk at byte {pos}: shorter than "
        f"its {TYPE[kind].replace('/msg/', '/')} layout"
    )
    with pytest.raises(_bag_columns.BagFormatError, match="shorter than"):
        reader.next_batch()  # the reader stays failed


FUZZ = """
import json, random, sys
from tactile_grasp_controller import _bag_columns

columns = {"joint_states": "/joint_states", "controller_state": "/gripper_controller/state",
           "tactile": "/tactile_forces", "grasp_state": "/gripper_controller/grasp_state"}
digests = {"tactile": [sys.argv[1]], "grasp_state": [sys.argv[2]]}
rng = random.Random(7)
counts = {"read": 0, "BagFormatError": 0}
for source in sys.argv[3:]:
    data = open(source, "rb").read()
    for trial in range(400):
        broken = bytearray(data)
        mode = trial % 4
        if mode == 0:  # a few bytes anywhere after the file header's padding
            for _ in range(rng.randint(1, 6)):
                broken[rng.randrange(4096, len(broken))] = rng.randrange(256)
        elif mode == 1:  # a run of random bytes
            at = rng.randrange(13, len(broken))
            broken[at : at + 48] = bytes(rng.randrange(256) for _ in range(48))
        elif mode == 2:  # length fields: a byte of 0xff right before a plausible length
            at = rng.randrange(4096, len(broken) - 4)
            broken[at + 3] = 0xFF
        else:
            del broken[rng.randrange(13, len(broken)) :]
        path = source + ".broken"
        open(path, "wb").write(broken)
        try:
            reader = _bag_columns.Reader(path, columns, ["/events"], digests, batch_messages=40)
            while reader.next_batch() is not None:
                pass
            counts["read"] += 1
        except _bag_columns.BagFormatError as error:
            assert "\\n" not in str(error), str(error)
            counts["BagFormatError"] += 1
print(json.dumps(counts))
"""


def test_random_corruption_never_crashes(tmp_path):
    """In a child process, so that a crash fails this test instead of ending the session."""
    sources = [str(small_bag(tmp_path, c, f"{c}.bag")) for c in (None, "bz2", "lz4")]
    done = subprocess.run(
        [sys.executable, "-c", FUZZ, DIGESTS["tactile"][0], DIGESTS["grasp_state"][0], *sources],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    counts = json.loads(done.stdout)
    assert counts["read"] + counts["BagFormatError"] == 1200
    assert counts["BagFormatError"] > 300


MEMORY = """
import re, sys
from tactile_grasp_controller import _bag_columns

reader = _bag_columns.Reader(sys.argv[1], {"joint_states": "/joint_states"}, [],
                             batch_messages=2000)
n = 0
while (batch := reader.next_batch()) is not None:
    n += len(batch["joint_states"]["t"])
# VmHWM, not ru_maxrss: that one keeps the high-water mark of the process before exec (pytest).
peak = re.search(r"VmHWM:\\s*(\\d+) kB", open("/proc/self/status").read()).group(1)
print(n, peak)
"""


def test_memory_does_not_grow_with_the_bag(tmp_path):
    """Peak RSS reading 300,000 messages is that of reading 20,000 (an index held in memory,
    as rosbag::Bag keeps one, would add some 64 bytes a message: 18 MB)."""
    data = STORE.serialize_ros1(joint_state(EPOCH, FINGERS, [1, 2]), TYPE["joint_states"])
    peaks = {}
    for n in (20_000, 300_000):
        bag = Bag(tmp_path / f"{n}.bag")
        connection = bag.connection(TOPIC["joint_states"], TYPE["joint_states"])
        for k in range(n):
            bag.writer.write(connection, EPOCH + k * 100_000, data)
        path = bag.close()
        done = subprocess.run(
            [sys.executable, "-c", MEMORY, str(path)], capture_output=True, text=True, check=True
        )
        count, peak_kb = map(int, done.stdout.split())
        assert count == n
        peaks[n] = peak_kb
    assert peaks[300_000] - peaks[20_000] < 4_000, peaks
