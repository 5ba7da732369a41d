"""The paper's three experiments (sec. IV), a grasp-and-lift and the experiments beyond the
paper, on either simulated plant, each trial a seeded run of a controller in the same world
(world.py): the open-loop baseline (plain JTC), the authors' logic (authors_controller.py) and
this package's core in the paper's configuration ("paper") and in its own ("tactile")."""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tactile_grasp_controller import _core
from tactile_grasp_controller.simulation.bag_writer import write_bag
from tactile_grasp_controller.simulation.grasp import (
    CONTROLLERS,
    PLANTS,
    GraspRun,
    GraspSetup,
    run_grasp,
)
from tactile_grasp_controller.simulation.objects import (
    BALL,
    BOX,
    GLASS_BOTTLE,
    STYROFOAM,
    TAPE_ROLL,
    ObjectSpec,
)
from tactile_grasp_controller.simulation.world import World, load_world

GOAL_FORCE = 2.0  # N, the grasp force of experiments 1 and 2 (the paper does not state it)
GRASP_DURATION = 10.0  # s
KI_VALUES = (3.1, 6.2)  # experiment 3
STEP_TIME = 8.0  # s, experiment 3's goal step 1 N -> 2 N
DISTURBANCE_WINDOW = (14.0, 22.0)  # s
EXPERIMENT3_DURATION = 30.0  # s
LIFT_GOALS = (0.5, 2.0)  # N, the lift experiment's grasp forces: the bottle falls, is held
LIFT_START = 4.0  # s, the gripper rises 0.10 m from then (in 1.1 s) and holds 3 s
LIFT_DURATION = 8.2  # s
Q_OPEN = GraspSetup.q_open

# What the paper reports, for the report's side-by-side tables.
PAPER = {
    "experiment1": {"baseline": (28.0, 1.5), "paper": (47.0, 1.0), "nominal": 51.0},
    "experiment2": {
        "styrofoam": {"baseline": (15.8, 0.8), "paper": (15.6, 0.8)},
        "tape_roll": {"baseline": (12.3, 1.3), "paper": (4.9, 1.9)},
        "glass_bottle": {"baseline": (9.3, 0.7), "paper": (1.6, 0.5)},
    },
}

Progress = Callable[[str], None]


@dataclass
class Trial:
    name: str  # e.g. "mujoco/experiment2/tape_roll/tactile/seed2": unique across experiments
    run: GraspRun
    bag: Path | None = None  # its recording, when the experiment was asked to write bags


def bag_path(folder: Path, trial_name: str) -> Path:
    return Path(folder) / f"{trial_name.replace('/', '_')}.bag"


@dataclass
class ExperimentResult:
    name: str
    plant: str = "line"
    trials: list[Trial] = field(default_factory=list)

    def select(self, **keys) -> list[Trial]:
        """Trials whose name contains every given value, e.g. select(controller="tactile")."""
        return [t for t in self.trials if all(f"/{v}/" in f"/{t.name}/" for v in keys.values())]


def trial_setup(world: World, plant: str, obj: ObjectSpec, controller: str, seed: int, **kw):
    """A trial of `obj` in the world drawn for `seed`; `centred` places it between the fingers
    (experiments 1 and 3), else `clearance` from the left finger (experiment 2)."""
    trial_object = world.object(obj, seed)
    centred = kw.pop("centred", False)
    offset = world.placement_error(seed) if centred else world.offset(trial_object, Q_OPEN, seed)
    return GraspSetup(
        trial_object,
        controller=controller,
        offset=offset,
        seed=seed,
        plant=world.plant_config(),
        plant_kind=plant,
        **kw,
    )


def _condition(condition: str, trials: int, world: World, plant: str, obj, controller, **kw):
    """One condition's trials, one per seed: ("<condition>/seedN", its trial_setup)."""
    for seed in range(1, trials + 1):
        yield f"{condition}/seed{seed}", trial_setup(world, plant, obj, controller, seed, **kw)


