"""Direct decoders of the fields the analysis reads from this package's own high-rate
messages (GraspState at the control rate, TactileForces), straight from their ROS 1 bytes.

A general deserialiser builds every field of every message; at 1 kHz that is most of an
analysis's time. These read only what `recording` uses, and are used only for connections
whose definition hash is exactly the one of msg/ in this package: anything else (an older
or foreign definition) goes through rosbags' deserialiser.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import cache

from tactile_grasp_controller import messages

_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<II")


@dataclass
class Stamp:
    sec: int
    nanosec: int


@dataclass
class Header:
    stamp: Stamp


@dataclass
class GraspStateFields:
    header: Header
    sensor_names: list[str]
    contact: bytes
    goal: tuple[float, ...]
    force: tuple[float, ...]
    joint_names: list[str]
    force_closure: bool
    outcome: int


@dataclass
class TactileFields:
    header: Header
    names: list[str]
    forces: tuple[float, ...]


def _strings(raw: bytes, at: int) -> tuple[list[str], int]:
    (count,) = _U32.unpack_from(raw, at)
    at += 4
    out = []
    for _ in range(count):
        (length,) = _U32.unpack_from(raw, at)
        at += 4
        out.append(raw[at : at + length].decode())
        at += length
    return out, at


def _skip_string(raw: bytes, at: int) -> int:
    return at + 4 + _U32.unpack_from(raw, at)[0]


def _bytes(raw: bytes, at: int) -> tuple[bytes, int]:
    (n,) = _U32.unpack_from(raw, at)
    return raw[at + 4 : at + 4 + n], at + 4 + n


def _doubles(raw: bytes, at: int) -> tuple[tuple[float, ...], int]:
    (n,) = _U32.unpack_from(raw, at)
    return struct.unpack_from(f"<{n}d", raw, at + 4), at + 4 + 8 * n


def _skip_doubles(raw: bytes, at: int) -> int:
    return at + 4 + 8 * _U32.unpack_from(raw, at)[0]


def grasp_state(raw: bytes) -> GraspStateFields:
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    at = _skip_string(raw, 12)  # seq, stamp; frame_id
    names, at = _strings(raw, at)
    _, at = _bytes(raw, at)  # sensor_phase
    contact, at = _bytes(raw, at)
    _, at = _bytes(raw, at)  # stale
    force, at = _doubles(raw, at)
    goal, at = _doubles(raw, at)
    at = _skip_doubles(raw, at)  # error
    joint_names, at = _strings(raw, at)
    _, at = _bytes(raw, at)  # joint_phase
    at = _skip_doubles(raw, _skip_doubles(raw, at))  # command, delta
    force_closure = raw[at] != 0
    outcome = raw[at + 1 + 8 + 1]  # after closure_margin and closure_pending
    return GraspStateFields(
        Header(Stamp(sec, nanosec)),
        names,
        contact,
        goal,
        force,
        joint_names,
        force_closure,
        outcome,
    )


def tactile_forces(raw: bytes) -> TactileFields:
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    at = _skip_string(raw, 12)
    names, at = _strings(raw, at)
    forces, _ = _doubles(raw, at)
    return TactileFields(Header(Stamp(sec, nanosec)), names, forces)


DECODERS = {"GraspState": grasp_state, "TactileForces": tactile_forces}


@cache
def _digests() -> dict[str, str]:
    """md5 of each of this package's definitions, as ROS computes it."""
    store = messages.typestore()
    return {
        messages.own_type(name): store.generate_msgdef(messages.own_type(name), ros_version=1)[1]
        for name in DECODERS
    }


def digest(msgtype: str) -> str | None:
    """The md5 of one of this package's definitions with a direct decoder, else None."""
    return _digests().get(msgtype)


def decoder_for(msgtype: str, digest: str):
    """The direct decoder for a connection, or None when rosbags must deserialise it."""
    name = msgtype.rsplit("/", 1)[-1]
    if name in DECODERS and _digests().get(msgtype) == digest:
        return DECODERS[name]
    return None
