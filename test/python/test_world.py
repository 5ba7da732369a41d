"""The simulated world (config/simulation_calibration.yaml): its loader's checks, the trials it
draws, the experiments run in parallel, and the fit of the paper's Table II it promises on the
MuJoCo plant (a regression guard: the cells the README reports as fitted stay fitted)."""

import dataclasses

import numpy as np
import pytest
from tactile_grasp_controller.simulation import experiments, report
from tactile_grasp_controller.simulation.grasp import FINGER_OFFSET
from tactile_grasp_controller.simulation.objects import GLASS_BOTTLE, STYROFOAM, TAPE_ROLL
from tactile_grasp_controller.simulation.world import World, load_world

from tactile_grasp_controller import resources


def test_the_shipped_world_loads_and_feeds_both_plants_sensor_and_servo():
    world = load_world()
    config = world.plant_config()
    assert config.load_cell.latency == world.sensor_latency
    assert list(config.load_cell.noise_std) == [world.noise_std, world.noise_std]
    assert config.load_cell.rate == world.sensor_rate
    assert config.servo.stiffness == world.servo_stiffness
    assert config.servo.continuous_effort == world.continuous_effort
    # The sigma argued from Table I, not the optimistic 0.029 / 0.023 N.
    assert 0.04 <= world.noise_std <= 0.055


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("sensor: {latency: -0.01}", "sensor.latency"),
        ("sensor: {rate: 0}", "sensor.rate"),
        ("sensor: {noise: 0.04}", "sensor.noise"),
        ("servo: {stiffness: fast}", "servo.stiffness"),
        ("placement: {clearance: .nan}", "placement.clearance"),
        ("table_friction: {mean: 0.01}", "table_friction.mean"),
        ("table_friction: {kinetic_ratio: 1.5}", "table_friction.kinetic_ratio"),
        ("object_diameters: {brick: 0.05}", "object_diameters.brick"),
        ("object_diameters: {tape_roll: 0.2}", "object_diameters.tape_roll"),
        ("weather: {rain: 1}", "weather"),
        ("sensor: [1, 2]", "sensor"),
        ("- a list", "mapping"),
        ("sensor: {latency: [", "cannot read"),
    ],
)
def test_a_bad_world_file_is_refused_naming_its_field(tmp_path, text, field):
    path = tmp_path / "world.yaml"
    path.write_text(text + "\n")
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        load_world(path)


def test_a_missing_world_file_is_one_clear_error(tmp_path):
    with pytest.raises(ValueError, match="cannot read the simulation calibration"):
        load_world(tmp_path / "absent.yaml")


def test_a_trial_draws_its_friction_and_placement_from_its_seed():
    world = World(friction_mean=0.3, friction_std=0.1, friction_minimum=0.2, jitter=0.001)
    a, b = world.object(TAPE_ROLL, 3), world.object(TAPE_ROLL, 3)
    assert a == b
    frictions = [world.object(TAPE_ROLL, s).static_friction for s in range(1, 200)]
    assert min(frictions) == pytest.approx(0.2)  # the floor holds
    assert np.mean(frictions) == pytest.approx(0.3, abs=0.03)
    assert world.object(TAPE_ROLL, 3).kinetic_friction == pytest.approx(
        world.kinetic_ratio * a.static_friction
    )
    errors = [world.placement_error(s) for s in range(1, 400)]
    assert np.std(errors) == pytest.approx(0.001, rel=0.15)


def test_experiment_two_places_each_object_its_clearance_from_the_open_finger():
    world = dataclasses.replace(load_world(), jitter=0.0)
    q_open = experiments.Q_OPEN
    for base in (STYROFOAM, TAPE_ROLL, GLASS_BOTTLE):
        obj = world.object(base, 1)
        offset = world.offset(obj, q_open, 1)
        # The object's left surface stands `clearance` short of the left finger's surface.
        assert q_open + FINGER_OFFSET - (offset + obj.diameter / 2) == pytest.approx(
            world.clearance
        )
    assert world.object(GLASS_BOTTLE, 1).diameter == dict(world.object_diameters)["glass_bottle"]
    assert world.object(TAPE_ROLL, 1).diameter == TAPE_ROLL.diameter  # the paper's 51 mm


@pytest.mark.parametrize("plant", ["line", "mujoco"])
def test_trials_run_in_parallel_give_the_serial_result_and_bags(plant, tmp_path):
    serial = experiments.run_experiment("experiment1", 1, None, plant, jobs=1, bags=tmp_path / "a")
    parallel = experiments.run_experiment(
        "experiment1", 1, None, plant, jobs=2, bags=tmp_path / "b"
    )
    assert [t.name for t in serial.trials] == [t.name for t in parallel.trials]
    for a, b in zip(serial.trials, parallel.trials, strict=True):
        assert np.array_equal(a.run.measured_force, b.run.measured_force)
        assert np.array_equal(a.run.command, b.run.command)
        assert b.run.setup.controller == a.run.setup.controller
        assert a.bag.name == b.bag.name and a.bag.stat().st_size == b.bag.stat().st_size
        analysed = [report.analyse_bag(t.bag, 2.0).metrics for t in (a, b)]
        assert analysed[0].held_diameter == analysed[1].held_diameter


