"""The simulation report: the calibration against the paper, the experiments on both plants
with the controllers side by side, the experiments beyond the paper, the lift, figures like
the paper's Fig. 4 and pictures of the MuJoCo scene, in an output folder. Every grasp measure
comes from the runs' bags through the bag analysis (`tactile_grasp_controller.analysis`), the
same code that analyses a robot's recordings; the lift's hold, which no robot bag records,
comes from the simulation's object pose. Only the paper's numbers and the experiments' design
come from here."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tactile_grasp_controller import _core, resources
from tactile_grasp_controller.analysis import figures, grasp_metrics, tables
from tactile_grasp_controller.analysis.recording import Grasp, read_grasps
from tactile_grasp_controller.simulation.experiments import (
    BEYOND_PAPER_CONTROLLERS,
    CONTROLLERS,
    DISTURBANCE_WINDOW,
    DRIFT_GOAL,
    FILTER_PUSH,
    FILTER_STEP_TIME,
    FINISH_WITHIN,
    FIRST_TOUCH_WORLDS,
    GOAL_FORCE,
    KI_VALUES,
    LATENCIES,
    LATENCY_NOISE_FACTOR,
    LIFT_GOALS,
    LIFT_START,
    PAPER,
    PROPORTIONAL_CUTOFFS,
    STEP_TIME,
    STIFFNESS_JITTER_WINDOW,
    STIFFNESS_OBJECTS,
    STIFFNESS_RATIOS,
    ExperimentResult,
    cutoff_label,
)
from tactile_grasp_controller.simulation.grasp import CORE_CONTROLLERS, GraspSetup, make_parameters
from tactile_grasp_controller.simulation.world import World

LABELS = {
    "baseline": "JTC (trajectory only)",
    "authors": "authors' logic",
    "paper": "this core, paper's configuration",
    "tactile": "this controller",
}
# The controllers the calibration judges: those that run the paper's configuration.
CALIBRATED = ("baseline", "authors", "paper")
# The simulated gripper's joint kinds (prismatic fingers): its figures in mm.
GRIPPER_JOINTS = figures.joint_kinds_from_urdf(resources.gripper_urdf())
PLANT_LABELS = {"mujoco": "MuJoCo", "line": "1-D plant"}
Results = dict[tuple[str, str], ExperimentResult]  # (experiment, plant) to its trials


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


def _stats(values, scale: float = 1.0) -> tuple[float, float, int]:
    return tables.mean_std(list(np.asarray(values, dtype=float) * scale))


def _pm(values, scale: float = 1.0, digits: int = 1) -> str:
    mean, std, _ = _stats(values, scale)
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def _within(values, paper: tuple[float, float], scale: float = 1e3) -> bool:
    """The simulated mean within the paper's mean ± 2 standard deviations."""
    mean, _, _ = _stats(values, scale)
    return abs(mean - paper[0]) <= 2 * paper[1]


def _figure(runs: dict[str, Analysed], path: Path, title: str, goal: float | None) -> Path:
    fig = figures.figure_grasps(
        [(a.grasp, a.events, label) for label, a in runs.items()],
        grasp_metrics.NOISE_THRESHOLD,
        goal,
        title,
        GRIPPER_JOINTS,
    )
    return figures.save(fig, path)


Measure = Callable[[Analysed], float]


