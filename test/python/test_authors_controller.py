"""The authors' control logic as the paper describes it, on its own and in the grasp harness
on both plants."""

import math

import pytest
from tactile_grasp_controller.simulation.authors_controller import (
    AuthorsController,
    AuthorsParameters,
)
from tactile_grasp_controller.simulation.grasp import GraspSetup, run_grasp
from tactile_grasp_controller.simulation.objects import TAPE_ROLL

P = AuthorsParameters(threshold=0.21, kp=1.9, ki=3.2, stiffness=1000.0, goal_force=2.0)


def test_a_finger_stops_at_its_first_sample_above_the_threshold_and_never_lets_go():
    c = AuthorsController(P)
    assert c.update(0.001, [0.03, 0.03], [0.02, 0.02], [0.0, 0.0]) == [0.02, 0.02]
    # The left finger feels 0.22 N: it stops where it is measured; the right follows on.
    assert c.update(0.001, [0.025, 0.024], [0.019, 0.019], [0.22, 0.0]) == [0.025, 0.019]
    # Its force falls back to noise: the contact stays (the paper's logic never releases).
    assert c.update(0.001, [0.025, 0.02], [0.018, 0.018], [0.05, 0.0]) == [0.025, 0.018]
    assert c.contact == [True, False] and not c.force_control
    assert [c.phase(0), c.phase(1)] == [2, 1]


def test_both_fingers_switch_together_to_the_pi_and_succeed_when_both_reach_the_goal():
    c = AuthorsController(P)
    c.update(0.001, [0.025, 0.02], [0.02, 0.02], [0.3, 0.0])
    commands = c.update(0.001, [0.025, 0.02], [0.019, 0.019], [0.3, 0.4])  # both in contact
    assert c.force_control and [c.phase(0), c.phase(1)] == [3, 3]
    # Below the goal the PI closes further: q = q_contact - (Kp e + Ki e dt), e = (2 - f) / k.
    e0, e1 = (2.0 - 0.3) / 1000.0, (2.0 - 0.4) / 1000.0
    assert commands == pytest.approx(
        [0.025 - (1.9 * e0 + 3.2 * e0 * 0.001), 0.02 - (1.9 * e1 + 3.2 * e1 * 0.001)]
    )
    assert not c.succeeded
    held = c.update(0.001, [0.024, 0.019], [0.0, 0.0], [2.0, 2.05])  # both at the goal
    assert c.succeeded
    # From then on the commands are held, whatever the forces do.
    assert c.update(0.001, [0.024, 0.019], [0.0, 0.0], [2.5, 1.0]) == held


@pytest.mark.parametrize("field", ["threshold", "stiffness", "goal_force"])
def test_bad_parameters_are_refused(field):
    with pytest.raises(ValueError, match=field):
        AuthorsController(AuthorsParameters(**{field: 0.0}))


@pytest.mark.parametrize("plant", ["line", "mujoco"])
def test_the_authors_logic_grasps_the_tape_roll_in_the_harness(plant):
    run = run_grasp(GraspSetup(TAPE_ROLL, controller="authors", offset=0.012, plant_kind=plant))
    assert run.outcome[-1] == 1 and run.closure.any()
    first = run.outcome.argmax()
    assert (run.measured_force[first] >= 2.0).all()  # the first instant both reached it
    assert run.force[-1] == pytest.approx([2.0, 2.0], abs=0.2)
    assert not math.isnan(run.goal[-1, 0])
