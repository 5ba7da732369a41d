"""`tactile-grasp analyze`: bags in, per-grasp metrics, group tables and figures out. A bag
that cannot be analysed is reported in one line and skipped; the others go on."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from tactile_grasp_controller.analysis import figures, grasp_metrics, tables
from tactile_grasp_controller.analysis.recording import (
    DEFAULT_TOPICS,
    BagError,
    TopicNames,
    read_grasps,
)


@dataclass
class Analysis:
    metrics: list[grasp_metrics.GraspMetrics] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)  # one line per bad bag
    figures: list[Path] = field(default_factory=list)
    report: Path | None = None


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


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
) -> Analysis:
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    result = Analysis()
    key = tables.grouper(group_pattern)
    traces: dict[str, list] = {}
    for bag in bags:
        bag = Path(bag)
        try:
            for grasp in read_grasps(bag, topics):
                e, m = grasp_metrics.measure(grasp, threshold, goal)
                result.metrics.append(m)
                if not m.contact:
                    continue
                if grasp_figures:
                    name = f"{_safe(bag.name.removesuffix('.bag'))}_grasp{grasp.index}.{fmt}"
                    result.figures.append(
                        figures.figure_grasp(grasp, e, out / "figures" / name, threshold, goal)
                    )
                if grasp.tactile.size:
                    traces.setdefault(key(m), []).append(
                        figures.thin(grasp.tactile_t, grasp.tactile.mean(axis=1))
                    )
        except BagError as error:
            result.errors.append(str(error))
        if on_bag:
            on_bag(bag)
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
