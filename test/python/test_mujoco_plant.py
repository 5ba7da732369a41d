"""The MuJoCo plant with the core's servo and load cells: the same servo response as the 1-D
plant, the current protection holding a blocked finger, the load cells' rate, noise and
latency, and determinism for a seed."""

import numpy as np
import pytest
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.mujoco_model import SceneSpec
from tactile_grasp_controller.simulation.mujoco_plant import MujocoGripperPlant

from tactile_grasp_controller import _core

ALONE = SceneSpec(shape="none")


def trajectory(plant, command, seconds, dt=0.01):
    positions = []
    for _ in range(round(seconds / dt)):
        plant.step(dt, command, command)
        positions.append((plant.position(0), plant.position(1)))
    return np.array(positions)


def test_the_servo_responds_as_on_the_1d_plant():
    config = _core.PlantConfig()
    config.with_object = False
    line = _core.GripperPlant(config, 0.04, 0.04)
    mujoco_plant = MujocoGripperPlant(ALONE, 0.04, 0.04)
    a = trajectory(line, 0.01, 1.0)
    b = trajectory(mujoco_plant, 0.01, 1.0)
    # The same servo (one implementation), two integrators: within 0.3 mm all along, and both
    # at the 0.05 m/s limit on the way (0.03 m takes 0.6 s).
    assert np.abs(a - b).max() < 3e-4
    assert b[30, 0] == pytest.approx(0.04 - 0.05 * 0.31, abs=1e-3)
    assert b[-1] == pytest.approx([0.01, 0.01], abs=2e-4)


def test_the_current_protection_lowers_a_blocked_fingers_force_to_the_continuous_effort():
    scene = SceneSpec(shape="box", size=(0.02, 0.02, 0.025), mass=0.1, pad_stiffness=1000.0)
    plant = MujocoGripperPlant(scene, 0.03, 0.03)
    trajectory(plant, 0.0, 1.0)
    # Closed onto the box, the servo (1000 N/m) and the pad (1000 N/m) in series take up the
    # 15 mm between the closed pad surface and the box: 0.015 / (1/1000 + 1/1000) = 7.5 N.
    assert plant.contact_force(0) == pytest.approx(7.5, rel=0.03)
    assert plant.effort_limit(0) == pytest.approx(15.0)  # under 2 s of overload yet
    trajectory(plant, 0.0, 4.0)  # 2 s above 6 N: the protection acts
    assert plant.effort_limit(0) == pytest.approx(6.0, rel=0.02)
    assert plant.contact_force(0) == pytest.approx(6.0, rel=0.05)


def test_the_load_cells_sample_at_their_rate_with_their_noise_and_latency():
    cell = _core.LoadCellConfig()  # 100 Hz, 10 ms, sigma 0.029 / 0.023 N, 1 mN
    plant = MujocoGripperPlant(ALONE, 0.04, 0.04, load_cell=cell, seed=7)
    samples = {0: [], 1: []}
    for _ in range(3000):  # 3 s in 1 ms steps
        plant.step(0.001, 0.04, 0.04)
        for f in (0, 1):
            s = plant.sample(f)
            if s.stamp >= 0 and (not samples[f] or s.stamp != samples[f][-1][0]):
                samples[f].append((s.stamp, s.force, plant.time))
    for f, sigma in ((0, 0.029), (1, 0.023)):
        stamps = np.array([s[0] for s in samples[f]])
        forces = np.array([s[1] for s in samples[f]])
        arrivals = np.array([s[2] for s in samples[f]])
        assert np.diff(stamps) == pytest.approx(0.01, abs=1e-9)
        assert (arrivals - stamps).min() >= 0.01 - 1e-9  # available 10 ms after acquisition
        assert forces.std() == pytest.approx(sigma, rel=0.15)
        assert abs(forces.mean()) < 4 * sigma / np.sqrt(len(forces))
        assert np.allclose(forces, np.round(forces / 0.001) * 0.001)


def test_a_seed_gives_the_same_run_and_another_seed_another_noise():
    scene = SceneSpec(shape="cylinder", size=(0.0255, 0.05), offset_along=0.012)

    def run(seed):
        plant = MujocoGripperPlant(scene, 0.04, 0.04, seed=seed)
        forces = []
        for _ in range(300):
            plant.step(0.01, 0.0, 0.0)
            forces.append((plant.sample(0).force, plant.sample(1).force, plant.position(0)))
        return np.array(forces)

    assert np.array_equal(run(3), run(3))
    assert not np.array_equal(run(3)[:, :2], run(4)[:, :2])


def test_a_servo_for_another_mass_is_refused():
    servo = _core.FingerServoConfig()
    servo.finger_mass = 0.2
    with pytest.raises(ValueError, match="finger_mass"):
        MujocoGripperPlant(ALONE, 0.04, 0.04, servo=servo)
    with pytest.raises(ValueError, match="joint limits"):
        MujocoGripperPlant(ALONE, 0.05, 0.04)


# ---- Grasps through the controller core ---------------------------------------------------