def test_trials_of_different_experiments_never_share_a_name_or_a_bag(tmp_path):
    """Experiments 1 and 2 both grasp the tape roll with every controller and seed."""
    names, bags = [], []
    for name in ("experiment1", "experiment2"):
        result = experiments.run_experiment(name, 1, None, "line", jobs=2, bags=tmp_path)
        names += [t.name for t in result.trials]
        bags += [t.bag for t in result.trials]
    assert len(set(names)) == len(names) == 4 + 12  # the four controllers, three objects
    assert len(set(bags)) == len(bags) == len(list(tmp_path.glob("*.bag")))
    centred = experiments.run_experiment("experiment1", 1, None, "line").select(c="baseline")
    assert abs(centred[0].run.setup.offset) < 0.005  # experiment 1's roll stands centred


def test_bad_experiment_options_are_refused():
    with pytest.raises(ValueError, match="jobs must be at least 1"):
        experiments.run_experiment("experiment1", trials=1, jobs=0)
    with pytest.raises(ValueError, match="plant 'gazebo'"):
        experiments.run_experiment("experiment1", trials=1, plant="gazebo")
    assert experiments.count_trials("lift", 3, "line") == 0  # the 1-D plant has no height


@pytest.mark.parametrize(
    ("placement", "message"),
    [
        ({"offset": 0.5}, "offset_along 0.5 m: the object"),
        ({"offset": -0.03}, "would stand in a finger"),
        ({"offset_across": 0.3}, "offset_across 0.3 m: the object would miss the pads"),
        ({"yaw": float("nan")}, "yaw: a finite number"),
    ],
)
def test_the_mujoco_plant_refuses_an_object_that_is_not_between_the_fingers(placement, message):
    from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp

    setup = GraspSetup(TAPE_ROLL, plant_kind="mujoco", duration=0.01, **placement)
    with pytest.raises(ValueError, match=message):
        run_grasp(setup)


def test_a_world_that_places_the_object_in_a_finger_is_refused_on_both_plants():
    world = dataclasses.replace(load_world(), clearance=0.2)
    for plant in ("line", "mujoco"):
        with pytest.raises(ValueError, match="offset"):
            experiments.run_experiment("experiment2", 1, None, plant, world)


@pytest.fixture(scope="module")
def calibration_runs(tmp_path_factory):
    """Experiments 1 and 2 on the MuJoCo plant with the paper's three trials, their bags and
    the analysis of the report."""
    world = load_world()
    results, bags = {}, {}
    folder = tmp_path_factory.mktemp("bags")
    for name in ("experiment1", "experiment2"):
        result = experiments.run_experiment(name, 3, None, "mujoco", world, jobs=2, bags=folder)
        results[(name, "mujoco")] = result
        bags.update({t.name: t.bag for t in result.trials})
    setups = {t.name: t.run.setup for r in results.values() for t in r.trials}
    analysed = {n: report.analyse_bag(p, report.judged_goal(setups[n])) for n, p in bags.items()}
    return results, analysed


def test_the_mujoco_world_reproduces_table_two_and_experiment_one(calibration_runs):
    """Every cell of the paper's configuration and of the open-loop baseline within the
    paper's mean +- 2 standard deviations (the claim of docs/simulation_calibration.md)."""
    rows = report.calibration_rows(*calibration_runs)
    checked = [r for r in rows if r["controller"] in ("baseline", "paper")]
    assert len(checked) == 8
    for row in checked:
        (mean, _, n), within = row["mujoco"]
        assert n == 3
        assert within, (row["experiment"], row["object"], row["controller"], mean, row["paper"])


def test_the_tactile_controllers_move_the_felt_objects_far_less_than_jtc(calibration_runs):
    results, _ = calibration_runs
    result = results[("experiment2", "mujoco")]

    def moved(obj, controller):
        return np.mean([abs(t.run.displacement) for t in result.select(o=obj, c=controller)])

    assert moved("glass_bottle", "tactile") < 0.3 * moved("glass_bottle", "baseline")
    assert moved("glass_bottle", "authors") < 0.3 * moved("glass_bottle", "baseline")
    # The styrofoam is too light to be felt: every controller pushes it alike.
    for controller in ("authors", "tactile"):
        assert moved("styrofoam", controller) == pytest.approx(
            moved("styrofoam", "baseline"), rel=0.15
        )