def typical_seed(result: ExperimentResult, obj: str, controller: str = "tactile") -> str:
    """The seed ("seedN") whose trial of `controller` moved `obj` the median distance: the
    figures show a typical trial, not whichever came first."""
    trials = sorted(result.select(o=obj, c=controller), key=lambda t: abs(t.run.displacement))
    return trials[(len(trials) - 1) // 2].name.rsplit("/", 1)[1]


def _held_diameter(a: Analysed) -> float:
    return a.metrics.held_diameter


def _displacement(a: Analysed) -> float:
    return abs(a.metrics.object_displacement)


def calibration_rows(results: Results, analysed: dict[str, Analysed]) -> list[dict]:
    """Each cell of the paper's experiment 1 and Table II beside each plant's simulation: the
    paper's open-loop column against JTC, its tactile column against both tactile controllers
    (the paper's controller is the authors' logic, and this one in the paper's configuration)."""
    cells: list[tuple[str, str, str, tuple[float, float], Measure]] = []
    e1 = PAPER["experiment1"]
    for controller in CALIBRATED:
        paper = e1["baseline" if controller == "baseline" else "paper"]
        cells.append(("experiment1", "tape_roll", controller, paper, _held_diameter))
    for obj, paper_row in PAPER["experiment2"].items():
        for controller in CALIBRATED:
            paper = paper_row["baseline" if controller == "baseline" else "paper"]
            cells.append(("experiment2", obj, controller, paper, _displacement))
    rows = []
    for experiment, obj, controller, paper, measure in cells:
        row = {"experiment": experiment, "object": obj, "controller": controller, "paper": paper}
        for plant in PLANT_LABELS:
            result = results.get((experiment, plant))
            if result is None:
                continue
            values = [measure(analysed[t.name]) for t in result.select(o=obj, c=controller)]
            if values:
                row[plant] = (_stats(values, 1e3), _within(values, paper))
        if len(row) > 4:  # a plant measured it
            rows.append(row)
    return rows


def calibration_table(rows: list[dict]) -> str:
    plants = [p for p in PLANT_LABELS if any(p in r for r in rows)]
    head = "| experiment | object | controller | paper [mm] |" + "".join(
        f" {PLANT_LABELS[p]} [mm] | within 2 sd |" for p in plants
    )
    lines = [head, "|" + " --- |" * (4 + 2 * len(plants))]
    for r in rows:
        p = r["paper"]
        cells = [r["experiment"], r["object"], LABELS[r["controller"]], f"{p[0]:.1f} ± {p[1]:.1f}"]
        for plant in plants:
            if plant not in r:
                cells += ["", ""]
                continue
            (mean, std, n), ok = r[plant]
            cells += [f"{mean:.1f} ± {std:.1f} (n = {n})", "yes" if ok else "**no**"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def experiment1_table(result: ExperimentResult, analysed: dict[str, Analysed]) -> str:
    paper = PAPER["experiment1"]
    rows = [
        "| controller | held diameter [mm] | diameter after release [mm] | paper [mm] |",
        "| --- | --- | --- | --- |",
    ]
    for controller in CONTROLLERS:
        trials = [analysed[t.name].metrics for t in result.select(controller=controller)]
        p = paper["baseline" if controller == "baseline" else "paper"]
        rows.append(
            f"| {LABELS[controller]} | {_pm([m.held_diameter for m in trials], 1e3)} | "
            f"{_pm([m.rest_diameter for m in trials], 1e3)} | {p[0]:.1f} ± {p[1]:.1f} |"
        )
    return "\n".join(rows)


def experiment2_table(result: ExperimentResult, analysed: dict[str, Analysed]) -> str:
    rows = [
        "| object | weight | k [N/m] | "
        + " | ".join(f"{LABELS[c]} [mm]" for c in CONTROLLERS)
        + " | paper JTC | paper tactile | "
        + " | ".join(f"{LABELS[c]}: travel after 1st contact [mm]" for c in CONTROLLERS)
        + " |",
        "|" + " --- |" * (5 + 2 * len(CONTROLLERS)),
    ]
    for name, paper in PAPER["experiment2"].items():
        trials = result.select(object=name)
        if not trials:
            continue
        obj = trials[0].run.setup.object
        moved, travel = [], []
        for controller in CONTROLLERS:
            chosen = [analysed[t.name].metrics for t in trials if f"/{controller}/" in t.name]
            moved.append(_pm([abs(m.object_displacement) for m in chosen], 1e3))
            travel.append(_pm([m.travel_after_first_contact for m in chosen], 1e3))
        pj, pt = paper["baseline"], paper["paper"]
        rows.append(
            f"| {name} | {obj.mass * 1e3:.0f} g | {obj.stiffness:.0f} | {' | '.join(moved)} | "
            f"{pj[0]} ± {pj[1]} | {pt[0]} ± {pt[1]} | {' | '.join(travel)} |"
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


def first_touch_table(result: ExperimentResult, analysed: dict[str, Analysed]) -> str:
    """The tape roll's displacement per world variant and controller, and how many trials
    pushed it more than 5 mm (a first touch that went unfelt until the other finger came)."""
    head = " | ".join(f"{LABELS[c]} [mm]" for c in BEYOND_PAPER_CONTROLLERS)
    rows = [
        f"| table friction | {head} | pushed > 5 mm (same order) |",
        "|" + " --- |" * (2 + len(BEYOND_PAPER_CONTROLLERS)),
    ]
    for variant in FIRST_TOUCH_WORLDS:
        cells, misses = [], []
        for controller in BEYOND_PAPER_CONTROLLERS:
            moved = [
                abs(analysed[t.name].metrics.object_displacement)
                for t in result.select(w=variant, c=controller)
            ]
            cells.append(_pm(moved, 1e3, 2) + f" (max {max(moved) * 1e3:.1f})")
            misses.append(f"{sum(m > 0.005 for m in moved)} of {len(moved)}")
        label = variant.replace("_", " ")
        rows.append(f"| {label} | {' | '.join(cells)} | {', '.join(misses)} |")
    return "\n".join(rows)


def _finish_time(run) -> float:
    """s from force closure to FINISH's success (inf: never)."""
    closed = np.flatnonzero(run.closure)
    done = np.flatnonzero(run.outcome == 1)
    if not closed.size or not done.size:
        return math.inf
    return float(run.time[done[0]] - run.time[closed[0]])


def _jitter(run, window: float = 2.0) -> float:
    """N, the true forces' standard deviation over the last `window` s (both fingers)."""
    tail = run.force[run.time >= run.time[-1] - window]
    return float(np.mean(np.std(tail, axis=0)))


def latency_table(result: ExperimentResult) -> str:
    """FINISH within FINISH_WITHIN s of force closure, per object, latency and controller, and
    the true forces' jitter at the end. The authors' logic 'succeeds' at the first instant both
    readings reach the goal (their code), so its success says less."""
    head = " | ".join(f"{LABELS[c]}" for c in BEYOND_PAPER_CONTROLLERS)
    rows = [
        f"| object | latency [ms] | FINISH within {FINISH_WITHIN:.0f} s: {head} | "
        f"force sd at the end [N]: {head} |",
        "|" + " --- |" * (2 + 2 * len(BEYOND_PAPER_CONTROLLERS)),
    ]
    for obj in dict.fromkeys(t.name.split("/")[2] for t in result.trials):
        for latency in LATENCIES:
            key = f"lat{latency * 1e3:.0f}ms"
            done, jitter = [], []
            for controller in BEYOND_PAPER_CONTROLLERS:
                trials = result.select(o=obj, l=key, c=controller)
                if not trials:
                    continue
                ok = sum(_finish_time(t.run) <= FINISH_WITHIN for t in trials)
                done.append(f"{ok} of {len(trials)}")
                jitter.append(_pm([_jitter(t.run) for t in trials], 1, 3))
            if done:
                rows.append(
                    f"| {obj} | {latency * 1e3:.0f} | {' | '.join(done)} | {' | '.join(jitter)} |"
                )
    return "\n".join(rows)


def _deformation(run) -> float:
    """m, the object's permanent deformation (the 1-D plant's; MuJoCo's bodies are rigid)."""
    return float(run.setup.object.diameter - run.rest_diameter)


def grasp_jitter(run, window: float = STIFFNESS_JITTER_WINDOW) -> float:
    """N, the standard deviation of the grasp force (the true forces' mean over the fingers:
    the squeeze, which k governs) over the last `window` s. The fingers' difference is the net
    force on the object: with a free object it follows the object's sliding and rocking."""
    tail = run.force[run.time >= run.time[-1] - window]
    return float(np.std(tail.mean(axis=1)))


def stiffness_table(result: ExperimentResult) -> str:
    """Per object and k ratio: the grasp force's jitter over the last STIFFNESS_JITTER_WINDOW s
    of HOLD (and each finger's, the default's), the peak force and permanent deformation there,
    FINISH within FINISH_WITHIN s of force closure at the noisier world; and the default's worst
    grasp-force jitter against its own with the right k, seed by seed (the issue's 1.5x bound).
    The authors' logic holds its command once both readings reach the goal (their code), in
    HOLD too."""
    head = " | ".join(LABELS[c] for c in BEYOND_PAPER_CONTROLLERS)
    rows = [
        f"| object | k x | grasp force sd in HOLD [mN]: {head} | each finger's sd, default "
        f"[mN] | peak [N] / deformation [mm]: {head} | FINISH within {FINISH_WITHIN:.0f} s: "
        f"{head} | default's grasp force sd / its sd at k x1 (worst seed) |",
        "|" + " --- |" * (4 + 3 * len(BEYOND_PAPER_CONTROLLERS)),
    ]
    for obj, _ in STIFFNESS_OBJECTS:
        right = {
            t.run.setup.seed: grasp_jitter(t.run)
            for t in result.select(o=obj.name, m="hold", k="k1", c="tactile")
        }
        for ratio in STIFFNESS_RATIOS:
            key = f"k{ratio:g}"
            sd, peak, done, fingers = [], [], [], "-"
            for controller in BEYOND_PAPER_CONTROLLERS:
                hold = result.select(o=obj.name, m="hold", k=key, c=controller)
                finish = result.select(o=obj.name, m="finish", k=key, c=controller)
                if hold:
                    sd.append(_pm([grasp_jitter(t.run) for t in hold], 1e3))
                    if controller == "tactile":
                        fingers = _pm([_jitter(t.run, STIFFNESS_JITTER_WINDOW) for t in hold], 1e3)
                    worst = max(float(t.run.force.max()) for t in hold)
                    deformed = max(_deformation(t.run) for t in hold) * 1e3
                    peak.append(f"{worst:.2f} / {deformed:.2f}")
                if finish:
                    ok = sum(_finish_time(t.run) <= FINISH_WITHIN for t in finish)
                    done.append(f"{ok} of {len(finish)}")
            ratios = [
                grasp_jitter(t.run) / right[t.run.setup.seed]
                for t in result.select(o=obj.name, m="hold", k=key, c="tactile")
                if right.get(t.run.setup.seed)
            ]
            worst = f"{max(ratios):.2f}" if ratios else "-"
            if sd:
                rows.append(
                    f"| {obj.name} | {ratio:g} | {' | '.join(sd)} | {fingers} | "
                    f"{' | '.join(peak)} | "
                    f"{' | '.join(done)} | {worst} |"
                )
    return "\n".join(rows)


def _step_response(run, goal: float = 2.0) -> tuple[float, float]:
    """(% overshoot, s to settle within 5 %) of the true mean force after FILTER_STEP_TIME,
    before the push."""
    force = run.force.mean(axis=1)
    window = (run.time >= FILTER_STEP_TIME) & (run.time < FILTER_PUSH[0])
    f, t = force[window], run.time[window]
    overshoot = max(0.0, (f.max() - goal) / (goal - 1.0) * 100.0)
    outside = np.flatnonzero(np.abs(f - goal) > 0.05 * goal)
    settle = float(t[outside[-1]] - FILTER_STEP_TIME) if outside.size else 0.0
    return overshoot, settle


def proportional_filter_table(result: ExperimentResult) -> str:
    """Per cut-off: the noise's jitter in the 1.5 s before the goal step (true forces: of the
    squeeze, the fingers' mean, which the filter acts on, and of each finger), the step's
    overshoot and settling, the largest force error of the push and after, FINISH within
    FINISH_WITHIN s and its time."""
    rows = [
        "| proportional_cutoff [Hz] | squeeze sd before the step [mN] | each finger's sd [mN] | "
        "step overshoot [%] | step settling (5 %) [s] | push: largest error [N] | "
        f"FINISH within {FINISH_WITHIN:.0f} s | FINISH time [s] |",
        "|" + " --- |" * 8,
    ]
    for cutoff in PROPORTIONAL_CUTOFFS:
        label = cutoff_label(cutoff)
        step = result.select(m="step", c=label)
        finish = result.select(m="finish", c=label)
        if not step or not finish:
            continue
        squeeze, jitter, overshoot, settle, push = [], [], [], [], []
        for t in step:
            before = (t.run.time >= FILTER_STEP_TIME - 1.5) & (t.run.time < FILTER_STEP_TIME)
            squeeze.append(float(np.std(t.run.force[before].mean(axis=1))))
            jitter.append(float(np.mean(np.std(t.run.force[before], axis=0))))
            o, s_ = _step_response(t.run)
            overshoot.append(o)
            settle.append(s_)
            after = t.run.time >= FILTER_PUSH[0]
            push.append(float(np.abs(t.run.force[after] - 2.0).max()))
        times = [_finish_time(t.run) for t in finish]
        ok = sum(x <= FINISH_WITHIN for x in times)
        finite = [x for x in times if math.isfinite(x)]
        rows.append(
            f"| {'none' if math.isinf(cutoff) else f'{cutoff:g}'} | {_pm(squeeze, 1e3)} | "
            f"{_pm(jitter, 1e3)} | "
            f"{_pm(overshoot)} | {_pm(settle, 1, 2)} | {_pm(push, 1, 2)} | {ok} of {len(times)} | "
            f"{_pm(finite, 1, 2) if finite else '-'} |"
        )
    return "\n".join(rows)


def _moved_after_closure(run) -> float:
    """m, how far the object's centre is at the end from where it was at force closure (inf:
    no closure)."""
    closed = np.flatnonzero(run.closure)
    if not closed.size:
        return math.inf
    return float(abs(run.object_position[-1] - run.object_position[closed[0]]))


def _moved_by_pushes(run) -> float:
    """m, how far the object's centre is at the end from where it was when the first push
    began (where the grasp held it)."""
    start = run.setup.disturbances[0][0]
    return float(
        abs(run.object_position[-1] - run.object_position[np.searchsorted(run.time, start)])
    )


def _end_force(run, window: float = 1.0) -> float:
    """N, the true forces' mean over the fingers and the last `window` s."""
    return float(run.force[run.time >= run.time[-1] - window].mean())


def drift_table(result: ExperimentResult) -> str:
    """Per case: how far the object is at the end from where the grasp held it before the
    pushes (experiment 3's), or from where force closure found it (the off-centre goal), mean ±
    sd over the seeds and the largest; and the grasp force at the end or FINISH's successes."""
    variants = [*BEYOND_PAPER_CONTROLLERS, "hold", "always"]
    head = " | ".join(
        [
            *(LABELS[c] for c in BEYOND_PAPER_CONTROLLERS),
            "this controller, `hold`",
            "this controller, `always`",
        ]
    )
    rows = [
        f"| case | object moved [mm] (largest): by the pushes, or after force closure; force "
        f"at the end [N] or FINISH: {head} |",
        "|" + " --- |" * (1 + len(variants)),
    ]
    cases = [("tape_roll", "pushes", "experiment 3's pushes, HOLD")]
    for obj in ("tape_roll", "glass_bottle"):
        for mode in ("hold", "finish"):
            cases.append(
                (obj, f"offcentre_{mode}", f"{obj}, {DRIFT_GOAL:g} N off-centre, {mode.upper()}")
            )
    for obj, case, label in cases:
        cells = []
        for variant in variants:
            trials = result.select(o=obj, m=case, c=variant)
            if not trials:
                cells.append("-")
                continue
            measure = _moved_by_pushes if case == "pushes" else _moved_after_closure
            moved = [measure(t.run) for t in trials]
            if case.endswith("finish"):
                ok = sum(t.run.outcome[-1] == 1 for t in trials)
                tail = f"FINISH {ok} of {len(trials)}"
            else:
                tail = f"{np.mean([_end_force(t.run) for t in trials]):.2f} N"
            cells.append(f"{_pm(moved, 1e3, 2)} ({max(moved) * 1e3:.2f}); {tail}")
        if any(c != "-" for c in cells):
            rows.append(f"| {label} | {' | '.join(cells)} |")
    return "\n".join(rows)


FALSE_CONTACT_HOURS = 10.0  # h of noise per sensor


def false_contacts_table(world: World, seeds: int = 2) -> str:
    """False contacts of each configuration's detector (the core's, through the bindings) on
    FALSE_CONTACT_HOURS of the world's noise per sensor, at the world's sensor rate, against
    the CUSUM's design (Siegmund's approximation)."""
    samples = round(FALSE_CONTACT_HOURS * 3600 * world.sensor_rate)
    rows = [
        f"| configuration | detector | false contacts in {FALSE_CONTACT_HOURS:.0f} h, per "
        "sensor | expected by design |",
        "| --- | --- | --- | --- |",
    ]
    for controller in CORE_CONTROLLERS:
        p = make_parameters(GraspSetup(None, controller=controller))
        p.sensor_rate = world.sensor_rate
        counts = [
            _core.count_contacts(
                p, np.random.default_rng(500 + s).normal(0, world.noise_std, samples).tolist()
            )
            for s in range(seeds)
        ]
        if p.contact_detection == _core.ContactDetection.CUSUM:
            d = _core.design_cusum(
                world.noise_std, p.contact_min_force, p.sensor_rate, p.false_alarms_per_hour
            )
            detector = f"CUSUM, drift {d.drift:.3f} N, threshold {d.threshold:.3f} N"
            expected = f"{samples / d.false_alarm_arl:.2f}"
        else:
            detector = f"{p.contact_samples} sample above {p.tuning.noise_threshold} N"
            tail = 0.5 * math.erfc(p.tuning.noise_threshold / (world.noise_std * math.sqrt(2)))
            expected = f"{samples * tail:.1f}"
        rows.append(
            f"| {LABELS[controller]} | {detector} | {', '.join(map(str, counts))} | {expected} |"
        )
    return "\n".join(rows)


def _placement(setup) -> str:
    """How the object stands beyond experiment 2's placement."""
    extra = []
    if setup.yaw:
        extra.append(f"turned {setup.yaw:.1f} rad")
    if setup.offset_across:
        extra.append(f"{setup.offset_across * 1e3:.0f} mm off the axis")
    return ", ".join(extra) or "as in experiment 2"


def _moved_before_lift(run) -> float:
    """m, how far the object's centre moved in the table plane before the lift began."""
    start = int(np.searchsorted(run.time, run.setup.lift_start))
    xy = run.scene_qpos[:, -7:-5]  # the object's free joint comes last: x, y of its centre
    return float(np.linalg.norm(xy[start] - xy[0]))


def lift_table(result: ExperimentResult) -> str:
    """Held (the object within 5 mm of the fingers after the lift and 3 s of holding) per
    object, controller and goal force; the slip from the simulation's object pose."""
    rows = [
        "| object | placement | weight | controller | goal [N] | moved by the grasp [mm] | held "
        "| slip after 3 s [mm] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    objects = dict.fromkeys(t.name.split("/")[2] for t in result.trials)
    for obj in objects:
        for controller in CONTROLLERS:
            goals = LIFT_GOALS if controller != "baseline" else (GOAL_FORCE,)
            for goal in goals:
                trials = result.select(o=obj, c=controller, g=f"goal{goal}")
                if not trials:
                    continue
                held = sum(t.run.held for t in trials)
                slip = [min(t.run.slip, 0.1) for t in trials]
                setup = trials[0].run.setup
                mass = setup.object.mass
                goal_cell = f"{goal:.1f}" if controller != "baseline" else "— (servo limit)"
                rows.append(
                    f"| {obj} | {_placement(setup)} | {mass * 1e3:.0f} g | {LABELS[controller]} | "
                    f"{goal_cell} | {_pm([_moved_before_lift(t.run) for t in trials], 1e3)} | "
                    f"{held} of {len(trials)} | {_pm(slip, 1e3)} |"
                )
    return "\n".join(rows)


def _pictures(
    results: Results, folder: Path, out: Path, enabled: bool
) -> tuple[list[str], str | None]:
    """A storyboard per MuJoCo experiment (its first trial of this controller) and an
    animation of one lift, or why there are none."""
    if not enabled:
        return [], "pictures not asked for (--no-pictures)"
    if not any(plant == "mujoco" for _, plant in results):
        return [], "no run on the MuJoCo plant"
    from tactile_grasp_controller.simulation import pictures

    why_not = pictures.renderer_available()
    if why_not:
        return [], why_not
    lines = []
    chosen = {
        "experiment1": {"controller": "tactile"},
        "experiment2": {"object": "tape_roll", "controller": "tactile", "seed": "median"},
        "experiment3": {},
        "lift": {"object": "glass_bottle", "controller": "tactile", "goal": "goal2.0"},
    }
    for name, keys in chosen.items():
        result = results.get((name, "mujoco"))
        if result and keys.get("seed") == "median":
            keys = {**keys, "seed": typical_seed(result, keys["object"])}
        trials = result.select(**keys) if result else []
        if not trials:
            continue
        trial = trials[0]
        board = pictures.storyboard(trial.run, folder / f"{name}_storyboard.png")
        lines += [f"{name}, {trial.name}:", "", f"![{name}]({board.relative_to(out)})", ""]
        if name == "lift":
            movie = pictures.animation(trial.run, folder / "lift.gif")
            lines += [f"![the lift, animated]({movie.relative_to(out)})", ""]
    return lines, None


def _section(heading: str, intro: str, table: str, figure: tuple[str, Path] | None = None):
    """A report section's markdown lines: heading, introduction, table, figure (alt, path)."""
    lines = [f"## {heading}", "", intro, "", table, ""]
    if figure is not None:
        lines += [f"![{figure[0]}]({figure[1]})", ""]
    return lines


def judged_goal(setup) -> float | None:
    """The goal a run's bag is measured against: None for this package's core, whose bag
    records its grasp state (and goals); the setup's goal for the others, which record none."""
    return None if setup.controller in CORE_CONTROLLERS else setup.goal_force


def _world_lines(world: World) -> list[str]:
    return [
        f"- placement: object surface {world.clearance * 1e3:.1f} mm from the near finger's "
        f"open surface (experiment 2), jitter sd {world.jitter * 1e3:.1f} mm;",
        f"- table friction per trial: normal({world.friction_mean}, {world.friction_std}), at "
        f"least {world.friction_minimum};",
        f"- load cells: {world.sensor_rate:.0f} Hz, latency {world.sensor_latency * 1e3:.0f} ms, "
        f"noise sd {world.noise_std} N; servo {world.servo_stiffness:.0f} N/m, current "
        f"protection to {world.continuous_effort} N.",
    ]


def write_report(
    results: Results,
    bags: dict[str, Path],
    out: Path,
    world: World,
    pictures: bool = True,
    jobs: int = 1,
) -> Path:
    """Writes report.md and its figures into `out` from the trials' bags (trial name to bag
    path), read in `jobs` processes; returns the report's path."""
    out = Path(out)
    folder = out / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    setups = {t.name: t.run.setup for r in results.values() for t in r.trials}
    goals = [judged_goal(setups[n]) for n in bags]
    with ProcessPoolExecutor(max(1, min(jobs, os.cpu_count() or 1))) as pool:
        analysed = dict(zip(bags, pool.map(analyse_bag, bags.values(), goals), strict=True))

    def first(result, **keys):
        return analysed[result.select(**keys)[0].name]

    plants = list(dict.fromkeys(plant for _, plant in results))
    parts = [
        "# Simulated experiments",
        "",
        "Four controllers on the simulated TIAGo gripper, each trial in the same world and "
        "with the same seeds: the open-loop baseline (the closing trajectory alone, as the "
        "stock JointTrajectoryController), the authors' logic as the paper describes it "
        "(`simulation/authors_controller.py`) and this package's controller core, through "
        "its Python bindings, in the paper's configuration (`config/tiago_gripper.yaml` "
        "with the paper's threshold detection and unbounded re-approach: "
        "`simulation/grasp.py` PAPER_CONFIGURATION) and in its own "
        "(`config/tiago_gripper.yaml`). "
        "Plants: "
        + ", ".join(PLANT_LABELS[p] for p in plants)
        + " (README, *The two simulated plants*). Each cell is the mean ± standard deviation "
        "over the trials (seeds), measured from the runs' bags by `tactile-grasp analyze`'s "
        "code; `tactile-grasp analyze bags/` gives every other measure.",
        "",
        "The world (`config/simulation_calibration.yaml`, fitted to the paper as "
        "docs/simulation_calibration.md explains):",
        "",
        *_world_lines(world),
        "",
    ]
    rows = calibration_rows(results, analysed)
    if rows:
        parts += _section(
            "Calibration: the paper's experiment 1 and Table II",
            "The paper's open-loop column against JTC, its tactile column against both "
            "tactile controllers. Experiment 1 is the held diameter of the tape roll (the "
            "paper measured it after closing the gripper); experiment 2 the object's "
            "displacement. *within 2 sd*: the simulated mean lies within the paper's mean ± 2 "
            "of its standard deviations.",
            calibration_table(rows),
        )
    for plant in plants:
        label = PLANT_LABELS[plant]
        r = results.get(("experiment1", plant))
        if r is not None:
            fig = _figure(
                {LABELS[c]: first(r, controller=c) for c in CONTROLLERS},
                folder / f"experiment1_tape_roll_{plant}.png",
                f"Experiment 1 ({label}): tape roll, centred",
                GOAL_FORCE,
            )
            parts += _section(
                f"Experiment 1 ({label}): squeezing the tape roll",
                f"Nominal diameter {PAPER['experiment1']['nominal']} mm. The held diameter "
                "is the gap between the fingertips at the end of the grasp; after release "
                "the elastic part springs back (MuJoCo's bodies are rigid: all of it).",
                experiment1_table(r, analysed),
                (f"experiment 1, {label}", fig.relative_to(out)),
            )
        r = results.get(("experiment2", plant))
        if r is not None:
            seed = typical_seed(r, "tape_roll")
            fig = _figure(
                {LABELS[c]: first(r, o="tape_roll", c=c, s=seed) for c in CONTROLLERS},
                folder / f"experiment2_tape_roll_{plant}.png",
                f"Experiment 2 ({label}): tape roll towards the left finger, {seed} (the "
                "median of this controller's trials; paper's Fig. 4)",
                GOAL_FORCE,
            )
            parts += _section(
                f"Experiment 2 ({label}): object placed towards one finger (Table II)",
                "Displacement of the object's centre during the grasp, in mm, and the travel "
                "of the first finger between its contact and force closure: what a robot's "
                "bag shows when nothing measures the object.",
                experiment2_table(r, analysed),
                (f"experiment 2, {label}", fig.relative_to(out)),
            )
        r = results.get(("experiment3", plant))
        if r is not None:
            fig = _figure(
                {f"Ki = {ki}": first(r, ki=f"ki{ki}") for ki in KI_VALUES},
                folder / f"experiment3_hold_{plant}.png",
                f"Experiment 3 ({label}): HOLD, goal step at {STEP_TIME:.0f} s, pushes from "
                f"{DISTURBANCE_WINDOW[0]:.0f} s",
                None,
            )
            parts += _section(
                f"Experiment 3 ({label}): holding a force under disturbances",
                f"This controller in HOLD mode, goal 1 N, stepped to 2 N at {STEP_TIME:.0f} s, "
                "then random pushes on the object. Overshoot and settling are judged on the "
                "50 ms moving average of the measured forces, before the pushes. The baseline "
                "has no force goal and the authors' logic holds its command once it has "
                "succeeded, so neither has this experiment.",
                experiment3_table(r, analysed),
                (f"experiment 3, {label}", fig.relative_to(out)),
            )
    beyond = {  # experiment: (what it shows, its introduction, its table)
        "first_touch": (
            "first touch",
            "The tape roll placed as in experiment 2, goal 2 N, in the calibrated world and "
            "with the issue's low table friction (static 0.30, kinetic 0.25). The paper's "
            "fixed threshold misses a push below f_theta until the noise crosses it; this "
            "controller finds it with a CUSUM and, when the roll slides away from a light "
            "touch, re-approaches no further than `reapproach_distance` past where the touch "
            "began, so the other finger pushes the roll back (README, *How the controller "
            "decides*).",
            lambda r: first_touch_table(r, analysed),
        ),
        "latency": (
            "late sensors",
            f"Centred objects, FINISH at {GOAL_FORCE:.0f} N, with "
            f"{LATENCY_NOISE_FACTOR}x the world's noise and the sensors' latency at "
            + " and ".join(f"{x * 1e3:.0f}" for x in LATENCIES)
            + " ms. This controller's force law predicts each force to the present "
            "(`delay_compensation`) and accepts samples up to `max_sensor_latency` old.",
            latency_table,
        ),
        "stiffness": (
            "a misjudged stiffness",
            "Centred objects, the controller's k set to "
            + ", ".join(f"{x:g}" for x in STIFFNESS_RATIOS)
            + " times the object's: HOLD at the world's noise (the tape roll at 1.5 N, below "
            "its 2 N yield; the bottle at 2 N), the true forces' sd over its last "
            f"{STIFFNESS_JITTER_WINDOW:.0f} s; FINISH at {LATENCY_NOISE_FACTOR}x the noise. "
            "This controller with the options on (`experiments.LEARNT`): it learns k online "
            "(`stiffness_estimation`) and low-passes what its proportional term sees "
            "(`proportional_cutoff` 2 Hz). Deformation: the 1-D plant's "
            "(MuJoCo's bodies are rigid, 0).",
            stiffness_table,
        ),
        "proportional_filter": (
            "the proportional low-pass, its trade-off",
            "This controller on the centred tape roll with each `proportional_cutoff`: HOLD "
            f"at 1 N, a goal step to 2 N at {FILTER_STEP_TIME:.0f} s, a {FILTER_PUSH[2]:g} N "
            f"push at {FILTER_PUSH[0]:g} s; FINISH at 2 N with {LATENCY_NOISE_FACTOR}x the "
            "noise. True forces.",
            proportional_filter_table,
        ),
        "drift": (
            "drift",
            "How far the grasp lets the object go after force closure: experiment 3's goal step "
            f"and pushes (HOLD), and a {DRIFT_GOAL:g} N goal with the object placed as in "
            "experiment 2, off-centre, so that the far finger reaches its joint limit before the "
            "squeeze is done, in HOLD and in FINISH. `drift_compensation: hold` holds the object "
            "where the squeeze left it (in HOLD), `always` in FINISH too; the default is `none`. "
            "This controller's trials run with `experiments.LEARNT`. "
            "Each controller with its configuration's Ki.",
            drift_table,
        ),
    }
    for name, (shows, intro, table) in beyond.items():
        for plant in plants:
            r = results.get((name, plant))
            if r is not None:
                parts += _section(
                    f"Beyond the paper: {shows} ({PLANT_LABELS[plant]})", intro, table(r)
                )
    if any(name == "first_touch" for name, _ in results):
        parts += _section(
            "Beyond the paper: false contacts on noise alone",
            f"Each configuration's own detector (the core's) on {FALSE_CONTACT_HOURS:.0f} h "
            f"of the world's noise per sensor (sd {world.noise_std} N, "
            f"{world.sensor_rate:.0f} Hz), two sensors; expected: the fixed threshold's "
            "Gaussian tail, the CUSUM's design rate.",
            false_contacts_table(world),
        )
    r = results.get(("lift", "mujoco"))
    if r is not None:
        parts += _section(
            "Grasp and lift (MuJoCo)",
            f"Placed as in experiment 2; {LIFT_START:.0f} s after the goal the gripper rises "
            "0.10 m at 0.1 m/s (1 m/s² ramps) and holds 3 s. Held: the point of the object "
            "that was between the fingers stays within 5 mm of them. Slip capped at 100 mm "
            "(fallen). The pads' friction is 1, so a grasp force f carries 2 f of weight.",
            lift_table(r),
        )
    pictures_lines, why_not = _pictures(results, folder, out, pictures)
    parts += ["## Pictures (MuJoCo)", ""]
    if why_not:
        parts += [f"Pictures skipped: {why_not}.", ""]
    else:
        parts += [
            "Approach, first contact, force closure and lift, rendered off-screen.",
            "",
            *pictures_lines,
        ]
    report = out / "report.md"
    report.write_text("\n".join(parts))
    return report
