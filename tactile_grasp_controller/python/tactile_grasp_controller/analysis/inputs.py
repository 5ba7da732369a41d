"""What `tactile-grasp analyze` was given, as recordings: bag files from files and folders, and
the parts of a recording split by `rosbag record --split` joined into one.

rosbag names the parts PREFIX_DATE_N.bag (DATE, YYYY-MM-DD-HH-MM-SS, is the time each part was
opened, so it differs between parts) or, with -O, PREFIX_N.bag. Parts with the same PREFIX in
one folder are one recording when their numbers follow each other and each begins where the
one before ended (within MAX_GAP of bag time): `trial_1.bag` and `trial_2.bag` recorded
minutes apart stay two recordings.
"""

from __future__ import annotations

import functools
import itertools
import re
from collections.abc import Sequence
from pathlib import Path

from tactile_grasp_controller.analysis import column_batches

DATED = re.compile(  # rosbag record [-o PREFIX] --split: [PREFIX_]DATE_N.bag
    r"^(?:(?P<prefix>.*)_)?(?P<date>\d{4}-\d{2}-\d{2}-\d{2}-\d{2}-\d{2})_(?P<number>\d+)"
    r"\.bag(?:\.active)?$"
)
NUMBERED = re.compile(r"^(?P<prefix>.+)_(?P<number>\d+)\.bag(?:\.active)?$")  # -O PREFIX
# s of bag time from the last message of a part to the first of the next: a split part goes
# on at once (a message interval), separate trials recorded back to back do not.
MAX_GAP = 0.5


def _is_dir(path: Path) -> bool:
    try:
        return path.is_dir()
    except OSError:  # a name too long, a loop of links: the reader names it
        return False


def is_file(path: Path) -> bool:
    try:
        return path.is_file()
    except OSError:
        return False


def split_name(path: Path) -> tuple[str, str, int] | None:
    """(prefix, date or "", part number) of a name rosbag gives the parts of a split recording
    (the last part still .bag.active if the recording was killed), else None."""
    match = DATED.match(path.name) or NUMBERED.match(path.name)
    if match is None:
        return None
    groups = match.groupdict()
    return groups["prefix"] or "", groups.get("date") or "", int(groups["number"])


def is_split_part(path: Path) -> bool:
    return split_name(path) is not None


def expand_inputs(paths: Sequence[Path]) -> tuple[list[Path], list[str]]:
    """Bag files from files and folders, and one line for each input that is not one: a
    folder without bags, a ROS 2 bag (its folder, .db3 or .mcap), an unfinished .bag.active."""
    bags, errors = [], []
    for path in map(Path, paths):
        if not _is_dir(path):
            bags.append(path)  # the reader names whatever is wrong with it
            continue
        if (path / "metadata.yaml").exists():
            errors.append(f"{path}: a ROS 2 bag: not supported (record with ROS 1's rosbag)")
            continue
        found = sorted(path.glob("*.bag"))
        others = sorted(
            p for pattern in ("*.bag.active", "*.db3", "*.mcap") for p in path.glob(pattern)
        )
        others += sorted(p for p in path.iterdir() if p.is_dir() and (p / "metadata.yaml").exists())
        bags += found + others  # the others are reported by the reader, one line each
        if not found and not others:
            errors.append(f"{path}: no bags in it (*.bag)")
    return bags, errors


def recordings(bags: Sequence[Path]) -> tuple[list[list[Path]], list[str]]:
    """The bags as recordings, in the order given (a split recording where its first part
    is), and one warning line for each part found missing between two given ones."""
    out: list[list[Path]] = []
    warnings: list[str] = []
    groups: dict[tuple[Path, str], list[tuple[str, int, Path]]] = {}
    places: list[tuple[Path, str] | Path] = []
    for bag in bags:
        name = split_name(bag)
        if name and is_file(bag):
            key = (bag.parent, name[0])
            if key not in groups:
                groups[key] = []
                places.append(key)
            groups[key].append((name[1], name[2], bag))  # in time: by date, then number
        else:
            places.append(bag)
    time_range = functools.cache(column_batches.time_range)  # each bag's opened once

    def gap(before: Path, after: Path) -> float | None:
        """s of bag time from the end of one part to the beginning of the next, if known."""
        first, second = time_range(before), time_range(after)
        return None if first is None or second is None else (second[0] - first[1]) * 1e-9

    for place in places:
        if isinstance(place, Path):
            out.append([place])
            continue
        parts = sorted(groups[place])
        current = [parts[0][2]]
        for (dated, n_before, before), (_, n, bag) in itertools.pairwise(parts):
            between = gap(before, bag)
            if n == n_before + 1 and between is not None and 0 <= between <= MAX_GAP:
                current.append(bag)
                continue
            if n > n_before + 1 and dated and between is not None and between >= 0:
                missing = ", ".join(str(k) for k in range(n_before + 1, n))
                warnings.append(
                    f"{before} and {bag}: part {missing} of the split recording is missing; "
                    "analysed as separate recordings"
                )
            out.append(current)
            current = [bag]
        out.append(current)
    return out, warnings
