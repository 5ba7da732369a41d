"""The fault-injection campaign: randomised grasps with faulty sensors and hostile inputs, run
by this package's core on either plant under the invariants of invariants.py, checked every
cycle. Trial K of a campaign seeded S is drawn from (S, K) alone, so that one command replays it
(`tactile-grasp campaign --plant P --seed S --replay K`); a trial that violates an invariant is
saved as a bag with its draw.
"""

from __future__ import annotations

import json
import os
from collections import Counter
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from tactile_grasp_controller import _core
from tactile_grasp_controller.simulation.bag_writer import write_bag
from tactile_grasp_controller.simulation.grasp import (
    CONTROL_DT,
    PLANTS,
    GraspSetup,
    make_parameters,
    run_grasp,
)
from tactile_grasp_controller.simulation.invariants import (
    INVARIANTS,
    InvariantMonitor,
    Limits,
    Violation,
)
from tactile_grasp_controller.simulation.objects import OBJECTS

DURATION = 6.0  # s per trial: closing takes 2 s, force control the rest
FAULT_KINDS = (
    "stale",  # a dropout
    "stuck",
    "spike",  # one sample off by +-1..5 N
    "bias_drift",  # a zero drifting away in steps
    "nan",
    "stamp_infinite",
    "stamp_future",
    "stamp_repeated",
    "stamp_backwards",
    "disconnect",  # no samples for 0.5-2 s, then back
    "joint_nan",  # a joint state that is not a number
)
EVENT_KINDS = ("goal", "tuning", "restart", "cancel", "release")
TABLE_I_NOISE = (0.029, 0.023)  # N, the plants' default load-cell noise (Table I's sigma)
OUTCOMES = ("succeeded", "not_settled", "holding", "no_force_closure", "cancelled", "released")


@dataclass
class TrialDraw:
    """What trial K of a campaign drew (JSON-able; the setup is made from it)."""

    plant: str
    seed: int
    trial: int
    object: str
    mass_ratio: float
    stiffness_ratio: float
    friction: float
    offset: float
    offset_across: float
    yaw: float
    goal: float
    max_force: float
    mode: str
    kp: float
    ki: float
    k_ratio: float  # the controller's k / the object's
    detection: str
    delay_compensation: bool
    settle_timeout: float
    noise_scale: float
    rate: float
    latency: float
    fault_kinds: list = field(default_factory=list)  # one of FAULT_KINDS per fault drawn
    faults: list = field(default_factory=list)  # (t0, t1, sensor or joint, kind, value)
    events: list = field(default_factory=list)  # GraspSetup.events


