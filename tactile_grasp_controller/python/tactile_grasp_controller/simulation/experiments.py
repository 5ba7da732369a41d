"""The paper's three experiments on the simulated gripper (sec. IV), each trial a seeded run of
the real controller core or of the open-loop baseline."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from tactile_grasp_controller.simulation.grasp import GraspRun, GraspSetup, run_grasp
from tactile_grasp_controller.simulation.objects import (
    GLASS_BOTTLE,
    STYROFOAM,
    TAPE_ROLL,
)

GOAL_FORCE = 2.0  # N, the grasp force of experiments 1 and 2 (the paper does not state it)
OFFSET = 0.012  # m, experiment 2's placement towards the left finger
PLACEMENT_JITTER = 0.0005  # m, standard deviation of where a trial's object really stands
GRASP_DURATION = 10.0  # s
KI_VALUES = (3.1, 6.2)  # experiment 3
STEP_TIME = 8.0  # s, experiment 3's goal step 1 N -> 2 N
DISTURBANCE_WINDOW = (14.0, 22.0)  # s
EXPERIMENT3_DURATION = 30.0  # s

# What the paper reports, for the report's side-by-side tables.
PAPER = {
    "experiment1": {"baseline": (28.0, 1.5), "tactile": (47.0, 1.0), "nominal": 51.0},
    "experiment2": {
        "styrofoam": {"baseline": (15.8, 0.8), "tactile": (15.6, 0.8)},
        "tape_roll": {"baseline": (12.3, 1.3), "tactile": (4.9, 1.9)},
        "glass_bottle": {"baseline": (9.3, 0.7), "tactile": (1.6, 0.5)},
    },
}

Progress = Callable[[str], None]


@dataclass
class Trial:
    name: str  # e.g. "experiment2/tape_roll/tactile/seed2"
    run: GraspRun


@dataclass
class ExperimentResult:
    name: str
    trials: list[Trial] = field(default_factory=list)

    def select(self, **keys) -> list[Trial]:
        """Trials whose name contains every given value, e.g. select(controller="tactile")."""
        return [t for t in self.trials if all(f"/{v}/" in f"/{t.name}/" for v in keys.values())]


def _run_all(name: str, setups: Iterable[tuple[str, GraspSetup]], progress: Progress | None):
    result = ExperimentResult(name)
    for trial_name, setup in setups:
        result.trials.append(Trial(f"{name}/{trial_name}", run_grasp(setup)))
        if progress:
            progress(trial_name)
    return result


def placement(seed: int, nominal: float) -> float:
    """Where the object of a trial stands: nobody places it twice on the same millimetre."""
    return nominal + float(np.random.default_rng(1000 + seed).normal(0.0, PLACEMENT_JITTER))


def experiment1_setups(trials: int = 3):
    """Squeeze of the soft tape roll, centred: its diameter after the grasp."""
    for controller in ("baseline", "tactile"):
        for seed in range(1, trials + 1):
            yield (
                f"tape_roll/{controller}/seed{seed}",
                GraspSetup(
                    TAPE_ROLL,
                    controller=controller,
                    offset=placement(seed, 0.0),
                    goal_force=GOAL_FORCE,
                    duration=GRASP_DURATION,
                    seed=seed,
                ),
            )


def experiment2_setups(trials: int = 3):
    """The object placed towards the left finger: how far each controller pushes it."""
    for obj in (STYROFOAM, TAPE_ROLL, GLASS_BOTTLE):
        for controller in ("baseline", "tactile"):
            for seed in range(1, trials + 1):
                yield (
                    f"{obj.name}/{controller}/seed{seed}",
                    GraspSetup(
                        obj,
                        controller=controller,
                        offset=placement(seed, OFFSET),
                        goal_force=GOAL_FORCE,
                        duration=GRASP_DURATION,
                        seed=seed,
                    ),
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


def experiment3_setups(trials: int = 3):
    """Force maintenance (HOLD): a goal step, then random pushes, with Ki 3.1 and 6.2."""
    for ki in KI_VALUES:
        for seed in range(1, trials + 1):
            yield (
                f"tape_roll/ki{ki}/seed{seed}",
                GraspSetup(
                    TAPE_ROLL,
                    controller="tactile",
                    mode="hold",
                    offset=placement(seed, 0.0),
                    goal_force=1.0,
                    goal_schedule=[(STEP_TIME, 2.0)],
                    ki=ki,
                    duration=EXPERIMENT3_DURATION,
                    seed=seed,
                    disturbances=disturbances(seed),
                ),
            )


EXPERIMENTS = {
    "experiment1": experiment1_setups,
    "experiment2": experiment2_setups,
    "experiment3": experiment3_setups,
}


def run_experiment(name: str, trials: int = 3, progress: Progress | None = None):
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment '{name}'; known: {', '.join(EXPERIMENTS)}")
    if trials < 1:
        raise ValueError("trials must be at least 1")
    return _run_all(name, EXPERIMENTS[name](trials), progress)


def count_trials(name: str, trials: int = 3) -> int:
    return sum(1 for _ in EXPERIMENTS[name](trials))
