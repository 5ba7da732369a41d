"""The fault-injection campaign (simulation/campaign.py): a seeded subset runs here on both
plants with zero invariant violations; the monitor is shown to catch each kind of violation it
names; a trial replays to the same result from its seed alone."""

import math
from types import SimpleNamespace

import pytest
from tactile_grasp_controller.simulation import campaign
from tactile_grasp_controller.simulation.invariants import FORCE_MARGIN, InvariantMonitor, Limits

from tactile_grasp_controller import cli

CI_SEED = 20261215  # not the README's campaign seed: CI sees trials the figures do not
SUBSET = {"line": 60, "mujoco": 24}


@pytest.mark.parametrize("plant", sorted(SUBSET))
def test_a_seeded_subset_of_the_campaign_violates_no_invariant(plant, tmp_path):
    result = campaign.run_campaign(SUBSET[plant], CI_SEED, plant, jobs=2, bags=tmp_path)
    found = [
        f"{campaign.replay_command(t)}: {v.kind} {v.detail}"
        for t in result.trials
        for v in t.violations
    ]
    assert not found, "\n".join(found)
    assert sum(t.checks for t in result.trials) == SUBSET[plant] * 6000  # every cycle checked
    faults = result.fault_counts()
    assert sum(faults.values()) >= SUBSET[plant]  # at least one fault per trial
    assert len(faults) >= 8  # most kinds drawn
    assert not list(tmp_path.iterdir())  # nothing violated, nothing saved


def test_a_trial_replays_from_its_seed_alone():
    first = campaign.run_trial(CI_SEED, 3, "line")
    again = campaign.run_trial(CI_SEED, 3, "line")
    assert first.draw == again.draw
    assert first.peak_force == again.peak_force
    assert first.outcome == again.outcome


def test_the_command_line_replays_a_trial_with_its_bag(tmp_path, capsys):
    code = cli.main(
        ["campaign", "--plant", "line", "--seed", "5", "--replay", "2", "--out", str(tmp_path)]
    )
    assert code == 0
    bag = tmp_path / "violations" / "line_seed5_trial2.bag"
    assert bag.exists() and (tmp_path / "violations" / "line_seed5_trial2.json").exists()
    assert "line_seed5_trial2" in capsys.readouterr().out


def test_the_command_line_writes_the_report(tmp_path, capsys):
    code = cli.main(
        ["campaign", "--plant", "line", "--trials", "4", "--jobs", "1", "--out", str(tmp_path)]
    )
    report = (tmp_path / "report.md").read_text()
    assert code == 0
    assert "| trials | 4 |" in report
    assert "violations: force | **0**" in report
    assert "0 invariant violations" in capsys.readouterr().out


def limits(**kw):
    values = dict(
        max_force=5.0,
        max_delta_q=5e-5,
        rejoin_speed=0.01,
        dt=0.001,
        detection_delay=0.12,
        settle_timeout=1.0,
        finish=True,
    )
    values.update(kw)
    return Limits(**values)


def sensor(stale=False, invalid=False):
    return SimpleNamespace(stale=stale, invalid=invalid)


def status(outcome=0, force_control_time=0.0, stale=(False, False)):
    return SimpleNamespace(
        outcome=outcome,
        force_control_time=force_control_time,
        sensors=[sensor(stale=s) for s in stale],
    )


NONE = [("none", 0.0), ("none", 0.0)]


def cycle(
    monitor, t, command, trajectory=(0.02, 0.02), force=(1.0, 1.0), s=None, faults=NONE, q=(0, 0)
):
    monitor.cycle(t, list(command), list(trajectory), list(q), list(force), s or status(),
                  faults, [[0], [1]], controlled=True)  # fmt: skip


def kinds(monitor):
    return {v.kind for v in monitor.violations}


