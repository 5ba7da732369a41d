"""Bad input through the bindings and the plants (issue 13's list): a clear exception naming
what is wrong and the state untouched, or, for a sensor's fault, the safe state: never a crash,
a hang, a silent drop or a larger force."""

import math

import numpy as np
import pytest
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.mujoco_model import SceneSpec
from tactile_grasp_controller.simulation.mujoco_plant import MujocoGripperPlant
from tactile_grasp_controller.simulation.objects import GLASS_BOTTLE

from tactile_grasp_controller import _core, resources

NAN, INF = math.nan, math.inf


def line_plant():
    return _core.GripperPlant(_core.PlantConfig(), 0.03, 0.03)


def mujoco_plant():
    return MujocoGripperPlant(SceneSpec(), 0.04, 0.04)


def controller():
    parameters = _core.parameters_from_yaml_file(str(resources.gripper_config()))
    return _core.GraspController(parameters, resources.gripper_urdf().read_text())


@pytest.mark.parametrize("make", [line_plant, mujoco_plant], ids=["line", "mujoco"])
@pytest.mark.parametrize("finger", [2, -1, 10**8])
@pytest.mark.parametrize(
    "read", ["position", "velocity", "effort", "effort_limit", "contact_force"]
)
def test_every_finger_index_is_checked(make, finger, read):
    with pytest.raises(IndexError, match=rf"finger {finger}: 0 \(left\) or 1 \(right\)"):
        getattr(make(), read)(finger)


@pytest.mark.parametrize("make", [line_plant, mujoco_plant], ids=["line", "mujoco"])
def test_a_sensor_index_is_checked(make):
    plant = make()
    with pytest.raises(IndexError, match=r"load cell 5: 0 \(left\) or 1 \(right\)"):
        plant.sample(5)
    with pytest.raises(IndexError, match="load cell -1"):
        plant.set_sensor_fault(-1, _core.LoadCellFault.NAN)


@pytest.mark.parametrize("make", [line_plant, mujoco_plant], ids=["line", "mujoco"])
@pytest.mark.parametrize(
    "dt, left, message",
    [
        (-0.01, 0.02, "dt = -0.01 s must be in"),
        (0.0, 0.02, "dt = 0 s must be in"),
        (NAN, 0.02, "dt = nan s"),
        (INF, 0.02, "dt = inf s"),
        (1e5, 0.02, r"call step again"),  # 10^9 physics steps that could not be interrupted
        (0.001, NAN, "command_left and command_right must be finite"),
        (0.001, INF, "command_left and command_right must be finite"),
    ],
)
def test_a_bad_step_is_refused_and_changes_nothing(make, dt, left, message):
    plant = make()
    plant.step(0.01, 0.03, 0.03)
    before = (plant.time, plant.position(0), plant.position(1))
    with pytest.raises(ValueError, match=message):
        plant.step(dt, left, 0.02)
    assert (plant.time, plant.position(0), plant.position(1)) == before


@pytest.mark.parametrize("make", [line_plant, mujoco_plant], ids=["line", "mujoco"])
@pytest.mark.parametrize("force", [NAN, INF, -INF])
def test_an_external_force_must_be_finite(make, force):
    plant = make()
    with pytest.raises(ValueError, match="external force must be finite"):
        plant.set_external_force(force)
    plant.step(0.01, 0.03, 0.03)
    assert math.isfinite(plant.object_position)


@pytest.mark.parametrize("rate, latency", [(1000.0, 0.1), (10000.0, 0.49), (100.0, 0.0)])
def test_no_sample_is_dropped_whatever_the_rate_and_latency(rate, latency):
    # Before: at most 64 samples in flight, the rest silently dropped (576 of ~900 at 1 kHz and
    # 0.1 s). Every sample taken is now published, once its latency has passed.
    config = _core.PlantConfig()
    config.load_cell.rate = rate
    config.load_cell.latency = latency
    config.load_cell.noise_std = [0.0, 0.0]
    plant = _core.GripperPlant(config, 0.03, 0.03)
    stamps = set()
    duration, period = 1.0, 1e-4
    for _ in range(round(duration / period)):
        plant.step(period, 0.03, 0.03)
        stamps.add(plant.sample(0).stamp)
    expected = (duration - latency) * rate
    assert len(stamps) == pytest.approx(expected, abs=2)


