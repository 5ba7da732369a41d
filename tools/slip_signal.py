#!/usr/bin/env python3
"""What the gripper's own sensors see of a slip: the glass bottle lifted in the MuJoCo plant
(the lift experiment's setup) at a grasp force that drops it and at one that holds it. For the
second before the lift and the second of the lift it prints each load cell's mean and standard
deviation, the standard deviation of its sample-to-sample difference (what a high-pass or
vibration detector sees) and the finger joints' standard deviation. If slip left a trace in the
load cells or the finger joints, the dropped bottle's lift rows would differ from the held
one's. Measured for issue 12's item 5:

  .venv/bin/python tools/slip_signal.py --seeds 1-5
"""

from __future__ import annotations

import argparse

import numpy as np
from tactile_grasp_controller.simulation import objects
from tactile_grasp_controller.simulation.experiments import (
    LIFT_DURATION,
    LIFT_GOALS,
    LIFT_START,
    trial_setup,
)
from tactile_grasp_controller.simulation.grasp import run_grasp
from tactile_grasp_controller.simulation.world import load_world


def seeds(text: str) -> list[int]:
    first, _, last = text.partition("-")
    return list(range(int(first), int(last or first) + 1))


def windows(run) -> dict[str, np.ndarray]:
    t = run.time
    return {
        "before": (t > LIFT_START - 1.0) & (t < LIFT_START),
        "lift": (t > LIFT_START) & (t < LIFT_START + 1.0),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", default="1-3", help="a seed or a range, e.g. 1-5")
    parser.add_argument("--controller", default="tactile", help="tactile, paper or authors")
    args = parser.parse_args(argv)
    world = load_world()
    print("goal N | seed | held | slip mm | window | cell mean N | cell sd N | diff sd N | q sd um")
    for goal in LIFT_GOALS:
        for seed in seeds(args.seeds):
            setup = trial_setup(
                world,
                "mujoco",
                objects.GLASS_BOTTLE,
                args.controller,
                seed,
                goal_force=goal,
                duration=LIFT_DURATION,
                lift_start=LIFT_START,
            )
            run = run_grasp(setup)
            for name, w in windows(run).items():
                # One sample per control cycle holds each published sample several cycles:
                # the differences are taken between distinct samples.
                m = run.measured_force[w]
                changes = [np.diff(m[np.r_[True, np.diff(m[:, f]) != 0], f]) for f in range(2)]
                print(
                    f"{goal} | {seed} | {run.held} | {run.slip * 1e3:.1f} | {name} | "
                    f"{m.mean(0).round(3)} | {m.std(0).round(3)} | "
                    f"{np.round([c.std() for c in changes], 3)} | "
                    f"{(run.position[w].std(0) * 1e6).round(1)}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
