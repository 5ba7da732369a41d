"""One simulated grasp, as `tactile-grasp simulate grasp` makes it: set up in the experiments'
world, run, recorded to a bag, measured by the bag analysis, drawn, and optionally rendered."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tactile_grasp_controller.analysis import figures, grasp_metrics
from tactile_grasp_controller.simulation import report
from tactile_grasp_controller.simulation.bag_writer import write_bag
from tactile_grasp_controller.simulation.experiments import trial_setup
from tactile_grasp_controller.simulation.grasp import GraspRun, GraspSetup, lift_end, run_grasp
from tactile_grasp_controller.simulation.objects import OBJECTS
from tactile_grasp_controller.simulation.world import World

HOLD_AFTER_LIFT = 3.0  # s, the lift's hold (the criterion is judged at its end)


def grasp_setup(
    world: World,
    object_name: str,
    controller: str,
    plant: str,
    seed: int,
    offset: float | None,
    **options,
) -> GraspSetup:
    """The setup of one grasp in `world` for `seed` (the object's friction and diameter, the
    servos and load cells): at `offset` (m towards the left finger), or, with None, placed as
    experiment 2 places it (its clearance from the left finger, the seed's jitter). A lift
    lengthens the run to the rise and its hold."""
    if object_name not in OBJECTS:
        raise ValueError(f"object '{object_name}' is not one of {sorted(OBJECTS)}")
    setup = trial_setup(
        world, plant, OBJECTS[object_name], controller, seed, centred=offset is not None, **options
    )
    if offset is not None:
        setup.offset = offset  # where the user put it, without the placement's jitter
    end = lift_end(setup)
    if end is not None:
        setup.duration = max(setup.duration, end + HOLD_AFTER_LIFT)
    return setup


@dataclass
class SingleGrasp:
    run: GraspRun
    bag: Path
    figure: Path
    pictures: tuple[Path, Path] | None = None  # storyboard, animation
    pictures_skipped: str | None = None  # why there are none, when they were asked for


def simulate(setup: GraspSetup, out: Path, name: str, pictures: bool = False) -> SingleGrasp:
    """Runs `setup`, writes out/bags/<name>.bag and out/<name>.png (and the pictures)."""
    run = run_grasp(setup)
    bag = write_bag(run, Path(out) / "bags" / f"{name}.bag")
    analysed = report.analyse_bag(bag, report.judged_goal(setup))
    figure = figures.save(
        figures.figure_grasp(
            analysed.grasp,
            analysed.events,
            grasp_metrics.NOISE_THRESHOLD,
            setup.goal_force,
            name,
            report.GRIPPER_JOINTS,
        ),
        Path(out) / f"{name}.png",
    )
    result = SingleGrasp(run, bag, figure)
    if pictures:
        from tactile_grasp_controller.simulation import pictures as render

        result.pictures_skipped = render.renderer_available()
        if setup.plant_kind != "mujoco":
            result.pictures_skipped = "pictures need the MuJoCo plant (--plant mujoco)"
        if result.pictures_skipped is None:
            result.pictures = (
                render.storyboard(run, Path(out) / f"{name}_storyboard.png"),
                render.animation(run, Path(out) / f"{name}.gif"),
            )
    return result
