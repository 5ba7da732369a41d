"""The simulated grasps: determinism, input checks, and the paper's claims as regression guards
with margins."""

import dataclasses

import numpy as np
import pytest
from tactile_grasp_controller.simulation import metrics
from tactile_grasp_controller.simulation.experiments import KI_VALUES, STEP_TIME
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.objects import GLASS_BOTTLE, TAPE_ROLL

from tactile_grasp_controller import _core


def mean_abs_displacement(result, obj, controller):
    return np.mean(
        [abs(t.run.displacement) for t in result.select(object=obj, controller=controller)]
    )


def test_same_seed_same_grasp_other_seed_other_noise():
    setup = GraspSetup(TAPE_ROLL, offset=0.012, duration=3.0, seed=4)
    a, b = run_grasp(setup), run_grasp(dataclasses.replace(setup))
    c = run_grasp(dataclasses.replace(setup, seed=5))
    assert np.array_equal(a.measured_force, b.measured_force)
    assert np.array_equal(a.command, b.command)
    assert not np.array_equal(a.measured_force, c.measured_force)


def test_invalid_setups_are_rejected():
    with pytest.raises(ValueError, match="controller 'jtc'"):
        run_grasp(GraspSetup(TAPE_ROLL, controller="jtc"))
    with pytest.raises(ValueError, match=r"object\.diameter = 0\.2 is wider"):
        run_grasp(GraspSetup(dataclasses.replace(TAPE_ROLL, diameter=0.2)))
    with pytest.raises(ValueError, match="goal_force"):
        run_grasp(GraspSetup(TAPE_ROLL, goal_force=20.0))


def test_tactile_grasp_reaches_its_goal_and_succeeds():
    run = run_grasp(GraspSetup(GLASS_BOTTLE, duration=10.0))
    assert run.outcome[-1] == 1
    assert np.all(np.abs(metrics.smoothed(run)[-1] - 2.0) < 0.1)


def test_bottle_is_barely_moved_by_the_tactile_controller(experiment2):
    tactile = mean_abs_displacement(experiment2, "glass_bottle", "tactile")
    baseline = mean_abs_displacement(experiment2, "glass_bottle", "baseline")
    assert baseline > 0.005
    assert tactile <= 0.3 * baseline


def test_styrofoam_is_too_light_to_be_felt(experiment2):
    tactile = mean_abs_displacement(experiment2, "styrofoam", "tactile")
    baseline = mean_abs_displacement(experiment2, "styrofoam", "baseline")
    assert tactile == pytest.approx(baseline, rel=0.2)
    # No finger felt it before the other one arrived.
    for trial in experiment2.select(object="styrofoam", controller="tactile"):
        events = metrics.events(trial.run)
        assert events.second_contact - events.first_contact < 0.05


def test_tape_roll_is_felt_and_moved_less(experiment2):
    tactile = mean_abs_displacement(experiment2, "tape_roll", "tactile")
    baseline = mean_abs_displacement(experiment2, "tape_roll", "baseline")
    assert tactile < 0.7 * baseline  # the paper: 4.9 mm against 12.3 mm


def test_tape_roll_squeeze(experiment1):
    diameter = TAPE_ROLL.diameter
    for trial in experiment1.select(controller="tactile"):
        assert diameter - trial.run.rest_diameter <= 0.15 * diameter
        assert diameter - trial.run.gap_at_end <= 0.15 * diameter
    for trial in experiment1.select(controller="baseline"):
        assert diameter - trial.run.rest_diameter >= 0.40 * diameter


def test_goal_step_does_not_overshoot_with_a_prompt_sensor():
    """The paper's claim for its force law, with the plant's default 10 ms sensor latency."""
    setup = GraspSetup(
        TAPE_ROLL, mode="hold", goal_force=1.0, goal_schedule=[(STEP_TIME, 2.0)], duration=14.0
    )
    overshoot, settle = metrics.step_response(run_grasp(setup), STEP_TIME, 2.0, until=14.0)
    assert overshoot <= 0.05
    assert settle < 4.0


def test_goal_step_overshoot_stays_bounded_with_the_worlds_latency(experiment3):
    """With the calibrated world's 80 ms the step overshoots by 5-8 % (the report's experiment
    3; docs/simulation_calibration.md): bounded, but not the paper's "without overshooting"."""
    for trial in experiment3.trials:
        overshoot, settle = metrics.step_response(trial.run, STEP_TIME, 2.0, until=14.0)
        assert overshoot <= 0.10, trial.name
        assert settle < 6.0, trial.name


def _drift_after_pushes(run) -> float:
    before = run.object_position[np.searchsorted(run.time, 14.0)]
    return abs(run.object_position[-1] - before)


def test_higher_ki_drifts_further_in_the_papers_configuration(experiment3):
    """The paper's observation (Ki 6.2 gives way further than 3.1), with its configuration."""

    def drift(ki):
        runs = [
            run_grasp(dataclasses.replace(t.run.setup, controller="paper"))
            for t in experiment3.select(ki=f"ki{ki}")
        ]
        return np.mean([_drift_after_pushes(r) for r in runs])

    assert drift(KI_VALUES[1]) > drift(KI_VALUES[0])


def test_a_held_frame_keeps_the_pushed_object_whatever_the_ki(experiment3):
    """drift_compensation hold: experiment 3's pushes leave the roll within 0.5 mm, with
    either Ki."""
    for trial in experiment3.trials:
        setup = dataclasses.replace(
            trial.run.setup, parameters={"drift_compensation": _core.DriftCompensation.HOLD}
        )
        assert _drift_after_pushes(run_grasp(setup)) <= 0.5e-3, trial.name