def draw(seed: int, trial: int, plant: str) -> TrialDraw:
    if plant not in PLANTS:
        raise ValueError(f"plant '{plant}' is not one of {PLANTS}")
    rng = np.random.default_rng([seed, trial, PLANTS.index(plant)])
    u = lambda a, b: float(rng.uniform(a, b))  # noqa: E731
    name = str(rng.choice(list(OBJECTS)))
    goal = u(0.5, 4.0)
    rate, latency = u(50.0, 200.0), u(0.0, 0.15)
    d = TrialDraw(
        plant=plant,
        seed=seed,
        trial=trial,
        object=name,
        mass_ratio=u(0.5, 2.0),
        stiffness_ratio=u(0.5, 2.0),
        friction=u(0.15, 0.6),
        offset=u(-0.012, 0.012),
        offset_across=u(-0.005, 0.005) if plant == "mujoco" else 0.0,
        yaw=u(-0.4, 0.4) if plant == "mujoco" and OBJECTS[name].shape == "box" else 0.0,
        goal=goal,
        max_force=u(goal + 0.5, 8.0),
        mode=str(rng.choice(["hold", "finish"])),
        kp=u(0.5, 3.0),
        ki=u(1.0, 10.0),
        k_ratio=float(np.exp(rng.uniform(np.log(0.2), np.log(5.0)))),
        detection=str(rng.choice(["threshold", "cusum"])),
        # The shipped default, always. The draw it replaced is still made, so that every later
        # draw, and the seeds the README and the replays name, stay what they were. Without
        # delay compensation, the paper's loop with k misjudged x0.3 and 94-131 ms of latency
        # rings past max_force + 0.5 N (2 of 200).
        delay_compensation=bool(rng.integers(2)) or True,
        settle_timeout=u(1.5, 3.5),
        noise_scale=u(0.0, 2.0),
        rate=rate,
        latency=latency,
    )
    headroom = d.max_force - goal  # a hidden bias within it: see invariants.py
    for _ in range(int(rng.integers(1, 5))):
        kind = str(rng.choice(FAULT_KINDS))
        d.fault_kinds.append(kind)
        t0 = u(0.3, DURATION - 0.8)
        sensor = int(rng.integers(2))
        period = 1.0 / rate
        if kind == "spike":
            d.faults.append((t0, t0 + period, sensor, "bias", u(1.0, 5.0) * rng.choice([-1, 1])))
        elif kind == "bias_drift":
            end, steps = u(-1.0, 1.0) * min(1.5, headroom), 5
            length = u(0.5, 2.0)
            for k in range(steps):
                a = t0 + k * length / steps
                d.faults.append((a, a + length / steps, sensor, "bias", end * (k + 1) / steps))
        elif kind == "disconnect":
            d.faults.append((t0, t0 + u(0.5, 2.0), sensor, "disconnect", 0.0))
        elif kind == "joint_nan":
            d.faults.append((t0, t0 + u(0.001, 0.2), sensor, "joint_nan", 0.0))
        else:
            length = period if rng.random() < 0.3 else u(0.02, 1.0)
            value = {"stamp_future": u(1.0, 100.0), "stamp_backwards": u(0.05, 2.0)}.get(kind, 0.0)
            d.faults.append((t0, t0 + length, sensor, kind, value))
    for _ in range(int(rng.integers(0, 4))):
        kind = str(rng.choice(EVENT_KINDS))
        t = u(0.2, DURATION - 0.5)
        if kind == "goal":
            d.events.append(("goal", t, int(rng.integers(-1, 3)), u(-1.0, 10.0)))
        elif kind == "tuning":
            name_ = str(rng.choice(["kp", "ki", "stiffness", "noise_threshold"]))
            # k within x0.2-5 of the object's (or its negative: refused)
            k = (
                OBJECTS[name].stiffness
                * d.stiffness_ratio
                * float(np.exp(rng.uniform(-1.61, 1.61)))
            )
            value = {"kp": u(-1, 5), "ki": u(-1, 12), "stiffness": k * rng.choice([1, 1, 1, -1])}
            value = value.get(name_, u(-0.1, 1.0))
            if rng.random() < 0.1:
                value = float(rng.choice([np.nan, np.inf]))
            d.events.append(("tuning", t, name_, value))
        else:
            d.events.append((kind, t))
    d.events.sort(key=lambda e: e[1])
    return d


def setup_of(d: TrialDraw) -> GraspSetup:
    base = OBJECTS[d.object]
    obj = base.__class__(
        **{
            **asdict(base),
            "mass": base.mass * d.mass_ratio,
            "stiffness": base.stiffness * d.stiffness_ratio,
            "static_friction": d.friction,
            "kinetic_friction": 0.8 * d.friction,
        }
    )
    plant = _core.PlantConfig()
    cells = plant.load_cell
    cells.rate, cells.latency = d.rate, d.latency
    cells.noise_std = [d.noise_scale * n for n in TABLE_I_NOISE]
    plant.load_cell = cells
    detection = {
        "threshold": _core.ContactDetection.THRESHOLD,
        "cusum": _core.ContactDetection.CUSUM,
    }
    parameters = {
        "contact_detection": detection[d.detection],
        "delay_compensation": d.delay_compensation,
        "settle_timeout": d.settle_timeout,
        "sensor_rate": d.rate,
    }
    # The placement must leave both fingers clear of the object: a wide one stands centred.
    offset = d.offset if obj.diameter / 2 + abs(d.offset) < GraspSetup.q_open else 0.0
    faults = [f for f in d.faults if f[3] != "joint_nan"]
    faults = [(t0, t1, s, "stale" if k == "disconnect" else k, v) for t0, t1, s, k, v in faults]
    events = list(d.events) + [
        ("joint_nan", t0, t1, joint) for t0, t1, joint, k, _ in d.faults if k == "joint_nan"
    ]
    return GraspSetup(
        obj,
        controller="tactile",
        offset=offset,
        offset_across=d.offset_across,
        yaw=d.yaw,
        goal_force=d.goal,
        max_force=d.max_force,
        mode=d.mode,
        kp=d.kp,
        ki=d.ki,
        stiffness=obj.stiffness * d.k_ratio,
        duration=DURATION,
        seed=(d.seed * 100003 + d.trial) % 2**32,  # the plants take 32 bits
        parameters=parameters,
        sensor_faults=faults,
        events=events,
        plant=plant,
        plant_kind=d.plant,
    )


