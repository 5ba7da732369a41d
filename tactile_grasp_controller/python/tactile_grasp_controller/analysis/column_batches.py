"""A bag (or the parts of a split recording) as batches of numpy columns, in time order.

The high-rate streams the analysis measures (joint states, the JTC state, tactile forces, the
grasp state) come as columns; goals, results and anything else as messages decoded on demand.
The compiled reader (`_bag_columns`: Debian's rosbag_storage and roscpp's serialization,
chunks streamed, only the wanted connections decoded, no index held) is used where it was
built; rosbags gives the same batches everywhere else, and for any connection whose definition
the compiled decoders do not know (an older GraspState, say).
"""

from __future__ import annotations

import contextlib
import functools
import sqlite3
import struct
import tempfile
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tactile_grasp_controller import messages
from tactile_grasp_controller.analysis import own_messages

try:  # built by CMake where Debian's rosbag_storage is installed
    from tactile_grasp_controller import _bag_columns
except ImportError:  # pragma: no cover - depends on the build
    _bag_columns = None

KINDS = ("joint_states", "controller_state", "tactile", "grasp_state")
EXPECTED_TYPE = {
    "joint_states": "sensor_msgs/msg/JointState",
    "controller_state": messages.CONTROLLER_STATE,
    "tactile": messages.own_type("TactileForces"),
    "grasp_state": messages.own_type("GraspState"),
}
# Per kind: the 2-D columns (values per name) and the 1-D ones besides t and names.
MATRIX = {
    "joint_states": ("position",),
    "controller_state": ("desired", "actual"),
    "tactile": ("force",),
    "grasp_state": ("contact", "force", "goal"),
}
VECTOR = {
    "joint_states": (),
    "controller_state": (),
    "tactile": ("stamp",),
    "grasp_state": ("stamp", "joint_names", "force_closure", "outcome"),
}
# The compiled reader's dtypes of the 1-D columns.
VECTOR_DTYPE = {
    "stamp": np.int64,
    "joint_names": np.int32,
    "force_closure": bool,
    "outcome": np.uint8,
}
BATCH_MESSAGES = 100_000


class BagError(RuntimeError):
    """A bag that cannot be analysed; str() is one line naming the bag and the reason."""


def compiled_reader_available() -> bool:
    return _bag_columns is not None


class Names:
    """Interned name lists (joint names, sensor names): columns refer to them by index."""

    def __init__(self):
        self.lists: list[tuple[str, ...]] = []
        self._index: dict[tuple[str, ...], int] = {}

    def index(self, names: Sequence[str]) -> int:
        key = tuple(names)
        found = self._index.get(key)
        if found is None:
            found = self._index[key] = len(self.lists)
            self.lists.append(key)
        return found


@dataclass
class Message:
    """A message outside the columns: decoded only when asked."""

    topic: str
    t: int  # ns, bag time
    decode: Callable[[], object]


@dataclass
class Batch:
    columns: dict[str, dict[str, np.ndarray]]
    messages: list[Message] = field(default_factory=list)


def _ros2(path: Path) -> bool:
    if path.is_dir():
        return (path / "metadata.yaml").exists() or any(path.glob("*.db3"))
    if path.suffix in (".db3", ".mcap"):
        return True
    with open(path, "rb") as stream:
        head = stream.read(16)
    return head.startswith(b"SQLite format 3") or head.startswith(b"\x89MCAP")


def check_path(path: Path) -> None:
    """A one-line BagError for what is not a finished ROS 1 bag file, before any reading."""
    if not path.exists():
        raise BagError(f"{path}: no such file")
    if _ros2(path):
        raise BagError(f"{path}: a ROS 2 bag: not supported (record with ROS 1's rosbag)")
    if path.is_dir():
        raise BagError(f"{path}: a folder, not a bag")
    if path.stat().st_size == 0:
        raise BagError(f"{path}: empty file")
    with open(path, "rb") as stream:
        head = stream.read(4096)
    if not head.startswith(b"#ROSBAG V2.0\n"):
        raise BagError(f"{path}: not a ROS 1 bag (no '#ROSBAG V2.0' line)")
    # A recording still open (or killed) has no index yet; `rosbag reindex` rewrites a
    # .bag.active in place, after which it is read like any bag.
    if path.name.endswith(".active") and not _index_pos(head):
        raise BagError(
            f"{path}: an unfinished recording (.active, not indexed): run "
            f"`rosbag reindex {path}`, then analyse it again"
        )


