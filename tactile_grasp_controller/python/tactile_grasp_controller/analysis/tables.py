"""Per-grasp rows and per-group summaries (mean +- std, like the paper's Table II), as
markdown and CSV."""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import fields
from pathlib import Path

import numpy as np

from tactile_grasp_controller.analysis.grasp_metrics import GraspMetrics

# (field, heading, scale into the heading's unit, digits)
COLUMNS = (
    ("time_to_first_contact", "first contact [s]", 1.0, 2),
    ("travel_after_first_contact", "travel after 1st contact [mm]", 1e3, 1),
    ("object_displacement", "object displacement [mm]", 1e3, 1),
    ("rest_diameter", "diameter at rest [mm]", 1e3, 1),
    ("held_diameter", "held diameter [mm]", 1e3, 1),
    ("peak_force", "peak force [N]", 1.0, 2),
    ("overshoot", "overshoot [%]", 100.0, 1),
    ("rise_time", "rise 10-90 % [s]", 1.0, 2),
    ("settling_time", "settling 5 % [s]", 1.0, 2),
    ("steady_error_mean", "steady error [N]", 1.0, 3),
    ("steady_error_std", "steady error std [N]", 1.0, 3),
    ("step_overshoot", "goal step overshoot [%]", 100.0, 1),
    ("step_settling", "goal step settling [s]", 1.0, 2),
)

SUFFIX = re.compile(r"[_-](seed|trial|run)\d+$")


def grouper(pattern: str | None = None) -> Callable[[GraspMetrics], str]:
    """The group of a grasp: `pattern`'s first group (or whole match) in the bag's name, or
    by default the name without a trailing _seedN/_trialN/_runN, with the controller."""
    regex = re.compile(pattern) if pattern else None

    def key(m: GraspMetrics) -> str:
        stem = Path(m.bag).name.removesuffix(".bag")
        if regex:
            match = regex.search(stem)
            name = (match.group(1) if match.groups() else match.group(0)) if match else stem
        else:
            name = SUFFIX.sub("", stem)
        return name if m.controller in name else f"{name} ({m.controller})"

    return key


def mean_std(values: Sequence[float]) -> tuple[float, float, int]:
    v = np.asarray([x for x in values if not math.isnan(x)], dtype=float)
    if not v.size:
        return math.nan, math.nan, 0
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else math.nan, int(v.size)


def used_columns(metrics: Sequence[GraspMetrics]):
    return [c for c in COLUMNS if any(not math.isnan(getattr(m, c[0])) for m in metrics)]


def summary(metrics: Sequence[GraspMetrics], key: Callable[[GraspMetrics], str]):
    """{group: {field: (mean, std, n)}} over the grasps with contact, groups in first-seen
    order, with the group's count and its grasps per result status."""
    groups: dict[str, list[GraspMetrics]] = {}
    for m in metrics:
        if m.contact:
            groups.setdefault(key(m), []).append(m)
    table = {}
    for name, items in groups.items():
        statuses: dict[str, int] = {}
        for m in items:
            statuses[m.status] = statuses.get(m.status, 0) + 1
        table[name] = {"grasps": len(items), "results": statuses} | {
            c[0]: mean_std([getattr(m, c[0]) for m in items]) for c in COLUMNS
        }
    return table


def _cell(mean: float, std: float, n: int, grasps: int, scale: float, digits: int) -> str:
    """mean ± std; one value alone without a spread; the count where it is not every grasp."""
    if n == 0:
        return ""
    text = f"{mean * scale:.{digits}f}"
    if n > 1:
        text += f" ± {std * scale:.{digits}f}"
    if n < grasps:
        text += f" (n={n})"
    return text


def results_text(results: dict[str, int]) -> str:
    return ", ".join(f"{count} {status}" for status, count in results.items())


def summary_markdown(table: dict, columns) -> str:
    if not table:
        return "No grasp with contact was analysed."
    head = "| group | grasps | results | " + " | ".join(c[1] for c in columns) + " |"
    rows = [head, "|" + " --- |" * (len(columns) + 3)]
    for name, values in table.items():
        cells = [
            _cell(*values[field], values["grasps"], scale, digits)
            for field, _, scale, digits in columns
        ]
        rows.append(
            f"| {name} | {values['grasps']} | {results_text(values['results'])} | "
            + " | ".join(cells)
            + " |"
        )
    return "\n".join(rows)


def number(value):
    """A CSV cell: floats to the microsecond, micrometre or micronewton, without the noise of
    binary fractions or of a float32 stamp (1.06, not 1.0600000000000001 or 1.0599999427)."""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(round(value, 6))
    return "" if value is None else value


def write_summary_csv(table: dict, path: Path) -> Path:
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        header = ["group", "grasps", "results"]
        for field, *_ in COLUMNS:
            header += [f"{field}_mean", f"{field}_std", f"{field}_n"]
        writer.writerow(header)
        for name, values in table.items():
            row = [name, values["grasps"], results_text(values["results"])]
            for field, *_ in COLUMNS:
                row += [number(v) for v in values[field]]
            writer.writerow(row)
    return path


def write_rows_csv(rows: Sequence, path: Path, fields: Sequence[str]) -> Path:
    """One row per item (GraspMetrics, SegmentMeasures): the header even when there is none."""
    with open(path, "w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(fields))
        writer.writeheader()
        for item in rows:
            writer.writerow({k: number(v) for k, v in item.row().items()})
    return path


def write_grasps_csv(metrics: Sequence[GraspMetrics], path: Path) -> Path:
    return write_rows_csv(metrics, path, [f.name for f in fields(GraspMetrics)])