def test_the_controller_core_grasps_the_tape_roll_on_the_mujoco_plant():
    from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
    from tactile_grasp_controller.simulation.objects import TAPE_ROLL

    # The light first touch is let go of and the roll pushed back by the other finger
    # (reapproach_distance): force closure comes at 1.6 s, FINISH about 2 s later.
    tactile = run_grasp(GraspSetup(TAPE_ROLL, offset=0.012, plant_kind="mujoco"))
    assert tactile.closure.any() and tactile.outcome[-1] == 1  # FINISH: settled on 2 N
    done = int(np.argmax(tactile.outcome == 1))
    assert tactile.force[done] == pytest.approx([2.0, 2.0], abs=0.15)
    assert abs(tactile.displacement) < 0.003  # it stopped where the object was
    baseline = run_grasp(
        GraspSetup(TAPE_ROLL, controller="baseline", offset=0.012, plant_kind="mujoco")
    )
    # The trajectory alone pushes the object to the centre and squeezes until the current
    # protection caps the effort.
    assert baseline.displacement == pytest.approx(-0.012, abs=0.002)
    assert baseline.force.max() > 5.0


def test_simulate_grasp_takes_the_mujoco_plant(tmp_path):
    from tactile_grasp_controller import cli

    code = cli.main(
        ["simulate", "grasp", "--plant", "mujoco", "--offset", "0.012", "--out", str(tmp_path)]
    )
    assert code == 0
    assert (tmp_path / "bags" / "grasp_tape_roll_tactile_mujoco_seed1.bag").exists()


# ---- Grasp and lift -----------------------------------------------------------------------


def test_the_lift_follows_a_trapezoidal_profile_to_its_height():
    from tactile_grasp_controller.simulation.grasp import GraspSetup, lift_at
    from tactile_grasp_controller.simulation.objects import TAPE_ROLL

    s = GraspSetup(TAPE_ROLL, plant_kind="mujoco", lift_start=5.0)  # 0.1 m at 0.1 m/s, 1 m/s^2
    assert lift_at(5.0, s) == 0.0
    assert lift_at(5.1, s) == pytest.approx(0.005)  # half of a t^2 over the 0.1 s ramp
    assert lift_at(5.5, s) == pytest.approx(0.045)  # then 0.1 m/s
    assert lift_at(6.1, s) == pytest.approx(0.1) and lift_at(9.0, s) == pytest.approx(0.1)
    with pytest.raises(ValueError, match="MuJoCo"):
        GraspSetup(TAPE_ROLL, lift_start=5.0).validate()  # the 1-D plant cannot lift


@pytest.mark.parametrize(
    "name, goal, held",
    [
        ("tape_roll", 2.0, True),  # 49 g: 4 N of friction holds it
        ("glass_bottle", 2.0, True),  # 265 g (2.6 N) on 2 x 2 N x mu 1: held, and not creeping
        ("glass_bottle", 0.5, False),  # 265 g on 2 x 0.5 N x mu 1: it stays on the table
    ],
)
def test_a_grasp_holds_what_its_friction_can_carry(name, goal, held):
    from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
    from tactile_grasp_controller.simulation.objects import OBJECTS

    setup = GraspSetup(
        OBJECTS[name], goal_force=goal, plant_kind="mujoco", lift_start=5.0, duration=9.0
    )
    run = run_grasp(setup)
    assert run.lift[-1] == pytest.approx(0.1)
    assert run.held is held
    if held:
        assert run.slip < 1e-4  # before the arm's mass: the bottle crept 9 mm down the pads
    else:
        assert run.slip == pytest.approx(0.1, abs=0.01)  # the gripper rose without it


@pytest.mark.parametrize(
    ("name", "placement"),
    [("box", {}), ("box", {"yaw": 0.3}), ("ball", {}), ("ball", {"offset_across": 0.005})],
)
def test_a_box_and_a_ball_are_grasped_moved_less_than_by_jtc(name, placement):
    from tactile_grasp_controller.simulation.objects import OBJECTS

    def moved(controller):
        setup = GraspSetup(
            OBJECTS[name],
            controller=controller,
            offset=0.01,
            plant_kind="mujoco",
            duration=8.0,
            **placement,
        )
        run = run_grasp(setup)
        return run, np.linalg.norm(run.object_position[-1] - run.object_position[0])

    tactile, tactile_moved = moved("tactile")
    _, baseline_moved = moved("baseline")
    assert baseline_moved > 0.002
    assert tactile_moved < 0.5 * baseline_moved
    assert tactile.outcome[-1] == 1  # FINISH reached its goal on the box or the ball
    assert tactile.rest_diameter == pytest.approx(OBJECTS[name].diameter)


def test_the_one_dimensional_plant_refuses_what_it_cannot_place():
    from tactile_grasp_controller.simulation.objects import BOX

    with pytest.raises(ValueError, match="the 1-D plant has one axis"):
        run_grasp(GraspSetup(BOX, yaw=0.2, duration=0.01))
    with pytest.raises(ValueError, match="the 1-D plant has one axis"):
        run_grasp(GraspSetup(BOX, offset_across=0.01, duration=0.01))