def experiment1_setups(trials: int, plant: str, world: World):
    """Squeeze of the soft tape roll, centred: its diameter during and after the grasp."""
    for controller in CONTROLLERS:
        yield from _condition(
            f"tape_roll/{controller}",
            trials,
            world,
            plant,
            TAPE_ROLL,
            controller,
            centred=True,
            goal_force=GOAL_FORCE,
            duration=GRASP_DURATION,
        )


def experiment2_setups(trials: int, plant: str, world: World):
    """The object placed towards the left finger: how far each controller pushes it."""
    for obj in (STYROFOAM, TAPE_ROLL, GLASS_BOTTLE):
        for controller in CONTROLLERS:
            yield from _condition(
                f"{obj.name}/{controller}",
                trials,
                world,
                plant,
                obj,
                controller,
                goal_force=GOAL_FORCE,
                duration=GRASP_DURATION,
            )


def disturbances(seed: int, count: int = 3) -> list[tuple[float, float, float]]:
    """Random pushes on the object, as the person of experiment 3 gave: (start, end, N)."""
    rng = np.random.default_rng(seed)
    lo, hi = DISTURBANCE_WINDOW
    starts = np.sort(rng.uniform(lo, hi - 1.0, count))
    pushes = []
    for start in starts:
        length = rng.uniform(0.3, 0.6)
        force = rng.choice([-1.0, 1.0]) * rng.uniform(1.0, 2.0)
        pushes.append((float(start), float(start + length), float(force)))
    return pushes


def experiment3_trial(world: World, plant: str, controller: str, seed: int, **kw) -> GraspSetup:
    """Experiment 3's trial `seed`: the centred tape roll in HOLD at 1 N, stepped to 2 N at
    STEP_TIME, then the seed's pushes."""
    return trial_setup(
        world,
        plant,
        TAPE_ROLL,
        controller,
        seed,
        centred=True,
        mode="hold",
        goal_force=1.0,
        goal_schedule=[(STEP_TIME, 2.0)],
        duration=EXPERIMENT3_DURATION,
        disturbances=disturbances(seed),
        **kw,
    )


def experiment3_setups(trials: int, plant: str, world: World):
    """Force maintenance (HOLD): a goal step, then random pushes, with Ki 3.1 and 6.2. Only
    this package's controller: the baseline has no force goal, and the authors' logic holds
    its command once it has succeeded (what their code does)."""
    for ki in KI_VALUES:
        for seed in range(1, trials + 1):
            yield (
                f"tape_roll/ki{ki}/seed{seed}",
                experiment3_trial(world, plant, "tactile", seed, ki=ki),
            )


# Beyond the paper: first touch (issue 12, item 1). The tape roll placed as in experiment 2,
# in the calibrated world and with the low table friction of the issue (static 0.30, kinetic
# 0.25: the roll slides at about 0.12-0.14 N, below f_theta).
FIRST_TOUCH_WORLDS = {
    "calibrated": {},
    "low_friction": {"friction_mean": 0.30, "friction_std": 0.0, "kinetic_ratio": 0.25 / 0.30},
}
# The experiments beyond the paper compare these: paper's configuration, authors' logic, default.
BEYOND_PAPER_CONTROLLERS = ("paper", "authors", "tactile")
FIRST_TOUCH_DURATION = 5.0  # s: both fingers are closed on the roll by 2 s


def first_touch_setups(trials: int, plant: str, world: World):
    """How far a light first touch pushes the tape roll: the paper's threshold against the
    CUSUM and the bounded re-approach of this package's default."""
    for variant, changes in FIRST_TOUCH_WORLDS.items():
        trial_world = dataclasses.replace(world, **changes)
        for controller in BEYOND_PAPER_CONTROLLERS:
            yield from _condition(
                f"tape_roll/{variant}/{controller}",
                trials,
                trial_world,
                plant,
                TAPE_ROLL,
                controller,
                goal_force=GOAL_FORCE,
                duration=FIRST_TOUCH_DURATION,
            )