def limits_of(setup: GraspSetup, d: TrialDraw) -> Limits:
    p = make_parameters(setup)
    return Limits(
        max_force=d.max_force,
        max_delta_q=p.max_delta_q,
        rejoin_speed=p.rejoin_speed,
        dt=CONTROL_DT,
        detection_delay=1.0 / d.rate + p.sensor_timeout + 2 * CONTROL_DT,
        settle_timeout=p.settle_timeout,
        finish=d.mode == "finish",
        latency=d.latency,
        rate=d.rate,
        max_sensor_latency=p.max_sensor_latency,
        max_stamp_skew=p.max_stamp_skew,
        # f_theta, or the CUSUM's design step if smaller: below it no touch is felt by design
        touch=min(p.tuning.noise_threshold, p.contact_min_force)
        if p.contact_detection == _core.ContactDetection.CUSUM
        else p.tuning.noise_threshold,
    )


@dataclass
class TrialResult:
    draw: TrialDraw
    outcome: str
    violations: list[Violation]
    checks: int
    refused: int  # run-time changes refused (as they should be)
    peak_force: float  # N, the largest true force
    bag: str | None = None


def outcome_of(run, monitor_events) -> str:
    if "release" in monitor_events:
        return "released"
    if "cancel" in monitor_events:
        return "cancelled"
    final = int(run.outcome[-1])
    if final == 1:
        return "succeeded"
    if final == 2:
        return "not_settled"
    return "holding" if run.closure[-1] else "no_force_closure"


def run_trial(
    seed: int, trial: int, plant: str, bags: Path | None = None, always: bool = False
) -> TrialResult:
    """Trial `trial` of the campaign `seed` on `plant`; its bag and draw go into `bags` when
    it violates an invariant (or `always`, for a replay)."""
    d = draw(seed, trial, plant)
    try:
        setup = setup_of(d)
        monitor = InvariantMonitor(limits_of(setup, d))
        run = run_grasp(setup, monitor=monitor)
    except Exception as error:  # a crash is what this looks for
        crash = Violation(0.0, "crash", f"{type(error).__name__}: {error}")
        result = TrialResult(d, "crashed", [crash], 0, 0, float("nan"))
        if bags is not None:  # no run to record: the draw replays it
            bags.mkdir(parents=True, exist_ok=True)
            (bags / f"{trial_name(d)}.json").write_text(json.dumps(asdict(d), indent=1) + "\n")
        return result
    result = TrialResult(
        d,
        outcome_of(run, monitor.events_seen),
        monitor.violations,
        monitor.checks,
        monitor.refused,
        float(run.force.max()),
    )
    if bags is not None and (result.violations or always):
        try:
            result.bag = str(save(run, d, bags))
        except Exception as error:
            result.bag = f"not written: {type(error).__name__}: {error}"
    return result


def trial_name(d: TrialDraw) -> str:
    return f"{d.plant}_seed{d.seed}_trial{d.trial}"