def _index_pos(head: bytes) -> int:
    """The file header record's index_pos (0: not indexed, or no such field)."""
    at = len(b"#ROSBAG V2.0\n")
    if len(head) < at + 4:
        return 0
    (length,) = struct.unpack_from("<I", head, at)
    fields, at = head[at + 4 : at + 4 + length], 0
    while at + 4 <= len(fields):
        (size,) = struct.unpack_from("<I", fields, at)
        field = fields[at + 4 : at + 4 + size]
        if field.startswith(b"index_pos=") and len(field) == 18:
            return struct.unpack_from("<Q", field, 10)[0]
        at += 4 + size
    return 0


def _reindex_hint(path: Path, reason: str) -> str:
    hint = ""
    if any(word in reason.lower() for word in ("index", "truncat", "chunk", "end of file")):
        hint = f"; `rosbag reindex {path}` may recover it"
    return f"{path}: cannot be read: {reason}{hint}"


class _Rows:
    """Rows of one kind, appended per message and turned into padded columns."""

    def __init__(self, kind: str):
        self.kind = kind
        self.t: list[int] = []
        self.names: list[int] = []
        self.vectors = {c: [] for c in VECTOR[kind]}
        self.matrices = {c: [] for c in MATRIX[kind]}

    def __len__(self):
        return len(self.t)

    def add(self, t: int, names: int, vectors: dict, matrices: dict) -> None:
        self.t.append(t)
        self.names.append(names)
        for c, v in vectors.items():
            self.vectors[c].append(v)
        for c, v in matrices.items():
            self.matrices[c].append(v)

    def columns(self) -> dict[str, np.ndarray]:
        out = {
            "t": np.asarray(self.t, dtype=np.int64),
            "names": np.asarray(self.names, dtype=np.int32),
        }
        for c, v in self.vectors.items():
            out[c] = np.asarray(v, dtype=VECTOR_DTYPE[c])
        for c, rows in self.matrices.items():
            width = max((len(r) for r in rows), default=0)
            matrix = np.full((len(rows), width), np.nan)
            for i, r in enumerate(rows):
                matrix[i, : len(r)] = r
            out[c] = matrix
        if "contact" in out:
            out["contact"] = np.nan_to_num(out["contact"]) > 0.5
        return out


def _stamp_ns(stamp) -> int:
    if hasattr(stamp, "nanosec"):
        return int(stamp.sec) * 10**9 + int(stamp.nanosec)
    return int(stamp.secs) * 10**9 + int(stamp.nsecs)


def _add(rows: _Rows, names: Names, t: int, msg) -> None:
    """One decoded message (rosbags, genpy or own_messages' fields) into its rows."""
    kind = rows.kind
    if kind == "joint_states":
        rows.add(t, names.index(msg.name), {}, {"position": list(msg.position)})
    elif kind == "controller_state":
        rows.add(
            t,
            names.index(msg.joint_names),
            {},
            {"desired": list(msg.desired.positions), "actual": list(msg.actual.positions)},
        )
    elif kind == "tactile":
        rows.add(
            t,
            names.index(msg.names),
            {"stamp": _stamp_ns(msg.header.stamp)},
            {"force": list(msg.forces)},
        )
    else:
        rows.add(
            t,
            names.index(msg.sensor_names),
            {
                "stamp": _stamp_ns(msg.header.stamp) if hasattr(msg, "header") else 0,
                "joint_names": names.index(getattr(msg, "joint_names", ())),
                "force_closure": int(bool(msg.force_closure)),
                "outcome": int(msg.outcome),
            },
            {
                "contact": [float(bool(c)) for c in msg.contact],
                "force": list(msg.force),
                "goal": list(msg.goal),
            },
        )


def empty_columns() -> dict[str, dict[str, np.ndarray]]:
    return {kind: _Rows(kind).columns() for kind in KINDS}


def _check_types(path: Path, connections, topics: dict[str, str]) -> None:
    """A columnar topic of another type than the analysis reads is named, not guessed at."""
    for kind, topic in topics.items():
        for topic_of, msgtype in connections:
            if topic_of == topic and msgtype != EXPECTED_TYPE[kind]:
                raise BagError(
                    f"{path}: {topic} is {msgtype}, expected {EXPECTED_TYPE[kind]} "
                    f"(another topic with --topic-{kind.replace('_', '-')}?)"
                )


