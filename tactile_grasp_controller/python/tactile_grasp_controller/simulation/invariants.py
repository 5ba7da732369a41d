"""The invariants a fault-injection trial is held to, checked every control cycle (README,
*Fault-injection campaign*). Each names what the controller promises whatever its input:

- force: no true contact force above max_force plus FORCE_MARGIN. A cell that lies with a
  plausible value is outside what one normal sensor can see: one that reads b N low (a bias)
  lets any force controller squeeze b N harder, one stuck at a value lets its finger follow
  the trajectory as plain JTC would; while it lies, and for LIE_GRACE after (the latency and
  two samples for the truth to arrive, and the back-off's reaction), the bound on that sensor
  is raised by the bias, or lifted for a stuck one; a finger with a stuck cell pushes the
  object into the others as plain JTC would, so another sensor's force past its bound is
  unseen for as long from the moment it passes it (once per lie). A grasp's first touch of
  each finger is unseen for as long: from the moment its force passes f_theta (the CUSUM's
  design step if smaller: below it no touch is felt by design) until its first samples of the
  touch have arrived, the force is the trajectory's (its speed times the stiffness times the
  latency), which no controller reading the cell can act on, and the other fingers' forces may
  be as large as its largest push so far plus the margin (it pins the object against them,
  its momentum too); later touches are not exempt. A cancel holds the joints and a release
  opens them along its own trajectory from the command in force: from then on no force may
  exceed the larger of its bound and the force at that moment (the force it has, never more),
  or, for a finger let go during an unseen first touch, the force once it can be seen, at most
  the margin above the first;
- non_finite_command: every command is a number;
- command_step: no command closes a finger faster than its trajectory does plus the largest
  per-cycle bound of the core (max_delta_q; a rejoin after contact is slower, rejoin_speed,
  and is not told apart here), except to where the finger already is (stopping it: phase
  II); opening steps are the safe direction and are not bounded;
- motion_while_faulty: while the core reports a sensor stale or invalid, no joint of its chain
  closes;
- fault_not_detected: a fault the core can see (no sample, NaN, a bad stamp) is reported within
  one sample period + sensor_timeout of its publication (the faults act on what the driver
  publishes);
- goal_not_ended: a FINISH grasp ends (settled or not) within settle_timeout of force control;
- refused_without_field / accepted_invalid: a run-time change the YAML would refuse is refused
  with an error naming the field, and one it accepts is accepted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

INVARIANTS = (
    "force",
    "non_finite_command",
    "command_step",
    "motion_while_faulty",
    "fault_not_detected",
    "goal_not_ended",
    "refused_without_field",
    "accepted_invalid",
    "crash",
)
# N over max_force: a force loop with a finite servo and late samples overshoots by a little;
# the overload back-off acts on the measured force, one sample and the latency late.
FORCE_MARGIN = 0.5
# The faults the core can see in the samples themselves (the others, a stuck value, a bias or
# a spike, are plausible forces: only the force invariant applies to them). A stamp ahead by no
# more than max_stamp_skew, or behind by no more than the latency the core accepts, is a late
# sample, not a fault: see Limits.detectable.
ALWAYS_DETECTABLE = {"stale", "nan", "stamp_infinite", "stamp_repeated"}
LIE_GRACE = 0.05  # s, after the latency and two sample periods: the back-off's reaction
TOUCH = 0.02  # N, a touch begins (well below any f_theta, above a resting pad's settling)


@dataclass
class Limits:
    max_force: float  # N, every sensor's
    max_delta_q: float  # m per cycle, in force control
    rejoin_speed: float  # m/s
    dt: float  # s, control cycle
    detection_delay: float  # s, sample period + sensor_timeout
    settle_timeout: float  # s
    finish: bool  # FINISH mode at the start (a tuning change may switch it)
    latency: float = 0.0  # s, the sensor's
    rate: float = 100.0  # Hz, the sensor's
    max_sensor_latency: float = 0.2  # s, the core's
    max_stamp_skew: float = 0.0  # s, the core's
    touch: float = TOUCH  # N, the least force the core's detector is set to feel

    def detectable(self, kind: str, value: float) -> bool:
        """Whether the core can tell an injected (kind, value) from good samples."""
        if kind == "stamp_future":
            return value > self.max_stamp_skew
        if kind == "stamp_backwards":  # every sample older than the core accepts
            return self.latency + value > self.max_sensor_latency + self.max_stamp_skew
        return kind in ALWAYS_DETECTABLE


@dataclass
class Violation:
    time: float
    kind: str
    detail: str


@dataclass
class InvariantMonitor:
    limits: Limits
    violations: list[Violation] = field(default_factory=list)
    checks: int = 0  # cycles checked
    refused: int = 0  # run-time changes refused
    events_seen: set = field(default_factory=set)  # run-time event kinds that happened
    _previous_command: list[float] | None = None
    _previous_trajectory: list[float] | None = None
    _fault_since: dict[int, float] = field(default_factory=dict)
    _lie: dict[int, tuple[float, float]] = field(default_factory=dict)  # until, allowance N
    _touched: dict[int, bool] = field(default_factory=dict)
    _released: dict[int, float] | None = None  # N per sensor when let go (None: not)
    _release_pending: bool = False
    _let_go_force: list = field(default_factory=list)  # N per sensor at the let-go
    _pushed_since: dict[int, float] = field(default_factory=dict)  # s, past its bound
    _unseen_peak: dict[int, float] = field(default_factory=dict)  # N, of an unseen touch
    _unseen_until: dict[int, float] = field(default_factory=dict)  # s, a touch's latency
    _reported: set[tuple[str, int]] = field(default_factory=set)

    def _violate(self, t: float, kind: str, key: int, detail: str) -> None:
        # One report per kind and sensor or joint: a held fault would repeat it every cycle.
        if (kind, key) in self._reported:
            return
        self._reported.add((kind, key))
        self.violations.append(Violation(t, kind, detail))

    def cycle(
        self,
        t: float,
        command: list[float],
        trajectory: list[float],
        position: list[float],
        true_force: list[float],
        status,
        faults: list[tuple[str, float]],
        chains: list[list[int]],
        controlled: bool,
    ) -> None:
        """One cycle. `status` is the core's GraspStatus (None when it does not command:
        cancelled, released); `faults[s]` the (kind, value) injected into sensor s ("none":
        none); `chains[s]` the joints sensor s moves."""
        limits = self.limits
        self.checks += 1
        detectable_fault = [limits.detectable(kind, value) for kind, value in faults]
        grace = limits.latency + 2.0 / limits.rate + LIE_GRACE
        for s, (kind, value) in enumerate(faults):
            # N the sensor hides: the controller squeezes that much harder, unseen.
            hidden = {"bias": max(0.0, -value), "stuck": math.inf}.get(kind)
            if hidden is not None:
                until, before = self._lie.get(s, (-math.inf, 0.0))
                self._lie[s] = (t + grace, max(hidden, before if t <= until else 0.0))
        if self._release_pending:
            self._released = {}  # each sensor's cap, taken when it is first checked
            self._let_go_force = list(true_force)
            self._release_pending = False
        for s, force in enumerate(true_force):
            if force > limits.touch and not self._touched.get(s, False):
                self._unseen_until[s] = t + grace  # the grasp's first touch of this finger
                self._touched[s] = True
                self._unseen_peak[s] = 0.0
        # A finger's first touch, unseen, pins the object against the others: their forces may
        # be as large as its push so far (through the object, its momentum), not larger.
        unseen = [s for s, until in self._unseen_until.items() if t <= until]
        for s in unseen:
            self._unseen_peak[s] = max(self._unseen_peak[s], true_force[s])
        pinned = max((self._unseen_peak[s] for s in unseen), default=-math.inf) + FORCE_MARGIN
        for s, force in enumerate(true_force):
            if s in unseen:
                continue
            until, allowance = self._lie.get(s, (-math.inf, 0.0))
            bound = limits.max_force + FORCE_MARGIN + (allowance if t <= until else 0.0)
            bound = max(bound, pinned)
            if self._released is not None and not unseen:
                # Let go: never more than then (or, let go during an unseen first touch, than
                # once it can be seen, and never more than the margin above then).
                cap = min(self._released.setdefault(s, force), self._let_go_force[s] + FORCE_MARGIN)
                bound = max(bound, cap + 1e-9)
            # Another finger whose cell is stuck pushes as plain JTC would, the object into
            # this one: its samples show that a latency late, and the stop must act by then
            # (once per lie: the window does not start again while it lasts).
            others_stuck = any(
                o != s and t <= until and math.isinf(hidden)
                for o, (until, hidden) in self._lie.items()
            )
            if force <= bound:
                if not others_stuck:
                    self._pushed_since.pop(s, None)
                continue
            since = self._pushed_since.setdefault(s, t)
            if not (others_stuck and t - since <= grace):
                self._violate(t, "force", s, f"sensor {s}: {force:.3f} N > {bound:.3f} N")
        for j, value in enumerate(command):
            if not math.isfinite(value):
                self._violate(t, "non_finite_command", j, f"joint {j}: {value}")
        previous = self._previous_command
        if previous is not None and controlled:
            for j, value in enumerate(command):
                traj_close = max(0.0, self._previous_trajectory[j] - trajectory[j])
                bound = traj_close + max(limits.max_delta_q, limits.rejoin_speed * limits.dt)
                closing = previous[j] - value  # q = 0 is closed
                stops_it = value >= position[j]  # no deeper than the finger already is
                if closing > bound + 1e-12 and not stops_it:
                    self._violate(
                        t, "command_step", j, f"joint {j} closed {closing * 1e6:.1f} um in a cycle"
                    )
        if status is not None:
            self._check_faults(t, command, previous, status, detectable_fault, chains)
            finish_ended = status.outcome != 0  # the core's GraspOutcome: RUNNING is 0
            overdue = status.force_control_time > limits.settle_timeout + 2 * limits.dt
            if limits.finish and overdue and not finish_ended:
                self._violate(t, "goal_not_ended", 0, "FINISH still running")
        self._previous_command = list(command)
        self._previous_trajectory = list(trajectory)

    def _check_faults(self, t, command, previous, status, detectable_fault, chains) -> None:
        for s, sensor in enumerate(status.sensors):
            faulty = sensor.stale or sensor.invalid
            if faulty and previous is not None:
                for j in chains[s]:
                    if command[j] < previous[j] - 1e-12:
                        self._violate(
                            t, "motion_while_faulty", j, f"joint {j} closed with sensor {s} faulty"
                        )
            if detectable_fault[s]:
                since = self._fault_since.setdefault(s, t)
                if not faulty and t - since > self.limits.detection_delay:
                    self._violate(
                        t, "fault_not_detected", s, f"sensor {s}: {t - since:.3f} s unreported"
                    )
            else:
                self._fault_since.pop(s, None)

    def new_grasp(self) -> None:
        """A preempting goal: its first touches are unseen again."""
        self._touched.clear()
        self._released = None

    def let_go(self) -> None:
        """The core stops commanding: a cancel holds the joints, a release opens them along a
        trajectory of their own (the plugin's JTC). From the next cycle no force may exceed the
        larger of its bound and the force at that moment (for a sensor whose first touch is
        unseen then, the force once it can be seen)."""
        self._release_pending = True

    def change(self, t: float, what: str, refused: str | None, expected_refusal: bool) -> None:
        """A run-time change: `refused` is the error text (None: accepted), judged against
        what the YAML's validation says (`expected_refusal`)."""
        if refused is None and expected_refusal:
            self.violations.append(Violation(t, "accepted_invalid", what))
        elif refused is not None and not expected_refusal:
            self.violations.append(Violation(t, "accepted_invalid", f"{what} refused: {refused}"))
        elif refused is not None and what.split("=")[0] not in refused:
            self.violations.append(Violation(t, "refused_without_field", f"{what}: {refused}"))