def test_load_cells_refuse_a_rate_or_latency_they_cannot_serve():
    config = _core.LoadCellConfig()
    for rate, latency in ((0.0, 0.01), (NAN, 0.01), (100.0, -0.01), (100.0, INF), (1e9, 10.0)):
        config.rate, config.latency = rate, latency
        with pytest.raises(ValueError, match="load cells: "):
            _core.LoadCells(config, 1)
    config.rate, config.latency = 1000.0, 0.1
    assert _core.LoadCells(config, 1).capacity >= 100
    cells = _core.LoadCells(config, 1)
    cells.update(0.5, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="never go backwards"):
        cells.update(0.4, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="true forces must be finite"):
        cells.update(0.6, 0.0, NAN, 0.0)


@pytest.mark.parametrize(
    "kind, value",
    [("stamp_future", 0.0), ("stamp_backwards", -1.0), ("stamp_future", NAN), ("bias", INF)],
)
def test_a_stamp_fault_needs_a_positive_offset(kind, value):
    with pytest.raises(ValueError, match="sensor_faults\\[0\\]"):
        GraspSetup(GLASS_BOTTLE, sensor_faults=[(1.0, 2.0, 0, kind, value)]).validate()
    with pytest.raises(ValueError, match="sensor fault 'late': one of none, stale"):
        _core.parse_load_cell_fault("late")


@pytest.mark.parametrize(
    "now, dt, message",
    [
        (NAN, 0.001, "now must be a finite time"),
        (INF, 0.001, "now must be a finite time"),
        (1.0, NAN, "dt must be a finite period above 0 s"),
        (1.0, INF, "dt must be a finite period above 0 s"),
        (1.0, -0.001, "dt must be a finite period above 0 s"),  # unwound the integral
        (1.0, 0.0, "dt must be a finite period above 0 s"),
    ],
)
def test_the_controller_refuses_a_bad_clock(now, dt, message):
    c = controller()
    c.start(0.0, [0.03, 0.03])
    samples = [_core.TactileSample(0.0, 0.0)] * 2
    with pytest.raises(ValueError, match=message):
        c.update(now, dt, [0.03, 0.03], [0.02, 0.02], samples)
    with pytest.raises(ValueError, match="samples must have one per sensor"):
        c.update(0.01, 0.001, [0.03, 0.03], [0.02, 0.02], samples[:1])


def tuning_with(c, **changes):
    tuning = c.tuning
    for name, value in changes.items():
        setattr(tuning, name, value)
    return tuning


@pytest.mark.parametrize(
    "threshold, field",
    [
        (0.05, "release_threshold"),  # at the release threshold (0.05 N)
        (9.0, "max_force"),  # above a sensor's max_force (8 N)
        (3.0, "goal_force"),  # above the goal (1 N)
    ],
)
def test_set_tuning_refuses_what_the_yaml_refuses(threshold, field):
    c = controller()
    before = c.tuning.noise_threshold
    with pytest.raises(_core.InvalidParameters, match=field):
        c.set_tuning(tuning_with(c, noise_threshold=threshold))
    assert c.tuning.noise_threshold == before
    # The same parameters written in the YAML are refused with the same field.
    parameters = _core.parameters_from_yaml_file(str(resources.gripper_config()))
    parameters.tuning = tuning_with(c, noise_threshold=threshold)
    assert any(field in error[0] for error in _core.validate(parameters))


