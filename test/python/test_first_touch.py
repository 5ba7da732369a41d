"""First touch beyond the paper (issue 12, item 1): the CUSUM and the bounded re-approach of the
default configuration against the paper's threshold, on both plants, ten seeds per case."""

from __future__ import annotations

import numpy as np
import pytest
from tactile_grasp_controller.simulation import experiments, report
from tactile_grasp_controller.simulation.grasp import GraspSetup, make_parameters
from tactile_grasp_controller.simulation.world import load_world

from tactile_grasp_controller import _core

SEEDS = 10


def _moved_mm(result, world: str, controller: str) -> np.ndarray:
    trials = result.select(w=world, c=controller)
    assert len(trials) == SEEDS
    return np.array([abs(t.run.displacement) * 1e3 for t in trials])


@pytest.fixture(scope="module")
def line_result():
    return experiments.run_experiment("first_touch", SEEDS, plant="line", jobs=2)


def test_the_default_configuration_detects_by_cusum_and_bounds_the_reapproach():
    tactile = make_parameters(GraspSetup(None, controller="tactile"))
    paper = make_parameters(GraspSetup(None, controller="paper"))
    assert tactile.contact_detection == _core.ContactDetection.CUSUM
    assert 0 <= tactile.reapproach_distance <= 0.001
    assert paper.contact_detection == _core.ContactDetection.THRESHOLD
    assert paper.reapproach_distance == float("inf")


def test_on_the_line_plant_the_light_touch_no_longer_pushes_the_roll(line_result):
    for world, bound in (("calibrated", 1.5), ("low_friction", 0.8)):
        paper = _moved_mm(line_result, world, "paper")
        tactile = _moved_mm(line_result, world, "tactile")
        assert tactile.mean() <= bound, (world, tactile)
        assert tactile.max() < 5.0  # never the unfelt touch that pushes the whole way
        assert tactile.mean() < 0.5 * paper.mean(), (world, paper, tactile)


def test_on_mujoco_the_roll_moves_under_a_millimetre():
    result = experiments.run_experiment("first_touch", SEEDS, plant="mujoco", jobs=2)
    calibrated = _moved_mm(result, "calibrated", "tactile")
    low = _moved_mm(result, "low_friction", "tactile")
    assert calibrated.mean() <= 1.0, calibrated
    assert low.mean() <= 0.8, low
    assert calibrated.mean() < 0.5 * _moved_mm(result, "calibrated", "paper").mean()
    assert (
        _moved_mm(result, "low_friction", "tactile").mean()
        < _moved_mm(result, "low_friction", "authors").mean()
    )


def test_false_contacts_table_counts_the_detectors_of_both_configurations():
    table = report.false_contacts_table(load_world())
    rows = [r for r in table.splitlines() if r.startswith("| this")]
    assert len(rows) == 2
    paper_counts = [int(c) for c in rows[0].split("|")[3].split(",")]
    cusum_counts = [int(c) for c in rows[1].split("|")[3].split(",")]
    assert "CUSUM" in rows[1] and "sample above" in rows[0]
    assert all(c <= 1 for c in cusum_counts)  # the budget: one in 10 h per sensor
    assert sum(paper_counts) >= 3  # the paper's f_theta at 4.7 sigma: about 5 each
