"""Drift beyond the paper (issue 12, item 4): drift_compensation hold keeps the object where the
squeeze left it (in HOLD), on both plants: experiment 3's pushes leave the tape roll within
0.5 mm of where the grasp held it before them, where the paper's configuration (and the
default, none) lets it go by more than 1 mm, and a 4 N goal with the object off-centre is not
reached by pushing it more than 1 mm (on the 1-D plant in FINISH too with `always`)."""

from __future__ import annotations

import numpy as np
import pytest
from tactile_grasp_controller.simulation import experiments, report


@pytest.mark.parametrize(("plant", "seeds"), [("line", 3), ("mujoco", 1)])
def test_the_held_frame_keeps_the_object_where_it_was_grasped(plant, seeds):
    result = experiments.run_experiment("drift", seeds, plant=plant, jobs=2)

    def moved(obj, case, variant):
        trials = result.select(o=obj, m=case, c=variant)
        assert len(trials) == seeds
        measure = report._moved_by_pushes if case == "pushes" else report._moved_after_closure
        return [measure(t.run) for t in trials]

    assert max(moved("tape_roll", "pushes", "hold")) <= 0.5e-3
    assert np.mean(moved("tape_roll", "pushes", "paper")) > 1e-3
    assert np.mean(moved("tape_roll", "pushes", "tactile")) > 1e-3  # the default: none
    for t in result.select(o="tape_roll", m="pushes", c="hold"):
        assert abs(report._end_force(t.run) - 2.0) < 0.15  # the goal held, not given up
    for obj in ("tape_roll", "glass_bottle"):
        assert max(moved(obj, "offcentre_hold", "hold")) <= 1e-3, obj
        if plant == "line":  # where the far finger is stuck at its limit: 0.14 against 6 mm
            # with `always` FINISH does not push the object to reach the goal (on MuJoCo's
            # compliant servo it moves it 0.49 mm against 0.62 over ten seeds, not on every one)
            assert max(moved(obj, "offcentre_finish", "always")) <= 1e-3, obj
        for t in result.select(o=obj, m="offcentre_hold", c="hold"):
            assert t.run.force.max() <= 8.0  # max_force
    table = report.drift_table(result)
    assert "| experiment 3's pushes, HOLD |" in table
