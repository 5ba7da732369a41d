"""`tactile-grasp analyze`: bags in, per-grasp metrics, group tables and figures out. A bag
that cannot be analysed is reported in one line and contributes nothing; the others go on.

Recordings (a bag, or the parts of one split by `rosbag record --split` given together) are
analysed by one process per core; each holds one grasp at a time, so memory does not grow with
the length of a recording. Without the compiled reader, a long bag is also split at goals
across the workers.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tactile_grasp_controller.analysis import (
    column_batches,
    figures,
    grasp_metrics,
    inputs,
    report_writer,
    series,
    tables,
)
from tactile_grasp_controller.analysis.joint_map import NO_JOINT_MAP, JointMap
from tactile_grasp_controller.analysis.recording import (
    DEFAULT_TOPICS,
    WHOLE,
    BagError,
    Part,
    TopicNames,
    goal_times,
    read_grasps,
)

SPLIT_BYTES = 50e6  # without the compiled reader, bags larger than this are split at goals


class AnalysisError(RuntimeError):
    """Nothing can be analysed (the output folder, no bags): one line."""


@dataclass
class Analysis:
    metrics: list[grasp_metrics.GraspMetrics] = field(default_factory=list)
    segments: list[grasp_metrics.SegmentMeasures] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)  # one line per bad bag
    warnings: list[str] = field(default_factory=list)  # one line per grasp cut short
    figures: list[Path] = field(default_factory=list)
    series: list[Path] = field(default_factory=list)
    report: Path | None = None


@dataclass
class Settings:
    topics: TopicNames = DEFAULT_TOPICS
    threshold: float = grasp_metrics.NOISE_THRESHOLD
    goal: float | None = None
    fmt: str = "png"
    grasp_figures: bool = True
    window: tuple[float | None, float | None] | None = None
    joints: JointMap = NO_JOINT_MAP
    joint_kinds: dict[str, str] | None = None
    export: bool = False
    compiled: bool | None = None  # the bag reader: None, the compiled one where it was built


@dataclass
class _PartResult:
    metrics: list = field(default_factory=list)
    segments: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    series: list = field(default_factory=list)
    traces: list = field(default_factory=list)  # (index into metrics, t, mean force)
    warnings: list = field(default_factory=list)
    error: str | None = None


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _cut_warnings(bags: list[Path], grasp) -> list[str]:
    """A grasp the recording's end cut short; streams before the first goal, the rest of a
    grasp begun in an earlier part of a split recording; a controlled joint never recorded."""
    name = " + ".join(str(b) for b in bags)
    out = []
    if grasp.ended_by == "end of bag":
        hint = ""
        if inputs.is_split_part(bags[-1]):
            hint = "; the next part of a split recording? give all its parts together"
        out.append(
            f"{name}: grasp {grasp.index} cut by the end of the recording ({grasp.status}){hint}"
        )
    part = inputs.split_name(bags[0])
    if grasp.unclaimed_before > 0 and part is not None and part[2] > 0:
        out.append(
            f"{name}: {grasp.unclaimed_before:.2f} s recorded before its first goal, not "
            "analysed: the rest of a grasp from the previous part of a split recording? give "
            "all its parts together"
        )
    if (
        grasp.tactile_t is not None
        and grasp.tactile_t.size
        and not np.isfinite(grasp.tactile).any()
    ):
        out.append(
            f"{name}: grasp {grasp.index}: {grasp.tactile_t.size} force samples name none of "
            f"the sensors ({', '.join(grasp.sensors) or 'none named'}): not used"
        )
    if grasp.tactile_at_bag_time:
        out.append(
            f"{name}: grasp {grasp.index}: the tactile stamps are "
            f"{grasp.tactile_clock_offset:+.1f} s from the recording's clock (clocks not "
            "synchronised?): forces placed at their bag time"
        )
    if grasp.joint_t is not None and grasp.joint_t.size:
        for k, joint in enumerate(grasp.joints):
            if not np.isfinite(grasp.joint_position[:, k]).any():
                out.append(
                    f"{name}: grasp {grasp.index}: joint {joint} is never in the joint "
                    "states (a misspelt --joints?)"
                )
    return out


_PER_GRASP = re.compile(r"^(?P<where>.*?): grasp (?P<n>\d+): (?P<what>.*)$")


def collapse(warnings: list[str]) -> list[str]:
    """The same warning about several grasps of one recording as one line."""
    out: list[str] = []
    grasps: dict[tuple[str, str], list[str]] = {}
    for line in warnings:
        match = _PER_GRASP.match(line)
        if match is None:
            out.append(line)
            continue
        key = (match["where"], match["what"])
        if key not in grasps:
            grasps[key] = []
            out.append(key)
        grasps[key].append(match["n"])
    return [
        line
        if isinstance(line, str)
        else f"{line[0]}: grasp{'s' if len(grasps[line]) > 1 else ''} "
        f"{', '.join(grasps[line])}: {line[1]}"
        for line in out
    ]


def file_stems(runs: list[list[Path]]) -> list[str]:
    """A name per recording for its files: the bag's, with its folder's where two recordings
    share a name (per-condition folders each with trial_1.bag), numbered if still shared."""
    names = [_safe(r[0].name.removesuffix(".bag")) for r in runs]
    stems = [
        _safe(f"{r[0].parent.name}_{n}") if names.count(n) > 1 else n
        for r, n in zip(runs, names, strict=True)
    ]
    return [f"{s}_{k}" if stems.count(s) > 1 else s for k, s in enumerate(stems)]


def _analyze_part(
    bags: list[Path], part: Part, settings: Settings, folder: Path, name: str | None = None
) -> _PartResult:
    result = _PartResult()
    try:
        for grasp in read_grasps(bags, settings.topics, part, settings.joints, settings.compiled):
            e, m = grasp_metrics.measure(grasp, settings.threshold, settings.goal, settings.window)
            _, grasp = grasp_metrics.windowed(grasp, settings.window)  # what was measured
            result.metrics.append(m)
            result.segments += grasp_metrics.segment_measures(grasp, e, settings.goal)
            result.warnings += _cut_warnings(bags, grasp)
            stem = f"{name or _safe(bags[0].name.removesuffix('.bag'))}_grasp{grasp.index}"
            if settings.export:
                result.series += series.export(grasp, folder / "series", stem)
            if not m.contact:
                continue
            if settings.grasp_figures:
                fig = figures.figure_grasp(
                    grasp,
                    e,
                    settings.threshold,
                    settings.goal,
                    joint_kinds=settings.joint_kinds,
                )
                path = folder / "figures" / f"{stem}.{settings.fmt}"
                result.figures.append(figures.save(fig, path))
            if grasp.tactile.size:
                during = (grasp.tactile_t >= 0.0) & (grasp.tactile_t <= grasp.end)
                t, f = figures.thin(grasp.tactile_t[during], grasp.tactile[during].mean(axis=1))
                result.traces.append((len(result.metrics) - 1, t, f))
    except BagError as error:
        result.error = str(error)
    return result


def _is_long(bag: Path) -> bool:
    return inputs.is_file(bag) and bag.stat().st_size >= SPLIT_BYTES


def _parts(
    recording: list[Path],
    topics: TopicNames,
    workers: int,
    pool=None,
    compiled: bool | None = None,
) -> list[Part]:
    """The whole recording, or, for one long bag read without the compiled reader, about two
    parts per worker split at goals (listed in `pool` when given, so that this process never
    holds the bag's index)."""
    if (
        workers < 2
        or len(recording) != 1
        or not _is_long(recording[0])
        or (column_batches.compiled_reader_available() if compiled is None else compiled)
    ):
        return [WHOLE]
    bag = recording[0]
    try:
        times = pool.submit(goal_times, bag, topics).result() if pool else goal_times(bag, topics)
    except BagError:
        return [WHOLE]  # the whole-bag read reports it
    count = min(2 * workers, len(times))
    if count < 2:
        return [WHOLE]
    firsts = [round(i * len(times) / count) for i in range(count)]
    return [
        Part(
            start=None if i == 0 else times[first][0],
            stop=times[firsts[i + 1]][0] if i + 1 < count else None,
            first_index=0 if i == 0 else times[first][1],
        )
        for i, first in enumerate(firsts)
    ]


def prepare_output(out: Path) -> Path:
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise AnalysisError(f"--out {out}: a file, not a folder")
    try:
        (out / "figures").mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise AnalysisError(f"--out {out}: {error.strerror or error}") from error
    return out


def analyze(
    bags: Iterable[Path],
    out: Path,
    settings: Settings | None = None,
    group_pattern: str | None = None,
    on_bag: Callable[[Path], None] | None = None,
    workers: int | None = None,
    errors: Sequence[str] = (),
) -> Analysis:
    """Analyses the bags into `out` (analysis.md, grasps.csv, segments.csv, summary.csv,
    figures/, series/ with `settings.export`). `errors`: lines about inputs already found
    bad (they go into the report). Raises AnalysisError when `out` cannot be written."""
    settings = settings or Settings()
    out = prepare_output(out)
    workers = workers or os.cpu_count() or 1
    runs, split_warnings = inputs.recordings([Path(b) for b in bags])
    long = any(_is_long(b) for r in runs for b in r)
    compiled = settings.compiled is not False and column_batches.compiled_reader_available()
    parallel = workers > 1 and (len(runs) > 1 or (long and not compiled))
    pool = ProcessPoolExecutor(max_workers=workers) if parallel else None
    jobs = [(r, part) for r in runs for part in _parts(r, settings.topics, workers, pool, compiled)]
    remaining = {tuple(r): sum(1 for j, _ in jobs if j == r) for r in runs}
    stems = dict(zip(map(tuple, runs), file_stems(runs), strict=True))

    def done(recording):
        remaining[tuple(recording)] -= 1
        if on_bag and remaining[tuple(recording)] == 0:
            for bag in recording:
                on_bag(bag)

    if pool is not None:
        with pool:
            futures = [
                pool.submit(_analyze_part, r, p, settings, out, stems[tuple(r)]) for r, p in jobs
            ]
            results = []
            for (r, _), future in zip(jobs, futures, strict=True):
                results.append(future.result())
                done(r)
    else:
        results = []
        for r, part in jobs:
            results.append(_analyze_part(r, part, settings, out, stems[tuple(r)]))
            done(r)

    result = Analysis(errors=list(errors), warnings=split_warnings)
    failed = {tuple(r) for (r, _), part in zip(jobs, results, strict=True) if part.error}
    key = tables.grouper(group_pattern)
    traces: dict[str, list] = {}
    reported = set()
    for (r, _), part in zip(jobs, results, strict=True):
        if tuple(r) in failed:  # nothing of a bad bag in the tables, nor its files
            for path in part.figures + part.series:
                path.unlink(missing_ok=True)
            if part.error and tuple(r) not in reported:
                reported.add(tuple(r))
                result.errors.append(part.error)
            continue
        for index, t, f in part.traces:
            traces.setdefault(key(part.metrics[index]), []).append((t, f))
        result.metrics += part.metrics
        result.segments += part.segments
        result.figures += part.figures
        result.series += part.series
        result.warnings += part.warnings
    result.warnings = collapse(result.warnings)
    return report_writer.write(result, out, traces, settings, key)
