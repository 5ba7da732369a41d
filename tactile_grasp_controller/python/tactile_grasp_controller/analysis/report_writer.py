"""The files of an analysis: analysis.md (the group table, the comparison figure, the grasps
cut short and the inputs that could not be analysed), grasps.csv, segments.csv, summary.csv."""

from __future__ import annotations

from pathlib import Path

from tactile_grasp_controller.analysis import figures, grasp_metrics, tables


def write(result, out: Path, traces, settings, key):
    """Writes the Analysis `result` into `out` and returns it with its report and figures."""
    summary = tables.summary(result.metrics, key)
    columns = tables.used_columns(result.metrics)
    tables.write_grasps_csv(result.metrics, out / "grasps.csv")
    tables.write_rows_csv(
        result.segments,
        out / "segments.csv",
        list(grasp_metrics.SegmentMeasures.__dataclass_fields__),
    )
    tables.write_summary_csv(summary, out / "summary.csv")
    parts = ["# Grasp analysis", ""]
    window = ""
    if settings.window is not None:
        lo, hi = settings.window
        window = f" Window: {lo or 0:g} s to {'the end' if hi is None else f'{hi:g} s'}."
    parts += [
        f"{len(result.metrics)} grasps analysed; groups: mean ± std over the grasps with "
        f"contact (n where a measure is missing from some). f_theta {settings.threshold:g} N."
        + window,
        "",
    ]
    parts += [tables.summary_markdown(summary, columns), ""]
    if traces:
        comparison = figures.save(
            figures.figure_comparison(traces, settings.threshold),
            out / "figures" / f"comparison.{settings.fmt}",
        )
        result.figures.append(comparison)
        parts += [f"![comparison]({comparison.relative_to(out)})", ""]
    never_active = [m for m in result.metrics if m.status in ("rejected", "recalled")]
    if never_active:
        parts += [
            "Goals that never became active: "
            + ", ".join(f"{m.bag}#{m.grasp} ({m.status})" for m in never_active),
            "",
        ]
    without = [m for m in result.metrics if not m.contact and m not in never_active]
    if without:
        parts += [
            "Grasps without contact (releases, empty closes): "
            + ", ".join(f"{m.bag}#{m.grasp} ({m.status})" for m in without),
            "",
        ]
    if result.warnings:
        parts += ["## Warnings", ""] + [f"- {w}" for w in result.warnings] + [""]
    if result.errors:
        parts += ["## Inputs that could not be analysed", ""] + [f"- {e}" for e in result.errors]
    result.report = out / "analysis.md"
    result.report.write_text("\n".join(parts).rstrip("\n") + "\n")
    return result
