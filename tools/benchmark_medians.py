"""Medians over processes of Google Benchmark's per-process median rows (stdin).

Each input line is a `..._median` row of benchmark/plugin_benchmark.cpp with the counters
p50_us, p99_us, p999_us and max_us (each the median over the process's repetitions); the
output is one row per case: the median over the processes that ran it, and their range.
"""

from __future__ import annotations

import re
import statistics
import sys

COUNTER = re.compile(r"(p50_us|p99_us|p999_us|max_us)=([0-9.]+)(k?)")


def parse(lines) -> dict[str, list[dict[str, float]]]:
    rows: dict[str, list[dict[str, float]]] = {}
    for line in lines:
        if "_median" not in line:
            continue
        name = line.split()[0].split("/iterations")[0]
        values = {k: float(v) * (1000.0 if m else 1.0) for k, v, m in COUNTER.findall(line)}
        rows.setdefault(name, []).append(values)
    return rows


def table(rows: dict[str, list[dict[str, float]]]) -> str:
    keys = ("p50_us", "p99_us", "p999_us", "max_us")
    header = "".join(f" {k:>22}" for k in ("p50", "p99", "p99.9", "max"))
    out = [f"{'case (us: median over processes [range])':34}{header}"]
    for name, runs in rows.items():
        cells = []
        for key in keys:
            xs = [r[key] for r in runs if key in r]
            cells.append(
                f"{statistics.median(xs):.2f} [{min(xs):.2f}-{max(xs):.2f}]" if xs else "-"
            )
        out.append(f"{name + f' x{len(runs)}':34}" + "".join(f" {c:>22}" for c in cells))
    return "\n".join(out)


if __name__ == "__main__":
    print(table(parse(sys.stdin)))