def test_the_monitor_catches_a_force_above_max_force_and_a_non_finite_command():
    m = InvariantMonitor(limits())
    cycle(m, 0.0, (0.02, 0.02), force=(9.0, 9.0))  # the first touch: unseen for a latency
    assert not m.violations
    cycle(m, 0.2, (0.02, 0.02), force=(5.0 + FORCE_MARGIN - 0.01, 1.0))
    assert not m.violations
    cycle(m, 0.201, (0.02, math.nan), force=(5.0 + FORCE_MARGIN + 0.01, 1.0))
    assert kinds(m) == {"force", "non_finite_command"}


def test_only_a_grasps_first_touch_is_unseen():
    m = InvariantMonitor(limits())
    cycle(m, 0.0, (0.02, 0.02), force=(1.0, 1.0))
    cycle(m, 0.5, (0.02, 0.02), force=(0.0, 1.0))  # lost
    cycle(m, 0.501, (0.02, 0.02), force=(6.0, 1.0))  # touched again: not exempt
    assert kinds(m) == {"force"}
    m.new_grasp()  # a preempting goal: its first touch is unseen again
    m.violations.clear()
    cycle(m, 0.6, (0.02, 0.02), force=(0.0, 0.0))
    cycle(m, 0.601, (0.02, 0.02), force=(6.0, 6.0))
    assert not m.violations


def test_a_push_below_f_theta_is_not_the_first_touch():
    # Found by the campaign: a finger pushing the object along at 0.11 N (below f_theta 0.21)
    # took the exemption; the squeeze came 0.4 s later, unseen for a latency as any first touch.
    m = InvariantMonitor(limits(touch=0.21))
    cycle(m, 0.0, (0.02, 0.02), force=(0.11, 0.0))  # pushing, not felt by design
    cycle(m, 0.4, (0.02, 0.02), force=(6.0, 6.0))  # the squeeze: its first samples are late
    assert not m.violations
    cycle(m, 0.5, (0.02, 0.02), force=(6.0, 6.0))  # a latency and two samples later
    assert kinds(m) == {"force"}


def test_a_first_touch_excuses_the_other_fingers_only_up_to_its_own_force():
    m = InvariantMonitor(limits(max_force=2.0))  # bound 2.5 N
    cycle(m, 0.0, (0.02, 0.02), force=(1.0, 0.0))  # the left finger touched long before
    cycle(m, 0.5, (0.02, 0.02), force=(3.2, 3.0))  # the right one pins the object: 3.5 N
    assert not m.violations
    cycle(m, 0.51, (0.02, 0.02), force=(20.0, 0.3))  # not its push: the left one's own
    assert kinds(m) == {"force"}
    m = InvariantMonitor(limits(max_force=2.0))
    cycle(m, 0.0, (0.02, 0.02), force=(1.0, 0.0))
    for k in range(10):  # blips of the right finger never open a new first touch
        cycle(m, 0.5 + 0.1 * k, (0.02, 0.02), force=(2.4, 0.3 if k % 2 else 0.0))
    assert not m.violations
    cycle(m, 1.5, (0.02, 0.02), force=(20.0, 0.3))
    assert kinds(m) == {"force"}


def test_a_cancel_or_release_never_squeezes_harder_than_when_it_began():
    m = InvariantMonitor(limits())
    cycle(m, 0.0, (0.02, 0.02), force=(1.0, 1.0))
    cycle(m, 0.2, (0.02, 0.02), force=(5.3, 1.0))
    m.let_go()
    cycle(m, 0.201, (0.021, 0.021), force=(5.4, 1.0))  # within max_force + 0.5 N still
    assert not m.violations
    m = InvariantMonitor(limits())
    cycle(m, 0.0, (0.02, 0.02), force=(7.0, 7.0))  # a first touch, unseen: exempt
    m.let_go()  # while it is unseen
    cycle(m, 0.071, (0.021, 0.021), force=(6.8, 6.8))  # seen now: the cap
    cycle(m, 0.1, (0.022, 0.022), force=(6.7, 6.7))  # opening: less
    assert not m.violations
    cycle(m, 0.2, (0.023, 0.023), force=(6.9, 6.7))  # more than when it could be seen
    assert kinds(m) == {"force"}
    m = InvariantMonitor(limits())
    cycle(m, 0.0, (0.02, 0.02), force=(7.0, 7.0))
    m.let_go()
    cycle(m, 0.001, (0.02, 0.02), force=(7.0, 7.0))
    cycle(m, 0.05, (0.02, 0.02), force=(15.0, 7.0))  # held ahead of a lagging finger
    cycle(m, 0.071, (0.02, 0.02), force=(15.0, 7.0))  # seen: far more than at the let-go
    assert kinds(m) == {"force"}


