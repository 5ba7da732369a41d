#!/usr/bin/env python3
"""How one object and controller in experiment 2 (placed off-centre: the object's displacement)
or experiment 1 (centred: the held diameter, and the true force's standard deviation over the
last 5 s, which shows a force loop that rings) move with the simulated world's parameters: each
--set is a variant of config/simulation_calibration.yaml (World field names, comma separated),
run over the same seeds on one plant. The sweeps behind docs/simulation_calibration.md, e.g.

  .venv/bin/python tools/sweep_world.py --object tape_roll --controller paper \
      --set friction_mean=0.25,friction_std=0.06 --set friction_mean=0.33,friction_std=0.05
  .venv/bin/python tools/sweep_world.py --experiment experiment1 --controller paper \
      --set servo_stiffness=1000 --set servo_stiffness=1300
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from tactile_grasp_controller.simulation import experiments
from tactile_grasp_controller.simulation.grasp import run_grasp
from tactile_grasp_controller.simulation.objects import OBJECTS
from tactile_grasp_controller.simulation.world import World, load_world
from tqdm import tqdm


def variant(world: World, text: str) -> World:
    """`world` with the fields of `text` ("name=value,name=value") replaced."""
    fields = {f.name for f in dataclasses.fields(World)} - {"object_diameters"}
    changes = {}
    for item in filter(None, text.split(",")):
        name, _, value = item.partition("=")
        if name not in fields:
            raise ValueError(f"--set {item}: not a World field ({', '.join(sorted(fields))})")
        changes[name] = float(value)
    result = dataclasses.replace(world, **changes)
    result.validate()
    return result


def measure(args: tuple) -> tuple[float, float]:
    """Experiment 2: (mm the object moved, nan); experiment 1: (held diameter in mm, N of the
    true force's sd over the last 5 s, mean of both fingers)."""
    world, plant, name, controller, seed, experiment = args
    centred = experiment == "experiment1"
    setup = experiments.trial_setup(
        world,
        plant,
        OBJECTS[name],
        controller,
        seed,
        centred=centred,
        goal_force=experiments.GOAL_FORCE,
        duration=experiments.GRASP_DURATION,
    )
    if not centred:
        setup.duration = 6.0  # the push is over long before: force closure comes by 3 s
    run = run_grasp(setup)
    if not centred:
        return abs(run.displacement) * 1e3, float("nan")
    late = run.time >= run.time[-1] - 5.0
    return run.gap_at_end * 1e3, float(run.force[late].std(axis=0).mean())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", choices=sorted(OBJECTS), default="tape_roll")
    parser.add_argument("--controller", choices=experiments.CONTROLLERS, default="paper")
    parser.add_argument("--plant", choices=("mujoco", "line"), default="mujoco")
    parser.add_argument(
        "--experiment", choices=("experiment2", "experiment1"), default="experiment2"
    )
    parser.add_argument("--seeds", type=int, default=12)
    parser.add_argument("--jobs", type=int, default=experiments.default_jobs())
    parser.add_argument("--set", action="append", default=[], help="a variant; none: as is")
    args = parser.parse_args(argv)
    try:
        base = load_world()
        variants = [(text, variant(base, text)) for text in args.set or [""]]
    except ValueError as error:
        print(f"sweep_world: error: {error}", file=sys.stderr)
        return 2
    jobs = [
        (w, args.plant, args.object, args.controller, seed, args.experiment)
        for _, w in variants
        for seed in range(1, args.seeds + 1)
    ]
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        measured = list(tqdm(pool.map(measure, jobs), total=len(jobs), unit="grasp"))
    what = "held diameter" if args.experiment == "experiment1" else "displacement"
    head = f"| variant | {args.object}, {args.controller}: {what} [mm] | trials [mm] |"
    extra = args.experiment == "experiment1"
    print(head + (" force sd, last 5 s [N] |" if extra else ""))
    print("| --- | --- | --- |" + (" --- |" if extra else ""))
    for i, (text, _) in enumerate(variants):
        rows = np.array(measured[i * args.seeds : (i + 1) * args.seeds])
        d = rows[:, 0]
        trials = " ".join(f"{x:.1f}" for x in d)
        line = f"| {text or 'as calibrated'} | {d.mean():.1f} ± {d.std(ddof=1):.1f} | {trials} |"
        print(line + (f" {rows[:, 1].mean():.2f} |" if extra else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
