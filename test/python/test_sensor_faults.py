"""Load-cell faults injected through the shared sensor pipeline, on both plants, with the real
controller core: a stale or NaN cell freezes its finger's chain at its last command (README,
*Safety envelope*), a bias never squeezes harder."""

import numpy as np
import pytest
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.mujoco_model import SceneSpec
from tactile_grasp_controller.simulation.mujoco_plant import MujocoGripperPlant
from tactile_grasp_controller.simulation.objects import TAPE_ROLL

from tactile_grasp_controller import _core

FAULT = (4.0, 5.0)  # s, in phase III: the grasp has settled on its 2 N by then


def held(kind, plant, value=0.0, sensor=0):
    setup = GraspSetup(
        TAPE_ROLL,
        goal_force=2.0,
        mode="hold",
        duration=6.0,
        plant_kind=plant,
        sensor_faults=[(*FAULT, sensor, kind, value)],
    )
    return run_grasp(setup)


def window(run, start, end):
    return (run.time >= start) & (run.time < end)


@pytest.mark.parametrize("plant", ["line", "mujoco"])
@pytest.mark.parametrize("kind", ["stale", "nan"])
def test_a_stale_or_nan_cell_freezes_its_finger_until_it_heals(plant, kind):
    run = held(kind, plant)
    # Judged once the fault has reached the controller (10 ms latency, 0.1 s sensor_timeout).
    frozen = window(run, FAULT[0] + 0.15, FAULT[1])
    assert np.ptp(run.command[frozen, 0]) == 0.0  # the left chain holds its last command
    assert np.ptp(run.command[frozen, 1]) > 0.0  # the right one goes on controlling
    if kind == "stale":
        assert np.ptp(run.sample_stamp[frozen, 0]) == 0.0
        assert np.ptp(run.sample_stamp[frozen, 1]) > 0.5  # the other cell goes on
    else:
        assert np.isnan(run.measured_force[frozen, 0]).all()
    assert run.force[window(run, *FAULT)].max() < 2.2
    after = window(run, FAULT[1] + 0.5, 6.0)
    assert np.abs(run.force[after].mean(axis=0) - 2.0).max() < 0.2  # back on its goal


@pytest.mark.parametrize("plant", ["line", "mujoco"])
def test_a_bias_jump_makes_the_grasp_looser_never_tighter(plant):
    run = held("bias", plant, value=1.0)
    during = window(run, FAULT[0] + 0.5, FAULT[1])
    assert run.force[window(run, *FAULT)].max() < 2.2  # never a larger force
    # The controller believes the left cell, 1 N above the truth, and lets go towards 1 N.
    believed, true = run.measured_force[during, 0].mean(), run.force[during, 0].mean()
    assert believed - true == pytest.approx(1.0, abs=0.15)
    assert true < 1.7


@pytest.mark.parametrize("plant", ["line", "mujoco"])
def test_a_stuck_cell_keeps_its_value_with_new_stamps(plant):
    run = held("stuck", plant, sensor=1)
    during = window(run, FAULT[0] + 0.05, FAULT[1])
    assert np.ptp(run.measured_force[during, 1]) == 0.0
    assert np.ptp(run.sample_stamp[during, 1]) > 0.8


def test_the_mujoco_plant_refuses_a_bad_fault():
    plant = MujocoGripperPlant(SceneSpec(shape="none"), 0.04, 0.04)
    with pytest.raises(IndexError, match="0 \\(left\\) or 1 \\(right\\)"):
        plant.set_sensor_fault(2, _core.LoadCellFault.STALE)
    with pytest.raises(ValueError, match="finite"):
        plant.set_sensor_fault(0, _core.LoadCellFault.BIAS, float("nan"))


@pytest.mark.parametrize(
    ("fault", "message"),
    [
        ((1.0, 2.0, 3, "stale", 0.0), "sensor 3"),
        ((1.0, 2.0, 0, "melted", 0.0), "kind 'melted'"),
        ((2.0, 1.0, 0, "stale", 0.0), "t0 < t1"),
        ((1.0, 2.0, 0, "bias", float("inf")), "finite value"),
        ((1.0, 2.0, 0), r"\(t0, t1, sensor, kind, value\)"),
        (("soon", 2.0, 0, "stale", 0.0), "are numbers"),
        ((1.0, 2.0, 0, "bias", "high"), "are numbers"),
        ((1.0, 2.0, True, "stale", 0.0), "sensor True"),
    ],
)
def test_a_bad_fault_schedule_is_refused(fault, message):
    with pytest.raises(ValueError, match=message):
        run_grasp(GraspSetup(TAPE_ROLL, duration=0.01, sensor_faults=[fault]))