def _normal_type(msgtype: str) -> str:
    package, _, name = msgtype.rpartition("/")
    return msgtype if "/msg/" in msgtype else f"{package}/msg/{name}"


# ---- rosbags: every machine -------------------------------------------------------------------


@contextlib.contextmanager
def _as_bag(path: Path):
    """The path under a .bag name (rosbags knows a bag by its suffix; a reindexed recording
    keeps its .bag.active)."""
    if path.suffix == ".bag":
        yield path
        return
    with tempfile.TemporaryDirectory() as folder:
        link = Path(folder) / (path.name + ".bag")
        link.symlink_to(path.resolve())
        yield link


def _rosbags_batches(
    path: Path,
    topics: dict[str, str],
    others: Sequence[str],
    names: Names,
    start: int | None,
    stop: int | None,
    batch_messages: int,
) -> Iterator[Batch]:
    from rosbags.highlevel import AnyReader

    with (
        _as_bag(path) as named,
        AnyReader([named], default_typestore=messages.typestore()) as reader,
    ):
        _check_types(path, [(c.topic, c.msgtype) for c in reader.connections], topics)
        kind_of = {topic: kind for kind, topic in topics.items()}
        wanted = [c for c in reader.connections if c.topic in kind_of or c.topic in others]
        decode = {}
        for c in wanted:
            direct = own_messages.decoder_for(c.msgtype, c.digest) if c.topic in kind_of else None

            def deserialize(raw, msgtype=c.msgtype):
                return reader.deserialize(raw, msgtype)

            decode[c.id] = direct or deserialize
        rows = {kind: _Rows(kind) for kind in KINDS}
        batch = Batch({})
        count = 0
        for c, t, raw in reader.messages(connections=wanted, start=start, stop=stop):
            kind = kind_of.get(c.topic)
            if kind is None:
                batch.messages.append(Message(c.topic, t, lambda f=decode[c.id], r=raw: f(r)))
            else:
                _add(rows[kind], names, t, decode[c.id](raw))
            count += 1
            if count >= batch_messages:
                batch.columns = {kind: r.columns() for kind, r in rows.items()}
                yield batch
                rows = {kind: _Rows(kind) for kind in KINDS}
                batch, count = Batch({}), 0
        batch.columns = {kind: r.columns() for kind, r in rows.items()}
        yield batch


# ---- the compiled reader ----------------------------------------------------------------------


def _typestore_for(connections):
    """Noetic's and this package's types plus every other type the bag defines."""
    from rosbags.typesys import get_types_from_msg, get_typestore

    store = messages.typestore()
    missing = {}
    for c in connections:
        msgtype = _normal_type(c["type"])
        if msgtype not in store.fielddefs:
            try:
                missing.update(get_types_from_msg(c["message_definition"], msgtype))
            except Exception:  # a definition rosbags cannot parse: never decoded
                continue
    if missing:
        from rosbags.typesys import Stores

        store = get_typestore(Stores.ROS1_NOETIC)
        store.register(dict(messages.typestore().fielddefs))
        store.register(missing)
    return store


