"""The simulation report: markdown tables beside the paper's numbers and figures like its
Fig. 4, in an output folder. Every number and figure comes from the runs' bags through the
bag analysis (`tactile_grasp_controller.analysis`), the same code that analyses a robot's
recordings; only the paper's numbers and the experiments' design come from here."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tactile_grasp_controller.analysis import figures, grasp_metrics, tables
from tactile_grasp_controller.analysis.recording import Grasp, read_grasps
from tactile_grasp_controller.simulation.experiments import (
    DISTURBANCE_WINDOW,
    GOAL_FORCE,
    KI_VALUES,
    PAPER,
    STEP_TIME,
    ExperimentResult,
)

LABELS = {"baseline": "JTC (trajectory only)", "tactile": "tactile controller"}


@dataclass
class Analysed:
    """One trial as its bag tells it."""

    grasp: Grasp
    events: grasp_metrics.GraspEvents
    metrics: grasp_metrics.GraspMetrics


def analyse_bag(path: Path, goal: float | None = None) -> Analysed:
    [grasp] = list(read_grasps(path))  # one goal per simulated run
    events, metrics = grasp_metrics.measure(grasp, goal=goal)
    return Analysed(grasp, events, metrics)


def _pm(values, scale: float = 1.0, digits: int = 1) -> str:
    mean, std, _ = tables.mean_std(list(np.asarray(values, dtype=float) * scale))
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def _figure(runs: dict[str, Analysed], path: Path, title: str, goal: float | None) -> Path:
    return figures.figure_grasps(
        [(a.grasp, a.events, label) for label, a in runs.items()],
        path,
        grasp_metrics.NOISE_THRESHOLD,
        goal,
        title,
    )


def experiment1_table(result: ExperimentResult, analysed: dict[str, Analysed]) -> str:
    paper = PAPER["experiment1"]
    rows = [
        "| controller | held diameter [mm] | diameter after release [mm] | paper [mm] |",
        "| --- | --- | --- | --- |",
    ]
    for controller in ("baseline", "tactile"):
        trials = [analysed[t.name].metrics for t in result.select(controller=controller)]
        p = paper[controller]
        rows.append(
            f"| {LABELS[controller]} | {_pm([m.held_diameter for m in trials], 1e3)} | "
            f"{_pm([m.rest_diameter for m in trials], 1e3)} | {p[0]:.1f} ± {p[1]:.1f} |"
        )
    return "\n".join(rows)


def experiment2_table(result: ExperimentResult, analysed: dict[str, Analysed]) -> str:
    rows = [
        "| object | weight | k [N/m] | JTC [mm] | tactile [mm] | paper JTC | paper tactile |"
        " JTC: travel after 1st contact [mm] | tactile: travel after 1st contact [mm] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, paper in PAPER["experiment2"].items():
        trials = result.select(object=name)
        if not trials:
            continue
        obj = trials[0].run.setup.object
        moved, travel = {}, {}
        for controller in ("baseline", "tactile"):
            chosen = [analysed[t.name].metrics for t in trials if f"/{controller}/" in t.name]
            moved[controller] = _pm([m.object_displacement for m in chosen], 1e3)
            travel[controller] = _pm([m.travel_after_first_contact for m in chosen], 1e3)
        pj, pt = paper["baseline"], paper["tactile"]
        rows.append(
            f"| {name} | {obj.mass * 1e3:.0f} g | {obj.stiffness:.0f} | {moved['baseline']} | "
            f"{moved['tactile']} | {pj[0]} ± {pj[1]} | {pt[0]} ± {pt[1]} | "
            f"{travel['baseline']} | {travel['tactile']} |"
        )
    return "\n".join(rows)


def _drift(grasp: Grasp) -> float:
    """m, how far the object moved from the first push on (the pushes end, the drift stays)."""
    before = np.interp(DISTURBANCE_WINDOW[0], grasp.object_t, grasp.object_position)
    return float(abs(grasp.object_position[-1] - before))


def experiment3_table(result: ExperimentResult, analysed: dict[str, Analysed]) -> str:
    rows = [
        "| Ki | step overshoot [%] | 5 % settling after the step [s] | object drift after "
        "the pushes [mm] |",
        "| --- | --- | --- | --- |",
    ]
    for ki in KI_VALUES:
        overshoot, settling, drift = [], [], []
        for trial in result.select(ki=f"ki{ki}"):
            a = analysed[trial.name]
            # The step's response, judged before the pushes begin.
            [step] = grasp_metrics.goal_steps(a.grasp, until=DISTURBANCE_WINDOW[0])
            overshoot.append(step.overshoot)
            settling.append(step.settling)
            drift.append(_drift(a.grasp))
        rows.append(
            f"| {ki} | {_pm(overshoot, 100)} | {_pm(settling, 1, 2)} | {_pm(drift, 1e3, 2)} |"
        )
    return "\n".join(rows)


def write_report(results: dict[str, ExperimentResult], bags: dict[str, Path], out: Path) -> Path:
    """Writes report.md and its figures into `out` from the trials' bags (trial name to bag
    path); returns the report's path."""
    out = Path(out)
    folder = out / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    analysed = {
        name: analyse_bag(path, GOAL_FORCE if "/baseline/" in name else None)
        for name, path in bags.items()
    }

    def first(result, **keys):
        return analysed[result.select(**keys)[0].name]

    parts = [
        "# Simulated experiments",
        "",
        "The controller core of this repository, driven through its Python bindings, on the "
        "simulated TIAGo gripper; the baseline follows the same closing trajectory open loop, "
        "as the stock JointTrajectoryController does. Each row is the mean ± standard "
        "deviation over the trials (seeds), measured from the runs' bags by "
        "`tactile-grasp analyze`'s code; `tactile-grasp analyze bags/` gives every other "
        "measure.",
        "",
    ]
    if "experiment1" in results:
        r = results["experiment1"]
        fig = _figure(
            {LABELS[c]: first(r, controller=c) for c in ("baseline", "tactile")},
            folder / "experiment1_tape_roll.png",
            "Experiment 1: tape roll, centred",
            GOAL_FORCE,
        )
        parts += [
            "## Experiment 1: squeezing the tape roll",
            "",
            f"Nominal diameter {PAPER['experiment1']['nominal']} mm. The held diameter is "
            "the gap between the fingertips at the end of the grasp; after release the "
            "elastic part springs back.",
            "",
            experiment1_table(r, analysed),
            "",
            f"![experiment 1]({fig.relative_to(out)})",
            "",
        ]
    if "experiment2" in results:
        r = results["experiment2"]
        fig = _figure(
            {
                LABELS[c]: first(r, object="tape_roll", controller=c)
                for c in ("baseline", "tactile")
            },
            folder / "experiment2_tape_roll.png",
            "Experiment 2: tape roll placed towards the left finger (paper's Fig. 4)",
            GOAL_FORCE,
        )
        parts += [
            "## Experiment 2: object placed towards one finger (Table II)",
            "",
            "Displacement of the object's centre during the grasp, in mm, and the travel of "
            "the first finger between its contact and force closure: what a robot's bag shows "
            "when nothing measures the object.",
            "",
            experiment2_table(r, analysed),
            "",
            f"![experiment 2]({fig.relative_to(out)})",
            "",
        ]
    if "experiment3" in results:
        r = results["experiment3"]
        fig = _figure(
            {f"Ki = {ki}": first(r, ki=f"ki{ki}") for ki in KI_VALUES},
            folder / "experiment3_hold.png",
            f"Experiment 3: HOLD, goal step at {STEP_TIME:.0f} s, pushes from "
            f"{DISTURBANCE_WINDOW[0]:.0f} s",
            None,
        )
        parts += [
            "## Experiment 3: holding a force under disturbances",
            "",
            f"HOLD mode, goal 1 N, stepped to 2 N at {STEP_TIME:.0f} s, then random pushes "
            "on the object. Overshoot and settling are judged on the 50 ms moving average "
            "of the measured forces, before the pushes.",
            "",
            experiment3_table(r, analysed),
            "",
            f"![experiment 3]({fig.relative_to(out)})",
            "",
        ]
    report = out / "report.md"
    report.write_text("\n".join(parts))
    return report