# Beyond the paper: the sensors' latency (issue 12, item 3). Centred objects, FINISH at 2 N,
# at the calibrated 80 ms and at 150 ms, with 1.5x the calibrated noise (the likely real level).
LATENCIES = (0.08, 0.15)  # s
LATENCY_NOISE_FACTOR = 1.5
LATENCY_DURATION = 10.0  # s
FINISH_WITHIN = 3.0  # s after force closure: the bound for FINISH


def latency_setups(trials: int, plant: str, world: World):
    """FINISH with late sensors: the paper's configuration, the authors' logic and the default
    (whose force law predicts each force to the present)."""
    noisy = dataclasses.replace(world, noise_std=LATENCY_NOISE_FACTOR * world.noise_std)
    for obj in (TAPE_ROLL, GLASS_BOTTLE):
        for latency in LATENCIES:
            late = dataclasses.replace(noisy, sensor_latency=latency)
            for controller in BEYOND_PAPER_CONTROLLERS:
                yield from _condition(
                    f"{obj.name}/lat{latency * 1e3:.0f}ms/{controller}",
                    trials,
                    late,
                    plant,
                    obj,
                    controller,
                    centred=True,
                    goal_force=GOAL_FORCE,
                    duration=LATENCY_DURATION,
                )


# Beyond the paper: the stiffness of the force law (issue 12, item 2). Centred objects, the
# controller's k misjudged from x0.2 to x5: HOLD at the world's noise (the force's jitter, the
# permanent deformation) and FINISH at LATENCY_NOISE_FACTOR times it. The tape roll's goal,
# 1.5 N, lies below its 2 N yield, so that with the right k the loop leaves it undeformed.
STIFFNESS_RATIOS = (0.2, 0.5, 1.0, 2.0, 5.0)  # the controller's k / the object's
# This controller with the learnt k and the proportional low-pass (options, off by default:
# README, *How the controller decides*): the "tactile" trials of the stiffness and drift
# experiments.
LEARNT = {"stiffness_estimation": True, "proportional_cutoff": 2.0}
STIFFNESS_OBJECTS = ((TAPE_ROLL, 1.5), (GLASS_BOTTLE, GOAL_FORCE))
STIFFNESS_HOLD_DURATION = 7.0  # s
STIFFNESS_JITTER_WINDOW = 3.0  # s at the end of HOLD
STIFFNESS_FINISH_DURATION = 5.0  # s


def stiffness_setups(trials: int, plant: str, world: World):
    """The force loop with a misjudged k: the paper's configuration, the authors' logic and
    the default (which learns k online)."""
    noisy = dataclasses.replace(world, noise_std=LATENCY_NOISE_FACTOR * world.noise_std)
    runs = (("hold", world, STIFFNESS_HOLD_DURATION), ("finish", noisy, STIFFNESS_FINISH_DURATION))
    for obj, goal in STIFFNESS_OBJECTS:
        for ratio in STIFFNESS_RATIOS:
            for controller in BEYOND_PAPER_CONTROLLERS:
                parameters = LEARNT if controller == "tactile" else {}
                for mode, trial_world, duration in runs:
                    yield from _condition(
                        f"{obj.name}/{mode}/k{ratio:g}/{controller}",
                        trials,
                        trial_world,
                        plant,
                        obj,
                        controller,
                        centred=True,
                        goal_force=goal,
                        mode=mode,
                        stiffness=ratio * obj.stiffness,
                        duration=duration,
                        parameters=parameters,
                    )


