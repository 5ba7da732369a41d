#!/usr/bin/env python3
"""How experiment 2's displacement of one object and controller moves with the simulated
world's parameters: each --set is a variant of config/simulation_calibration.yaml (World field
names, comma separated), run over the same seeds on one plant. The sweep behind
docs/simulation_calibration.md, e.g.

  .venv/bin/python tools/sweep_world.py --object tape_roll --controller tactile \
      --set friction_mean=0.25,friction_std=0.06 --set friction_mean=0.33,friction_std=0.05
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


def displacement(args: tuple) -> float:
    """mm, how far one trial of experiment 2 moved the object."""
    world, plant, name, controller, seed = args
    setup = experiments.trial_setup(
        world, plant, OBJECTS[name], controller, seed, goal_force=experiments.GOAL_FORCE
    )
    setup.duration = 6.0  # the push is over long before: force closure comes by 3 s
    return abs(run_grasp(setup).displacement) * 1e3


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", choices=sorted(OBJECTS), default="tape_roll")
    parser.add_argument("--controller", choices=experiments.CONTROLLERS, default="tactile")
    parser.add_argument("--plant", choices=("mujoco", "line"), default="mujoco")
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
        (w, args.plant, args.object, args.controller, seed)
        for _, w in variants
        for seed in range(1, args.seeds + 1)
    ]
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        moved = list(tqdm(pool.map(displacement, jobs), total=len(jobs), unit="grasp"))
    print(f"| variant | {args.object}, {args.controller} [mm] | trials [mm] |")
    print("| --- | --- | --- |")
    for i, (text, _) in enumerate(variants):
        d = np.array(moved[i * args.seeds : (i + 1) * args.seeds])
        trials = " ".join(f"{x:.1f}" for x in d)
        print(f"| {text or 'as calibrated'} | {d.mean():.1f} ± {d.std(ddof=1):.1f} | {trials} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