def test_the_calibration_table_marks_a_cell_outside_the_paper(calibration_runs):
    results, analysed = calibration_runs
    rows = report.calibration_rows(results, analysed)
    table = report.calibration_table(rows)
    assert table.count("\n") == len(rows) + 1
    assert "| experiment2 | glass_bottle | this core, paper's configuration | 1.6 ± 0.5 |" in table
    # A cell that does not fit is shown as such: the paper's numbers moved by 10 sigma.
    far = {**experiments.PAPER["experiment2"]["glass_bottle"], "baseline": (30.0, 0.1)}
    original = experiments.PAPER["experiment2"]["glass_bottle"]
    experiments.PAPER["experiment2"]["glass_bottle"] = far
    try:
        moved_rows = report.calibration_rows(results, analysed)
    finally:
        experiments.PAPER["experiment2"]["glass_bottle"] = original
    bottle_jtc = [
        r for r in moved_rows if r["object"] == "glass_bottle" and r["controller"] == "baseline"
    ]
    assert bottle_jtc[0]["mujoco"][1] is False
    assert "**no**" in report.calibration_table(moved_rows)


def test_the_world_file_is_the_packages(tmp_path):
    assert resources.simulation_calibration().is_file()


def test_the_figures_show_the_median_trial(calibration_runs):
    results, _ = calibration_runs
    result = results[("experiment2", "mujoco")]
    seed = report.typical_seed(result, "tape_roll")
    moved = sorted(abs(t.run.displacement) for t in result.select(o="tape_roll", c="tactile"))
    [chosen] = result.select(o="tape_roll", c="tactile", s=seed)
    assert abs(chosen.run.displacement) == moved[1]


def test_a_sweep_variant_names_its_fields(repo_root):
    import importlib.util

    spec = importlib.util.spec_from_file_location("sweep", repo_root / "tools" / "sweep_world.py")
    sweep = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sweep)
    world = sweep.variant(load_world(), "sensor_latency=0.05,noise_std=0.04")
    assert (world.sensor_latency, world.noise_std) == (0.05, 0.04)
    assert sweep.variant(load_world(), "") == load_world()
    with pytest.raises(ValueError, match="not a World field"):
        sweep.variant(load_world(), "latency=0.05")
    with pytest.raises(ValueError, match=r"sensor\.latency"):
        sweep.variant(load_world(), "sensor_latency=-1")


def test_a_single_grasp_in_the_world_is_an_experiment_two_trial():
    """`simulate grasp --placed --seed N` runs experiment 2's trial of that seed."""
    from tactile_grasp_controller.simulation import single_grasp

    world = load_world()
    [(_, trial)] = [
        (n, s)
        for n, s in experiments.EXPERIMENTS["experiment2"](2, "mujoco", world)
        if n == "glass_bottle/authors/seed2"
    ]
    single = single_grasp.grasp_setup(
        world, "glass_bottle", "authors", "mujoco", 2, None, goal_force=2.0, duration=10.0
    )
    assert (single.offset, single.object, single.seed) == (trial.offset, trial.object, trial.seed)
    assert single.plant.load_cell.latency == trial.plant.load_cell.latency
    at = single_grasp.grasp_setup(world, "tape_roll", "tactile", "line", 1, 0.01)
    assert at.offset == 0.01  # where it was put, no jitter
    with pytest.raises(ValueError, match="object 'brick'"):
        single_grasp.grasp_setup(world, "brick", "tactile", "line", 1, 0.0)


def test_a_lifted_single_grasp_holds_three_seconds_after_the_rise():
    from tactile_grasp_controller.simulation import single_grasp
    from tactile_grasp_controller.simulation.grasp import lift_at, lift_end

    setup = single_grasp.grasp_setup(
        load_world(), "tape_roll", "tactile", "mujoco", 1, 0.0, lift_start=9.0, duration=10.0
    )
    end = lift_end(setup)
    assert end == pytest.approx(9.0 + 0.10 / 0.10 + 0.10 / 1.0)  # rise plus one ramp
    assert lift_at(end, setup) == pytest.approx(setup.lift_height)
    assert lift_at(end - 0.2, setup) < setup.lift_height
    assert setup.duration == pytest.approx(end + 3.0)


def test_the_lift_table_reports_each_object_controller_and_goal():
    result = experiments.run_experiment("lift", 1, None, "mujoco", jobs=2)
    table = report.lift_table(result)
    rows = {tuple(c.strip() for c in line.split("|")[1:6]): line for line in table.splitlines()}

    def held(obj, controller, goal):
        [line] = [v for k, v in rows.items() if k[0] == obj and k[3] == controller and k[4] == goal]
        return line.split("|")[7].strip()

    for controller in ("authors' logic", "this core, paper's configuration", "this controller"):
        assert held("glass_bottle", controller, "0.5") == "0 of 1"  # 2 x 0.5 N < 2.6 N
        assert held("glass_bottle", controller, "2.0") == "1 of 1"
        assert held("box", controller, "2.0") == "1 of 1"
    assert held("ball", "JTC (trajectory only)", "— (servo limit)") == "1 of 1"
    assert "| box | turned 0.3 rad | 80 g |" in table
    assert "| ball | 5 mm off the axis | 60 g |" in table