# Beyond the paper: the low-pass on what the proportional term sees (issue 12, item 2), its
# trade-off: this controller with each cut-off on the centred tape roll, in HOLD with a goal step
# 1 N -> 2 N and then a push, and in FINISH at LATENCY_NOISE_FACTOR times the world's noise.
PROPORTIONAL_CUTOFFS = (math.inf, 5.0, 2.0, 1.0)  # Hz; inf: unfiltered
FILTER_STEP_TIME = 4.0  # s
FILTER_PUSH = (7.5, 7.9, 1.5)  # (start s, end s, N)
FILTER_DURATION = 9.5  # s


def cutoff_label(cutoff: float) -> str:
    return "cutoff_none" if math.isinf(cutoff) else f"cutoff{cutoff:g}hz"


def proportional_filter_setups(trials: int, plant: str, world: World):
    """The default controller with each proportional_cutoff."""
    noisy = dataclasses.replace(world, noise_std=LATENCY_NOISE_FACTOR * world.noise_std)
    for cutoff in PROPORTIONAL_CUTOFFS:
        parameters = {**LEARNT, "proportional_cutoff": cutoff}
        label = cutoff_label(cutoff)
        yield from _condition(
            f"tape_roll/step/{label}",
            trials,
            world,
            plant,
            TAPE_ROLL,
            "tactile",
            centred=True,
            mode="hold",
            goal_force=1.0,
            goal_schedule=[(FILTER_STEP_TIME, 2.0)],
            disturbances=[FILTER_PUSH],
            duration=FILTER_DURATION,
            parameters=parameters,
        )
        yield from _condition(
            f"tape_roll/finish/{label}",
            trials,
            noisy,
            plant,
            TAPE_ROLL,
            "tactile",
            centred=True,
            goal_force=GOAL_FORCE,
            duration=STIFFNESS_FINISH_DURATION,
            parameters=parameters,
        )


# Beyond the paper: drift (issue 12, item 4). Experiment 3's pushes in HOLD, and a 4 N goal
# with the object placed as in experiment 2, off-centre, where the far finger reaches its
# joint limit before the squeeze is done: in HOLD and in FINISH, with the default (none), with
# drift_compensation hold and, in FINISH, always.
DRIFT_GOAL = 4.0  # N
DRIFT_DURATION = 10.0  # s


def drift_setups(trials: int, plant: str, world: World):
    """How far the grasp lets the object go: the paper's configuration, the authors' logic,
    the default and the default holding the object (drift_compensation hold, always)."""
    hold = {**LEARNT, "drift_compensation": _core.DriftCompensation.HOLD}
    always = {**LEARNT, "drift_compensation": _core.DriftCompensation.ALWAYS}
    pushed = [(c, c, LEARNT if c == "tactile" else {}) for c in BEYOND_PAPER_CONTROLLERS]
    pushed.append(("hold", "tactile", hold))
    for label, controller, parameters in pushed:
        for seed in range(1, trials + 1):
            setup = experiment3_trial(world, plant, controller, seed, parameters=parameters)
            yield f"tape_roll/pushes/{label}/seed{seed}", setup
    for obj in (TAPE_ROLL, GLASS_BOTTLE):
        for mode in ("hold", "finish"):
            variants = list(pushed)
            if mode == "finish":
                variants.append(("always", "tactile", always))
            for label, controller, parameters in variants:
                yield from _condition(
                    f"{obj.name}/offcentre_{mode}/{label}",
                    trials,
                    world,
                    plant,
                    obj,
                    controller,
                    mode=mode,
                    goal_force=DRIFT_GOAL,
                    duration=DRIFT_DURATION,
                    parameters=parameters,
                )


# Beyond the paper, in the lift experiment at GOAL_FORCE only: the box turned by a yaw, the
# ball off the closing axis (the pose uncertainty of a real grasp).
LIFT_EXTRA = ((BOX, {"yaw": 0.3}), (BALL, {"offset_across": 0.005}))