def _compiled_batches(
    path: Path,
    topics: dict[str, str],
    others: Sequence[str],
    names: Names,
    start: int | None,
    stop: int | None,
    batch_messages: int,
) -> Iterator[Batch]:
    digests = {
        kind: [own_messages.digest(EXPECTED_TYPE[kind])]
        for kind in ("tactile", "grasp_state")
        if own_messages.digest(EXPECTED_TYPE[kind])
    }
    try:
        reader = _bag_columns.Reader(
            str(path), topics, list(others), digests, start, stop, batch_messages
        )
    except _bag_columns.BagFormatError as error:
        raise BagError(_reindex_hint(path, str(error))) from error
    connections = {c["id"]: c for c in reader.connections}
    _check_types(
        path, [(c["topic"], _normal_type(c["type"])) for c in connections.values()], topics
    )
    kind_of = {topic: kind for kind, topic in topics.items()}
    store = None
    decoders = {}

    def decoder(cid):
        nonlocal store
        if cid not in decoders:
            c = connections[cid]
            msgtype = _normal_type(c["type"])
            direct = own_messages.decoder_for(msgtype, c["md5sum"])
            if direct is None:
                store = store or _typestore_for(connections.values())

                def direct(raw, msgtype=msgtype):
                    return store.deserialize_ros1(raw, msgtype)

            decoders[cid] = direct
        return decoders[cid]

    while True:
        try:
            raw_batch = reader.next_batch()
        except _bag_columns.BagFormatError as error:
            raise BagError(_reindex_hint(path, str(error))) from error
        if raw_batch is None:
            return
        # The reader's name indices into this run's interned lists.
        lookup = np.asarray([names.index(n) for n in reader.name_sets] or [0], dtype=np.int32)
        columns = {}
        late = {kind: _Rows(kind) for kind in KINDS}  # definitions the reader left to rosbags
        for kind in KINDS:
            cols = dict(raw_batch[kind])
            if cols["t"].size:
                cols["names"] = lookup[cols["names"]]
                if "joint_names" in cols:
                    cols["joint_names"] = lookup[cols["joint_names"]]
            columns[kind] = cols
        batch = Batch(columns)
        for cid, t, data in raw_batch["raw"]:
            topic = connections[cid]["topic"]
            kind = kind_of.get(topic)
            if kind is not None:
                _add(late[kind], names, t, decoder(cid)(data))
            else:
                batch.messages.append(Message(topic, t, functools.partial(decoder(cid), data)))
        for kind, rows in late.items():
            if len(rows):
                batch.columns[kind] = merge_columns([batch.columns[kind], rows.columns()])
        yield batch


def merge_columns(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Columns of one kind from several slices, in time order, matrices padded with NaN."""
    parts = [p for p in parts if p["t"].size] or parts[:1]
    if len(parts) == 1:
        return parts[0]
    out = {}
    for c in parts[0]:
        arrays = [p[c] for p in parts]
        if arrays[0].ndim == 2:
            width = max(a.shape[1] for a in arrays)
            fill = False if arrays[0].dtype == bool else np.nan
            arrays = [
                np.pad(a, ((0, 0), (0, width - a.shape[1])), constant_values=fill) for a in arrays
            ]
        out[c] = np.concatenate(arrays)
    order = np.argsort(out["t"], kind="stable")
    if np.any(np.diff(order) < 0):
        out = {c: a[order] for c, a in out.items()}
    return out


def batches(
    paths: Sequence[Path],
    topics: dict[str, str],
    others: Sequence[str],
    names: Names,
    start: int | None = None,
    stop: int | None = None,
    batch_messages: int = BATCH_MESSAGES,
    compiled: bool | None = None,
) -> Iterator[Batch]:
    """The batches of one bag, or of the parts of one split recording read as one. Raises
    BagError (one line, naming the part) for anything that cannot be read."""
    use_compiled = compiled_reader_available() if compiled is None else compiled
    if use_compiled and not compiled_reader_available():
        raise RuntimeError("the compiled bag reader (_bag_columns) was not built")
    read = _compiled_batches if use_compiled else _rosbags_batches
    for path in paths:
        path = Path(path)
        try:
            check_path(path)
            yield from read(path, topics, others, names, start, stop, batch_messages)
        except (BagError, MemoryError, KeyboardInterrupt):
            raise
        except OSError as error:  # permissions, I/O errors, a name too long
            raise BagError(f"{path}: cannot be read: {error.strerror or error}") from error
        except sqlite3.DatabaseError as error:  # pragma: no cover - rosbags on a .db3
            raise BagError(f"{path}: a ROS 2 bag: not supported") from error
        except Exception as error:  # rosbags raises many kinds on corrupt data: one line each
            reason = (str(error) or type(error).__name__).splitlines()[0]
            raise BagError(_reindex_hint(path, reason)) from error


def time_range(path: Path) -> tuple[int, int] | None:
    """ns: a bag's first and last message time (None: no messages, or unreadable), from its
    chunk infos with the compiled reader (no message is read), else from rosbags' index."""
    try:
        if compiled_reader_available():
            return _bag_columns.Reader(str(path), {}, []).time_range
        from rosbags.highlevel import AnyReader

        with (
            _as_bag(Path(path)) as named,
            AnyReader([named], default_typestore=messages.typestore()) as reader,
        ):
            return (reader.start_time, reader.end_time - 1) if reader.message_count else None
    except Exception:  # the analysis of the bag itself names what is wrong with it
        return None