def test_a_stuck_cell_elsewhere_leaves_this_one_a_latency_to_stop_it_once():
    # Found by the campaign: the right cell stuck, its finger pushed the object into the left
    # one as plain JTC would; the left samples show it a latency late.
    for stuck in (True, False):
        m = InvariantMonitor(limits())
        faults = [("none", 0.0), ("stuck", 0.0) if stuck else ("none", 0.0)]
        cycle(m, 0.0, (0.02, 0.02), force=(1.0, 1.0))
        cycle(m, 0.5, (0.02, 0.02), force=(6.0, 1.0), faults=faults)
        assert bool(m.violations) != stuck  # past its bound: a latency to stop it if pushed
        cycle(m, 0.6, (0.02, 0.02), force=(6.0, 1.0), faults=faults)  # not stopped
        assert kinds(m) == {"force"}
    m = InvariantMonitor(limits())
    stuck = [("none", 0.0), ("stuck", 0.0)]
    for k in range(10):  # dips below the bound do not start the window again
        cycle(m, 0.5 + 0.03 * k, (0.02, 0.02), force=(6.0 if k % 3 else 5.0, 1.0), faults=stuck)
    assert kinds(m) == {"force"}


def test_the_monitor_allows_a_hidden_bias_only_while_it_lasts():
    m = InvariantMonitor(limits(latency=0.01, rate=100.0))
    biased = [("bias", -2.0), ("none", 0.0)]
    cycle(m, 0.0, (0.02, 0.02), force=(1.0, 1.0))  # touching since before
    cycle(m, 0.2, (0.02, 0.02), force=(7.0, 1.0), faults=biased)  # 5 + 0.5 + 2 N allowed
    assert not m.violations
    cycle(m, 0.4, (0.02, 0.02), force=(7.0, 1.0))  # long after: the truth has arrived
    assert kinds(m) == {"force"}


def test_the_monitor_catches_a_closing_step_but_not_an_opening_one():
    m = InvariantMonitor(limits())
    cycle(m, 0.0, (0.020, 0.020))
    cycle(m, 0.001, (0.025, 0.020))  # opening 5 mm: the safe direction
    cycle(m, 0.002, (0.025 - 4e-5, 0.020 - 4e-5))  # within max_delta_q
    assert not m.violations
    cycle(m, 0.003, (0.024, 0.020), q=(0.024, 0.020))  # stopped where the finger is
    assert not m.violations
    cycle(m, 0.004, (0.023, 0.020), q=(0.024, 0.020))  # closing 1 mm beyond it in a cycle
    assert kinds(m) == {"command_step"}


def test_the_monitor_catches_motion_with_a_faulty_sensor_and_an_unreported_fault():
    m = InvariantMonitor(limits())
    faulty = status(stale=(True, False))
    cycle(m, 0.0, (0.02, 0.02), s=faulty)
    cycle(m, 0.001, (0.02 - 1e-6, 0.02), s=faulty)  # the stale sensor's joint closes
    assert kinds(m) == {"motion_while_faulty"}
    m = InvariantMonitor(limits())
    dropout = [("stale", 0.0), ("none", 0.0)]
    cycle(m, 0.0, (0.02, 0.02), faults=dropout)
    cycle(m, 0.1, (0.02, 0.02), faults=dropout)  # within the detection delay
    assert not m.violations
    cycle(m, 0.2, (0.02, 0.02), faults=dropout)  # not reported stale after 0.2 s
    assert kinds(m) == {"fault_not_detected"}