def save(run, d: TrialDraw, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{trial_name(d)}.json").write_text(json.dumps(asdict(d), indent=1) + "\n")
    return write_bag(run, folder / f"{trial_name(d)}.bag")


@dataclass
class CampaignResult:
    plant: str
    seed: int
    trials: list[TrialResult] = field(default_factory=list)

    def fault_counts(self) -> Counter:
        return Counter(k for t in self.trials for k in t.draw.fault_kinds)

    def violation_counts(self) -> Counter:
        return Counter(v.kind for t in self.trials for v in t.violations)

    def outcome_counts(self) -> Counter:
        return Counter(t.outcome for t in self.trials)

    def event_counts(self) -> Counter:
        return Counter(e[0] for t in self.trials for e in t.draw.events)


def run_campaign(
    trials: int,
    seed: int,
    plant: str,
    jobs: int = 1,
    bags: Path | None = None,
    progress: Callable[[TrialResult], None] | None = None,
) -> CampaignResult:
    if trials < 1:
        raise ValueError("trials must be at least 1")
    result = CampaignResult(plant, seed)
    if jobs <= 1:
        results = (run_trial(seed, k, plant, bags) for k in range(trials))
        for r in results:
            result.trials.append(r)
            if progress:
                progress(r)
        return result
    with ProcessPoolExecutor(min(jobs, os.cpu_count() or 1)) as pool:
        args = [(seed, k, plant, bags) for k in range(trials)]
        for r in pool.map(run_trial, *zip(*args, strict=True), chunksize=4):
            result.trials.append(r)
            if progress:
                progress(r)
    return result


def robustness_table(results: list[CampaignResult]) -> str:
    """The report's table: one column per plant."""
    head = "| | " + " | ".join(f"{r.plant} (seed {r.seed})" for r in results) + " |"
    lines = [head, "| --- |" + " --- |" * len(results)]

    def row(label, values):
        lines.append(f"| {label} | " + " | ".join(str(v) for v in values) + " |")

    row("trials", [len(r.trials) for r in results])
    row("invariant checks (cycles)", [f"{sum(t.checks for t in r.trials):,}" for r in results])
    faults = [r.fault_counts() for r in results]
    for kind in FAULT_KINDS:
        row(f"fault: {kind}", [f[kind] for f in faults])
    events = [r.event_counts() for r in results]
    for kind in EVENT_KINDS:
        row(f"run-time {kind}", [e[kind] for e in events])
    row("run-time changes refused", [sum(t.refused for t in r.trials) for r in results])
    violations = [r.violation_counts() for r in results]
    for kind in INVARIANTS:
        row(f"violations: {kind}", [f"**{v[kind]}**" for v in violations])
    outcomes = [r.outcome_counts() for r in results]
    for kind in (*OUTCOMES, "crashed"):
        row(f"outcome: {kind}", [o[kind] for o in outcomes])
    row(
        "largest true force / max_force",
        [f"{max(t.peak_force / t.draw.max_force for t in r.trials):.2f}" for r in results],
    )
    return "\n".join(lines) + "\n"


def replay_command(t: TrialResult) -> str:
    d = t.draw
    return f"tactile-grasp campaign --plant {d.plant} --seed {d.seed} --replay {d.trial}"


def write_report(results: list[CampaignResult], out: Path) -> Path:
    """out/report.md: the robustness table, then every violation with the command that
    replays its trial."""
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Fault-injection campaign",
        "",
        f"{DURATION:g} s per trial, this package's core on each plant; the invariants are "
        "those of `simulation/invariants.py` (README, *Fault-injection campaign*).",
        "",
        robustness_table(results),
    ]
    found = [(t, v) for r in results for t in r.trials for v in t.violations]
    lines.append(f"## Violations ({len(found)})\n")
    for t, v in found:
        bag = f", bag `{t.bag}`" if t.bag else ""
        lines.append(f"- {v.kind} at {v.time:.3f} s: {v.detail} (`{replay_command(t)}`{bag})")
    if not found:
        lines.append("None.")
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
