"""A misjudged stiffness beyond the paper (issue 12, item 2): with stiffness_estimation and
proportional_cutoff 2 Hz (experiments.LEARNT) the controller learns k online and low-passes what
its proportional term sees; on both plants, with k from x0.2 to
x5, its grasp force (the fingers' mean) in HOLD jitters at most 1.5 times as much as with the
right k, it flattens the roll no more, and FINISH succeeds within 3 s at 1.5x the noise. The
paper's fixed-k loop rings at x0.2 (the test can fail)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tactile_grasp_controller.simulation import experiments, report
from tactile_grasp_controller.simulation.grasp import GraspSetup, make_parameters

from tactile_grasp_controller import _core


@pytest.mark.parametrize(("plant", "seeds"), [("line", 3), ("mujoco", 1)])
def test_learnt_stiffness_keeps_the_force_loop_stable_for_a_misjudged_k(plant, seeds):
    result = experiments.run_experiment("stiffness", seeds, plant=plant, jobs=2)
    for obj, _ in experiments.STIFFNESS_OBJECTS:

        def trials(mode, ratio, controller, obj=obj):
            chosen = result.select(o=obj.name, m=mode, k=f"k{ratio:g}", c=controller)
            assert len(chosen) == seeds
            return sorted(chosen, key=lambda trial: trial.run.setup.seed)

        right = trials("hold", 1.0, "tactile")
        for ratio in experiments.STIFFNESS_RATIOS:
            for base, t in zip(right, trials("hold", ratio, "tactile"), strict=True):
                assert report.grasp_jitter(t.run) <= 1.5 * report.grasp_jitter(base.run), (
                    obj.name,
                    ratio,
                )
                assert report._deformation(t.run) <= report._deformation(base.run) + 1e-5
                # the learnt k is the object's, within 30 %
                assert abs(t.run.stiffness[-1] / obj.stiffness - 1.0) < 0.3, (obj.name, ratio)
            finished = [report._finish_time(t.run) for t in trials("finish", ratio, "tactile")]
            assert all(x <= experiments.FINISH_WITHIN for x in finished), (obj.name, ratio)
        for base, paper in zip(
            trials("hold", 1.0, "paper"), trials("hold", 0.2, "paper"), strict=True
        ):
            assert report.grasp_jitter(paper.run) > 10 * report.grasp_jitter(base.run)
    table = report.stiffness_table(result)
    assert "| tape_roll | 0.2 | " in table


def test_the_proportional_low_pass_cuts_the_squeezes_jitter_and_every_cutoff_finishes():
    result = experiments.run_experiment("proportional_filter", 3, plant="line", jobs=2)

    def before_step_sd(cutoff):
        runs = [t.run for t in result.select(m="step", c=experiments.cutoff_label(cutoff))]
        assert len(runs) == 3
        window = [
            (r.time >= experiments.FILTER_STEP_TIME - 1.5) & (r.time < experiments.FILTER_STEP_TIME)
            for r in runs
        ]
        # the squeeze's: the fingers' mean force, which the filter acts on
        return np.mean([np.std(r.force[w].mean(axis=1)) for r, w in zip(runs, window, strict=True)])

    assert before_step_sd(2.0) < 0.7 * before_step_sd(math.inf)
    for cutoff in experiments.PROPORTIONAL_CUTOFFS:
        finish = result.select(m="finish", c=experiments.cutoff_label(cutoff))
        assert all(report._finish_time(t.run) <= experiments.FINISH_WITHIN for t in finish)
    assert "| none |" in report.proportional_filter_table(result)


def test_the_paper_configuration_and_the_default_neither_learn_nor_filter():
    """Both are options (README): the experiments judge them through experiments.LEARNT."""
    for controller in ("paper", "tactile"):
        p = make_parameters(GraspSetup(None, controller=controller))
        assert not p.stiffness_estimation and math.isinf(p.proportional_cutoff)
    learnt = make_parameters(GraspSetup(None, parameters=experiments.LEARNT))
    assert learnt.stiffness_estimation and learnt.proportional_cutoff == 2.0


def test_the_estimator_through_the_bindings_finds_k_and_holds_without_excitation():
    parameters = make_parameters(GraspSetup(None))
    tuning = parameters.tuning
    tuning.stiffness = 200.0
    parameters.tuning = tuning
    estimator = _core.StiffnessEstimator(parameters)
    assert estimator.estimate == 200.0
    rng = np.random.default_rng(1)
    for x in np.linspace(0.0, 2e-3, 100):
        estimator.update(x, 0.2 + 1000.0 * x + rng.normal(0.0, 0.045))
    assert estimator.learning and abs(estimator.estimate - 1000.0) < 50.0
    estimator.restart()
    for _ in range(1000):
        estimator.update(1e-3 + rng.normal(0.0, 1e-5), 1.0 + rng.normal(0.0, 0.045))
    assert not estimator.learning and abs(estimator.estimate - 1000.0) < 50.0
