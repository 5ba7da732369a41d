"""`tactile-grasp analyze`: bags in, per-grasp metrics, group tables and figures out. A bag
that cannot be analysed is reported in one line and skipped; the others go on.

Bags, and the parts of a long bag (split at goals), are analysed by one process per core;
each holds one grasp at a time, so memory does not grow with the length of a recording.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from tactile_grasp_controller.analysis import figures, grasp_metrics, tables
from tactile_grasp_controller.analysis.recording import (
    DEFAULT_TOPICS,
    WHOLE,
    BagError,
    Part,
    TopicNames,
    goal_times,
    read_grasps,
)

SPLIT_BYTES = 50e6  # bags larger than this are split at goals across the workers


@dataclass
class Analysis:
    metrics: list[grasp_metrics.GraspMetrics] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)  # one line per bad bag
    figures: list[Path] = field(default_factory=list)
    report: Path | None = None


@dataclass
class _Settings:
    topics: TopicNames
    threshold: float
    goal: float | None
    fmt: str
    folder: Path
    grasp_figures: bool


@dataclass
class _PartResult:
    metrics: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    traces: list = field(default_factory=list)  # (index into metrics, t, mean force)
    error: str | None = None


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _analyze_part(bag: Path, part: Part, settings: _Settings) -> _PartResult:
    result = _PartResult()
    try:
        for grasp in read_grasps(bag, settings.topics, part):
            e, m = grasp_metrics.measure(grasp, settings.threshold, settings.goal)
            result.metrics.append(m)
            if not m.contact:
                continue
            if settings.grasp_figures:
                name = f"{_safe(bag.name.removesuffix('.bag'))}_grasp{grasp.index}.{settings.fmt}"
                result.figures.append(
                    figures.figure_grasp(
                        grasp, e, settings.folder / name, settings.threshold, settings.goal
                    )
                )
            if grasp.tactile.size:
                t, f = figures.thin(grasp.tactile_t, grasp.tactile.mean(axis=1))
                result.traces.append((len(result.metrics) - 1, t, f))
    except BagError as error:
        result.error = str(error)
    return result


def _is_long(bag: Path) -> bool:
    return bag.is_file() and bag.stat().st_size >= SPLIT_BYTES


def _parts(bag: Path, topics: TopicNames, workers: int, pool=None) -> list[Part]:
    """The whole bag, or for a long one about two parts per worker, split at goals. The goals
    are listed in `pool` when given, so that this process never holds the bag's index."""
    if workers < 2 or not _is_long(bag):
        return [WHOLE]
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
            start=None if i == 0 else times[first],
            stop=times[firsts[i + 1]] if i + 1 < count else None,
            first_index=first,
        )
        for i, first in enumerate(firsts)
    ]


def analyze(
    bags: Iterable[Path],
    out: Path,
    topics: TopicNames = DEFAULT_TOPICS,
    threshold: float = grasp_metrics.NOISE_THRESHOLD,
    goal: float | None = None,
    fmt: str = "png",
    group_pattern: str | None = None,
    grasp_figures: bool = True,
    on_bag: Callable[[Path], None] | None = None,
    workers: int | None = None,
) -> Analysis:
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    settings = _Settings(topics, threshold, goal, fmt, out / "figures", grasp_figures)
    workers = workers or os.cpu_count() or 1
    bags = [Path(b) for b in bags]
    parallel = workers > 1 and (len(bags) > 1 or any(_is_long(b) for b in bags))
    pool = ProcessPoolExecutor(max_workers=workers) if parallel else None
    jobs = [(bag, part) for bag in bags for part in _parts(bag, topics, workers, pool)]
    remaining = {bag: sum(1 for b, _ in jobs if b == bag) for bag in bags}

    def done(bag):
        remaining[bag] -= 1
        if on_bag and remaining[bag] == 0:
            on_bag(bag)

    if pool is not None:
        with pool:
            futures = [pool.submit(_analyze_part, bag, part, settings) for bag, part in jobs]
            results = []
            for (bag, _), future in zip(jobs, futures, strict=True):
                results.append(future.result())
                done(bag)
    else:
        results = []
        for bag, part in jobs:
            results.append(_analyze_part(bag, part, settings))
            done(bag)

    result = Analysis()
    key = tables.grouper(group_pattern)
    traces: dict[str, list] = {}
    failed = set()
    for (bag, _), part in zip(jobs, results, strict=True):
        for index, t, f in part.traces:
            traces.setdefault(key(part.metrics[index]), []).append((t, f))
        result.metrics += part.metrics
        result.figures += part.figures
        if part.error and bag not in failed:
            failed.add(bag)
            result.errors.append(part.error)
    return _write_report(result, out, traces, threshold, fmt, key)


def _write_report(result: Analysis, out: Path, traces, threshold, fmt, key) -> Analysis:
    summary = tables.summary(result.metrics, key)
    columns = tables.used_columns(result.metrics)
    tables.write_grasps_csv(result.metrics, out / "grasps.csv")
    tables.write_summary_csv(summary, out / "summary.csv")
    parts = ["# Grasp analysis", ""]
    parts += [
        f"{len(result.metrics)} grasps from the bags; groups: mean ± std over the "
        f"grasps with contact. f_theta {threshold:g} N.",
        "",
    ]
    parts += [tables.summary_markdown(summary, columns), ""]
    if traces:
        comparison = figures.figure_comparison(
            traces, out / "figures" / f"comparison.{fmt}", threshold
        )
        result.figures.append(comparison)
        parts += [f"![comparison]({comparison.relative_to(out)})", ""]
    without = [m for m in result.metrics if not m.contact]
    if without:
        parts += [
            "Grasps without contact (releases, empty closes): "
            + ", ".join(f"{Path(m.bag).name}#{m.grasp}" for m in without),
            "",
        ]
    if result.errors:
        parts += ["## Bags that could not be analysed", ""] + [f"- {e}" for e in result.errors]
    result.report = out / "analysis.md"
    result.report.write_text("\n".join(parts) + "\n")
    return result