def test_set_goal_force_refuses_a_goal_at_or_below_the_contact_threshold():
    c = controller()
    with pytest.raises(_core.InvalidParameters, match="must be above noise_threshold"):
        c.set_goal_force(0, 0.1)  # below f_theta (0.21 N): never reachable as a grasp
    with pytest.raises(IndexError, match="sensor 5: 0 to 1"):
        c.set_goal_force(5, 1.0)
    c.set_goal_force(0, 1.0)
    # Validated against what is in force: f_theta may not now rise above the new goal.
    with pytest.raises(_core.InvalidParameters, match="goal_force"):
        c.set_tuning(tuning_with(c, noise_threshold=1.5))
    c.set_tuning(tuning_with(c, noise_threshold=0.5))  # below every goal: accepted
    assert c.tuning.noise_threshold == pytest.approx(0.5)


FAULT = (4.0, 5.0)  # s, in phase III


@pytest.mark.parametrize("plant", ["line", "mujoco"])
@pytest.mark.parametrize(
    "kind, value, end",
    [
        ("stamp_infinite", 0.0, FAULT[0] + 0.011),  # one sample stamped +inf
        ("stamp_future", 100.0, FAULT[0] + 0.011),  # one sample 100 s ahead
        ("stamp_future", 100.0, FAULT[1]),  # the driver's clock jumped for a second
        ("stamp_backwards", 1.0, FAULT[1]),
        ("stamp_repeated", 0.0, FAULT[1]),
    ],
)
def test_a_bad_stamp_never_squeezes_harder(plant, kind, value, end):
    # Before: one sample stamped +inf or 100 s ahead froze the left cell at 0 N, never judged
    # stale; the integral drove its finger to the joint limit and pushed the bottle 19.6 mm.
    setup = GraspSetup(
        GLASS_BOTTLE,
        goal_force=2.0,
        mode="hold",
        duration=6.0,
        offset=0.012,
        plant_kind=plant,
        sensor_faults=[(FAULT[0], end, 0, kind, value)],
    )
    run = run_grasp(setup)
    after = run.time >= FAULT[0]
    assert run.force[after].max() < 2.1
    start = np.argmax(after)
    assert abs(run.object_position[-1] - run.object_position[start]) < 0.5e-3
    if end == FAULT[1]:
        # A long fault: the faulted finger closes no further than the noise it was controlling
        # on when the fault began, and once the sensor is judged stale (sensor_timeout) its
        # chain is held while the other goes on.
        during = after & (run.time < end + 0.02)
        noise = np.ptp(run.command[(run.time > FAULT[0] - 0.5) & ~after, 0])
        assert run.command[during, 0].min() >= run.command[start, 0] - noise
        held = (run.time > FAULT[0] + 0.2) & (run.time < FAULT[1])
        assert np.ptp(run.command[held, 0]) == 0.0
        assert np.ptp(run.command[held, 1]) > 0.0
    healed = run.time > FAULT[1] + 0.5
    assert np.abs(run.force[healed].mean(axis=0) - 2.0).max() < 0.15


def test_a_new_grasp_never_starts_from_a_position_that_is_not_a_number():
    c = controller()
    with pytest.raises(ValueError, match="q_measured\\[0\\] is not finite"):
        c.start(0.0, [NAN, 0.03])
    with pytest.raises(ValueError, match="neither a finite q_measured nor a finite q_command"):
        c.start(0.0, [NAN, 0.03], [NAN, 0.03])
    c.start(0.0, [NAN, 0.03], [0.02, 0.03])  # the command last sent stands in
    samples = [_core.TactileSample(0.0, 0.0)] * 2
    assert c.update(0.001, 0.001, [NAN, 0.03], [0.02, 0.02], samples) == [0.02, 0.03]
    c.start(0.01, [0.03, 0.03], [1e6, -1e6])  # a command beyond the joints: within them
    command = c.update(0.011, 0.001, [NAN, NAN], [0.03, 0.03], samples)
    assert command == [0.045, 0.0] and c.status.time_invalid is False
