"""The simulation report: markdown tables beside the paper's numbers and figures like its
Fig. 4, in an output folder."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from tactile_grasp_controller.simulation import metrics
from tactile_grasp_controller.simulation.experiments import (
    KI_VALUES,
    PAPER,
    STEP_TIME,
    ExperimentResult,
)
from tactile_grasp_controller.simulation.grasp import GraspRun

LABELS = {"baseline": "JTC (trajectory only)", "tactile": "tactile controller"}
COLORS = ("tab:blue", "tab:orange")


def _pm(values, scale: float = 1.0, digits: int = 1) -> str:
    mean, std = metrics.mean_std(np.asarray(values) * scale)
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def _event_lines(ax, run: GraspRun) -> None:
    e = metrics.events(run)
    for t, label in (
        (e.first_contact, "1st contact"),
        (e.second_contact, "2nd contact"),
        (e.end, "end"),
    ):
        if t is not None:
            ax.axvline(t, color="0.4", ls="--", lw=0.8)
            ax.text(
                t,
                1.0,
                " " + label,
                transform=ax.get_xaxis_transform(),
                fontsize=7,
                va="top",
                rotation=90,
                color="0.3",
            )


def figure_grasp(runs: dict[str, GraspRun], path: Path, title: str) -> Path:
    """The paper's Fig. 4: measured forces with f_goal and f_theta, commanded and actual joint
    positions, dashed lines at the events; one column per controller."""
    fig, axes = plt.subplots(2, len(runs), figsize=(5.5 * len(runs), 6), sharex=True, squeeze=False)
    for col, (controller, run) in enumerate(runs.items()):
        top, bottom = axes[0, col], axes[1, col]
        for f, (name, color) in enumerate(zip(("left", "right"), COLORS, strict=True)):
            top.plot(run.time, run.measured_force[:, f], color=color, lw=0.8, label=name)
            bottom.plot(
                run.time, run.position[:, f] * 1e3, color=color, lw=1.2, label=f"{name} actual"
            )
            bottom.plot(
                run.time,
                run.command[:, f] * 1e3,
                color=color,
                lw=1.0,
                ls=":",
                label=f"{name} commanded",
            )
        top.axhline(run.setup.goal_force, color="k", lw=0.8, label="f_goal")
        top.axhline(metrics.NOISE_THRESHOLD, color="r", lw=0.8, ls="-.", label="f_theta")
        top.set_title(LABELS[controller])
        top.set_ylabel("force [N]")
        bottom.set_ylabel("joint position [mm]")
        bottom.set_xlabel("time [s]")
        for ax in (top, bottom):
            _event_lines(ax, run)
            ax.grid(alpha=0.3)
        top.legend(fontsize=7, loc="center right")
        bottom.legend(fontsize=7, loc="upper right")
        if controller == "baseline":
            top.set_ylim(bottom=-0.5)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def figure_experiment3(result: ExperimentResult, path: Path) -> Path:
    """Force maintenance with Ki 3.1 and 6.2: forces, goal, pushes and object position."""
    fig, axes = plt.subplots(2, len(KI_VALUES), figsize=(11, 6), sharex=True, squeeze=False)
    for col, ki in enumerate(KI_VALUES):
        run = result.select(ki=f"ki{ki}")[0].run
        top, bottom = axes[0, col], axes[1, col]
        smooth = metrics.smoothed(run.force)
        for f, (name, color) in enumerate(zip(("left", "right"), COLORS, strict=True)):
            top.plot(run.time, smooth[:, f], color=color, lw=1.0, label=f"{name} (50 ms mean)")
        top.plot(run.time, run.goal[:, 0], color="k", lw=0.8, label="f_goal")
        top.plot(run.time, run.external_force, color="0.5", lw=0.8, label="push on object")
        top.set_title(f"Ki = {ki}")
        top.set_ylabel("force [N]")
        top.legend(fontsize=7)
        bottom.plot(run.time, (run.object_position - run.object_position[0]) * 1e3, color="k")
        bottom.set_ylabel("object displacement [mm]")
        bottom.set_xlabel("time [s]")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def experiment1_table(result: ExperimentResult) -> tuple[str, dict]:
    paper = PAPER["experiment1"]
    rows = [
        "| controller | held diameter [mm] | diameter after release [mm] | paper [mm] |",
        "| --- | --- | --- | --- |",
    ]
    summary = {}
    for controller in ("baseline", "tactile"):
        trials = result.select(controller=controller)
        held = [t.run.gap_at_end for t in trials]
        rest = [t.run.rest_diameter for t in trials]
        summary[controller] = {
            "held": metrics.mean_std(np.array(held) * 1e3),
            "rest": metrics.mean_std(np.array(rest) * 1e3),
        }
        p = paper[controller]
        rows.append(
            f"| {LABELS[controller]} | {_pm(held, 1e3)} | {_pm(rest, 1e3)} | "
            f"{p[0]:.1f} ± {p[1]:.1f} |"
        )
    return "\n".join(rows), summary


def experiment2_table(result: ExperimentResult) -> tuple[str, dict]:
    rows = [
        "| object | weight | k [N/m] | JTC [mm] | tactile [mm] | paper JTC | paper tactile |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    summary = {}
    for name, paper in PAPER["experiment2"].items():
        trials = result.select(object=name)
        if not trials:
            continue
        obj = trials[0].run.setup.object
        cells = {}
        for controller in ("baseline", "tactile"):
            moved = [abs(t.run.displacement) for t in trials if f"/{controller}/" in t.name]
            cells[controller] = _pm(moved, 1e3)
            summary.setdefault(name, {})[controller] = metrics.mean_std(np.array(moved) * 1e3)
        pj, pt = paper["baseline"], paper["tactile"]
        rows.append(
            f"| {name} | {obj.mass * 1e3:.0f} g | {obj.stiffness:.0f} | "
            f"{cells['baseline']} | {cells['tactile']} | {pj[0]} ± {pj[1]} | "
            f"{pt[0]} ± {pt[1]} |"
        )
    return "\n".join(rows), summary


def experiment3_table(result: ExperimentResult) -> tuple[str, dict]:
    rows = [
        "| Ki | step overshoot [%] | 5 % settling after the step [s] | object drift after "
        "the pushes [mm] |",
        "| --- | --- | --- | --- |",
    ]
    summary = {}
    for ki in KI_VALUES:
        trials = result.select(ki=f"ki{ki}")
        responses = [metrics.step_response(t.run, STEP_TIME, 2.0, until=14.0) for t in trials]
        drift = []
        for t in trials:
            run = t.run
            before = run.object_position[np.searchsorted(run.time, 14.0)]
            drift.append(abs(run.object_position[-1] - before))
        summary[ki] = {
            "overshoot": [r[0] for r in responses],
            "settle": [r[1] for r in responses],
            "drift": drift,
        }
        rows.append(
            f"| {ki} | {_pm([r[0] for r in responses], 100)} | "
            f"{_pm([r[1] for r in responses], 1, 2)} | {_pm(drift, 1e3, 2)} |"
        )
    return "\n".join(rows), summary


def write_report(results: dict[str, ExperimentResult], out: Path) -> Path:
    """Writes report.md and its figures into `out`; returns the report's path."""
    out = Path(out)
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    parts = [
        "# Simulated experiments",
        "",
        "The controller core of this repository, driven through its Python bindings, on the "
        "simulated TIAGo gripper; the baseline follows the same closing trajectory open loop, "
        "as the stock JointTrajectoryController does. Each row is the mean ± standard "
        "deviation over the trials (seeds). Bags of every run are in `bags/`.",
        "",
    ]
    if "experiment1" in results:
        table, _ = experiment1_table(results["experiment1"])
        r = results["experiment1"]
        fig = figure_grasp(
            {c: r.select(controller=c)[0].run for c in ("baseline", "tactile")},
            figures / "experiment1_tape_roll.png",
            "Experiment 1: tape roll, centred",
        )
        parts += [
            "## Experiment 1: squeezing the tape roll",
            "",
            f"Nominal diameter {PAPER['experiment1']['nominal']} mm. The held diameter is "
            "the gap between the fingertips at the end of the grasp; after release the "
            "elastic part springs back.",
            "",
            table,
            "",
            f"![experiment 1]({fig.relative_to(out)})",
            "",
        ]
    if "experiment2" in results:
        table, _ = experiment2_table(results["experiment2"])
        r = results["experiment2"]
        fig = figure_grasp(
            {c: r.select(object="tape_roll", controller=c)[0].run for c in ("baseline", "tactile")},
            figures / "experiment2_tape_roll.png",
            "Experiment 2: tape roll placed towards the left finger (paper's Fig. 4)",
        )
        parts += [
            "## Experiment 2: object placed towards one finger (Table II)",
            "",
            "Displacement of the object's centre during the grasp, in mm.",
            "",
            table,
            "",
            f"![experiment 2]({fig.relative_to(out)})",
            "",
        ]
    if "experiment3" in results:
        table, _ = experiment3_table(results["experiment3"])
        fig = figure_experiment3(results["experiment3"], figures / "experiment3_hold.png")
        parts += [
            "## Experiment 3: holding a force under disturbances",
            "",
            f"HOLD mode, goal 1 N, stepped to 2 N at {STEP_TIME:.0f} s, then random pushes "
            "on the object. Overshoot and settling are judged on the 50 ms moving average "
            "of the true contact forces.",
            "",
            table,
            "",
            f"![experiment 3]({fig.relative_to(out)})",
            "",
        ]
    report = out / "report.md"
    report.write_text("\n".join(parts))
    return report