def lift_setups(trials: int, plant: str, world: World):
    """Grasp as in experiment 2, then lift 0.10 m at 0.1 m/s and hold 3 s (MuJoCo only: the
    1-D plant has no height). The baseline has no goal force: one row per object."""
    if plant != "mujoco":
        return
    cases = [(o, {}, LIFT_GOALS) for o in (STYROFOAM, TAPE_ROLL, GLASS_BOTTLE)]
    cases += [(o, pose, (GOAL_FORCE,)) for o, pose in LIFT_EXTRA]
    for obj, pose, goals in cases:
        for controller in CONTROLLERS:
            for goal in goals if controller != "baseline" else (GOAL_FORCE,):
                yield from _condition(
                    f"{obj.name}/{controller}/goal{goal}",
                    trials,
                    world,
                    plant,
                    obj,
                    controller,
                    goal_force=goal,
                    duration=LIFT_DURATION,
                    lift_start=LIFT_START,
                    **pose,
                )


EXPERIMENTS = {
    "experiment1": experiment1_setups,
    "experiment2": experiment2_setups,
    "experiment3": experiment3_setups,
    "lift": lift_setups,
    "first_touch": first_touch_setups,
    "latency": latency_setups,
    "stiffness": stiffness_setups,
    "proportional_filter": proportional_filter_setups,
    "drift": drift_setups,
}


def _setups(name: str, trials: int, plant: str, world: World) -> list[tuple[str, GraspSetup]]:
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment '{name}'; known: {', '.join(EXPERIMENTS)}")
    if plant not in PLANTS:
        raise ValueError(f"plant '{plant}' is not one of {PLANTS}")
    if trials < 1:
        raise ValueError("trials must be at least 1")
    return list(EXPERIMENTS[name](trials, plant, world))


def _record(run: GraspRun, trial_name: str, bags: Path | None) -> Path | None:
    if bags is None:
        return None
    return write_bag(run, bag_path(bags, trial_name))


def _run_trial(name, trials, plant, world, index, bags) -> tuple[GraspRun, Path | None]:
    """One trial in a worker process, its bag written there too: the setup is made again
    there (the core's configuration objects do not pickle), and the run comes back without
    it."""
    trial_name, setup = _setups(name, trials, plant, world)[index]
    run = run_grasp(setup)
    bag = _record(run, f"{plant}/{name}/{trial_name}", bags)
    run.setup = None
    return run, bag


def default_jobs() -> int:
    return max(1, min(4, os.cpu_count() or 1))


def run_experiment(
    name: str,
    trials: int = 3,
    progress: Progress | None = None,
    plant: str = "line",
    world: World | None = None,
    jobs: int = 1,
    bags: Path | None = None,
) -> ExperimentResult:
    """Runs every trial of `name` on `plant` in `world` (default: the calibrated one), in
    `jobs` processes (at most one per CPU), and writes each one's bag into the folder `bags`
    (None: no bags); the result is the same for any `jobs`."""
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, got {jobs}")
    world = world if world is not None else load_world()
    setups = _setups(name, trials, plant, world)
    result = ExperimentResult(name, plant)
    if jobs <= 1 or len(setups) <= 1:

        def serial(trial_name, setup):
            run = run_grasp(setup)
            return run, _record(run, f"{plant}/{name}/{trial_name}", bags)

        runs: Iterator = (serial(*s) for s in setups)
    else:
        pool = ProcessPoolExecutor(min(jobs, len(setups), os.cpu_count() or 1))
        arguments = [(name, trials, plant, world, i, bags) for i in range(len(setups))]
        runs = pool.map(_run_trial, *zip(*arguments, strict=True))
    try:
        for (trial_name, setup), (run, bag) in zip(setups, runs, strict=True):
            run.setup = setup
            result.trials.append(Trial(f"{plant}/{name}/{trial_name}", run, bag))
            if progress:
                progress(trial_name)
    finally:
        if jobs > 1 and len(setups) > 1:
            pool.shutdown(cancel_futures=True)
    return result


def count_trials(name: str, trials: int = 3, plant: str = "line", world: World | None = None):
    return len(_setups(name, trials, plant, world if world is not None else load_world()))
