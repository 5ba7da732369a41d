"""Late sensors beyond the paper (issue 12, item 3): FINISH with 80 and 150 ms of latency and
1.5x the calibrated noise, the default configuration (delay_compensation, settle_criterion
window) against the paper's, on both plants."""

from __future__ import annotations

import pytest
from tactile_grasp_controller.simulation import experiments, report


@pytest.mark.parametrize(("plant", "seeds"), [("line", 10), ("mujoco", 3)])
def test_finish_succeeds_within_three_seconds_of_closure_with_late_sensors(plant, seeds):
    result = experiments.run_experiment("latency", seeds, plant=plant, jobs=2)
    for obj in ("tape_roll", "glass_bottle"):
        for latency in experiments.LATENCIES:
            key = f"lat{latency * 1e3:.0f}ms"

            def finished(controller, obj=obj, key=key):
                trials = result.select(o=obj, l=key, c=controller)
                assert len(trials) == seeds
                return sum(report._finish_time(t.run) <= experiments.FINISH_WITHIN for t in trials)

            assert finished("tactile") == seeds, (obj, key)
            assert finished("paper") == 0, (obj, key)
    table = report.latency_table(result)
    assert f"| tape_roll | 150 | 0 of {seeds} |" in table
