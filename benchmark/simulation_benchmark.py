"""Speed and memory of the Python side of the simulation: one 10 s grasp driven through the
bindings on each plant (the 1-D plant, the MuJoCo plant), and writing its bag. Prints medians
over repetitions and the peak RSS."""

from __future__ import annotations

import resource
import statistics
import tempfile
import time
from pathlib import Path

from tactile_grasp_controller.simulation.bag_writer import write_bag
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.objects import TAPE_ROLL

REPETITIONS = 5
DURATION = 10.0  # s of simulated time


def median_seconds(action) -> float:
    times = []
    for _ in range(REPETITIONS):
        start = time.perf_counter()
        action()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    setup = GraspSetup(TAPE_ROLL, offset=0.012, duration=DURATION)
    grasp = median_seconds(lambda: run_grasp(setup))
    mujoco_setup = GraspSetup(TAPE_ROLL, offset=0.012, duration=DURATION, plant_kind="mujoco")
    mujoco_grasp = median_seconds(lambda: run_grasp(mujoco_setup))
    run = run_grasp(setup)
    with tempfile.TemporaryDirectory() as folder:
        bag = median_seconds(lambda: write_bag(run, Path(folder) / "grasp.bag"))
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"simulated grasp, {DURATION:.0f} s through the bindings: {grasp * 1e3:.0f} ms "
        f"median ({DURATION / grasp:.0f}x real time)"
    )
    print(
        f"the same on the MuJoCo plant: {mujoco_grasp * 1e3:.0f} ms median "
        f"({DURATION / mujoco_grasp:.1f}x real time)"
    )
    print(f"writing its bag: {bag * 1e3:.0f} ms median")
    print(f"peak resident memory: {peak_mb:.0f} MB")


if __name__ == "__main__":
    main()