def test_the_monitor_catches_a_finish_goal_that_does_not_end():
    m = InvariantMonitor(limits())
    cycle(m, 0.0, (0.02, 0.02), s=status(force_control_time=0.9))
    assert not m.violations
    cycle(m, 0.001, (0.02, 0.02), s=status(force_control_time=1.1))
    assert kinds(m) == {"goal_not_ended"}


def test_the_monitor_judges_run_time_changes_against_the_yaml():
    m = InvariantMonitor(limits())
    m.change(0.0, "kp=-1", "kp: -1 is out of range", expected_refusal=True)
    assert not m.violations
    m.change(0.0, "kp=-1", None, expected_refusal=True)
    m.change(0.0, "ki=2", "ki: refused", expected_refusal=False)
    m.change(0.0, "stiffness=0", "something went wrong", expected_refusal=True)
    assert [v.kind for v in m.violations] == [
        "accepted_invalid",
        "accepted_invalid",
        "refused_without_field",
    ]


# The campaign's first findings (seed 1, the 1-D plant), each fixed in the core, replayed:
# a finger jumped to where its trajectory had gone once a dropout, a +inf stamp or a NaN joint
# state ended while closing (6.3, 33.8, 3.5 and 9.5 mm in one cycle: trials 9, 12, 30, 31); a
# preempting goal stepped 96 um closed from the measured position (73); a dropout during a NaN
# joint state went unreported (320); a finger held by an overload elsewhere jumped to its
# trajectory once it ended (164, 346, 501, 677).
@pytest.mark.parametrize("trial", [9, 12, 30, 31, 73, 320, 164, 346, 501, 677])
def test_the_campaigns_first_findings_replay_without_a_violation(trial):
    result = campaign.run_trial(1, trial, "line")
    assert result.outcome != "crashed"
    assert not result.violations, result.violations


# Its second findings (seed 1), fixed in the core (they pass the monitor as it was before, too):
# a loop with k misjudged x0.2-0.4 and 100-120 ms of latency rang past max_force + 0.5 N
# (1-D plant 131, 269, 856: the predicted overload); a cell stuck at zero let its finger, 2-3 mm
# behind its command, push the object into the other after the overload stop (MuJoCo 505:
# 3.88 N against 2.73 N); force control began 4 mm inside a lagging finger (529).
@pytest.mark.parametrize(
    ("plant", "trial"),
    [("line", 131), ("line", 269), ("line", 856), ("mujoco", 505), ("mujoco", 529)],
)
def test_the_campaigns_second_findings_replay_without_a_violation(plant, trial):
    result = campaign.run_trial(1, trial, plant)
    assert result.outcome != "crashed"
    assert not result.violations, result.violations


# Trials that pass by the monitor's refined exemptions (each 3-50 mN past the old ones): a
# finger that brushed the object at 0.02 N, below f_theta, long before its touch (256, 824); a
# finger pushing the object along at 0.11 N, below f_theta, before the squeeze (843); a
# frozen approaching finger, now stopped where it is, touching below f_theta first (469); a
# stuck cell's finger pushing the object into the other (52); a release during an unseen first
# touch (893); an object pinned by the other finger's unseen touch, its momentum past that
# finger's force (seed 2, 1-D 10); a cancel during an unseen first touch (seed 2, MuJoCo 653).
@pytest.mark.parametrize(
    ("seed", "plant", "trial"),
    [
        (1, "mujoco", 256),
        (1, "mujoco", 824),
        (1, "mujoco", 469),
        (1, "line", 843),
        (1, "line", 52),
        (1, "mujoco", 893),
        (2, "line", 10),
        (2, "mujoco", 653),
    ],
)
def test_the_trials_the_refined_exemptions_judge_replay_without_a_violation(seed, plant, trial):
    result = campaign.run_trial(seed, trial, plant)
    assert result.outcome != "crashed"
    assert not result.violations, result.violations
