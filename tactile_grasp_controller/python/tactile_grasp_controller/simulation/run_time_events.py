"""GraspSetup.events applied while a grasp runs, as a robot's user and its drivers would cause
them:

- ("goal", t, sensor, value) and ("tuning", t, field, value): the core's validated setters, as
  the plugin's services call them; a refusal is an answer, not an error of the run;
- ("restart", t): a new goal preempting the running one, closing again from where the
  fingers are commanded;
- ("cancel", t): every joint held, as the plugin holds a cancelled goal: at its command, or
  where it is if still on its trajectory (JTC's hold);
- ("release", t): the fingers open along a trajectory the core does not see, as the plugin
  hands a non-grasp trajectory to JTC;
- ("joint_nan", t0, t1, joint): the joint state the core reads is not a number.
"""

from __future__ import annotations

import math

from tactile_grasp_controller import _core

KINDS = ("goal", "tuning", "restart", "cancel", "release", "joint_nan")


def check_events(events) -> None:
    for i, event in enumerate(events):
        if not event or event[0] not in KINDS:
            raise ValueError(f"events[{i}]: the kind is one of {KINDS}")
        sizes = {"goal": 4, "tuning": 4, "joint_nan": 4}
        if len(event) != sizes.get(event[0], 2):
            raise ValueError(f"events[{i}]: a {event[0]} event has {sizes.get(event[0], 2)} items")
        if not (isinstance(event[1], int | float) and math.isfinite(event[1]) and event[1] >= 0):
            raise ValueError(f"events[{i}]: its time is a finite number >= 0 s")


class RunTimeEvents:
    def __init__(self, setup, trajectory_at, monitor=None):
        self.setup = setup
        self.trajectory_at = trajectory_at
        self.monitor = monitor
        self.pending = sorted((e for e in setup.events if e[0] != "joint_nan"), key=lambda e: e[1])
        self.joint_nan = [e[1:] for e in setup.events if e[0] == "joint_nan"]
        self.plan = None  # per finger (start, from, to, duration) once a goal moved it
        self.released = False
        self.cancelled = False

    @property
    def bypassed(self) -> bool:
        """The core does not command the joints (cancelled: held; released: opening)."""
        return self.released or self.cancelled

    def trajectory(self, t: float) -> list[float]:
        if self.plan is None:
            value = self.trajectory_at(t, self.setup)
            return [value, value]
        out = []
        for start, q_from, q_to, duration in self.plan:
            s = 1.0 if duration <= 0 else min(max((t - start) / duration, 0.0), 1.0)
            out.append(q_from + (q_to - q_from) * 0.5 * (1.0 - math.cos(math.pi * s)))
        return out

    def joint_state(self, t: float, q: list[float]) -> list[float]:
        q = list(q)
        for t0, t1, joint in self.joint_nan:
            if t0 <= t < t1:
                q[joint] = math.nan
        return q

    def _move(self, t: float, command: list[float], target: float) -> None:
        # As fast as the setup's closing trajectory moves over its whole travel.
        speed = self.setup.q_open / self.setup.close_time
        self.plan = [(t, c, target, max(abs(c - target) / speed, 0.05)) for c in command]

    def apply(self, t: float, controller, q: list[float], command: list[float]) -> None:
        """Applies every event due at t; `command` is the last command sent."""
        while self.pending and self.pending[0][1] <= t:
            event = self.pending.pop(0)
            kind = event[0]
            if self.monitor is not None:
                self.monitor.events_seen.add(kind)
            if kind == "goal":
                self._setter(t, controller, "goal_force", event[2], event[3])
            elif kind == "tuning":
                self._setter(t, controller, event[2], None, event[3])
            elif kind == "restart":
                controller.start(t, q, command)  # from what was last sent, as the plugin
                if self.monitor is not None:
                    self.monitor.new_grasp()
                self.released = self.cancelled = False
                self._move(t, command, 0.0)
            elif kind == "cancel":
                self.cancelled = True
                # As the plugin holds: a joint the core commands at its command, one still on
                # its trajectory where it is (JTC's hold, stop_trajectory_duration 0).
                joints = controller.status.joints
                held = [
                    q[j] if joints[j].phase == _core.Phase.TRAJECTORY else c
                    for j, c in enumerate(command)
                ]
                self.plan = [(t, h, h, 0.0) for h in held]
                if self.monitor is not None:
                    self.monitor.let_go()
            else:  # release
                self.released, self.cancelled = True, False
                if self.monitor is not None:
                    self.monitor.let_go()
                self._move(t, command, self.setup.q_open)

    def _setter(self, t, controller, name, sensor, value) -> None:
        """A run-time change through the bindings, judged against the YAML's validation of
        the parameters in force with the change made (a sensor that does not exist is always
        refused)."""
        expected = controller.in_force
        if name == "goal_force":
            if sensor in range(len(expected.sensors)):
                what = f"goal_force={value} (sensor {sensor})"
                sensors = expected.sensors
                sensors[sensor].goal_force = value
                expected.sensors = sensors
                refusal = bool(_core.validate(expected))
            else:
                what, refusal = f"sensor={sensor}", True
            change = lambda: controller.set_goal_force(sensor, value)  # noqa: E731
        else:
            what = f"{name}={value}"
            tuning = controller.tuning
            setattr(tuning, name, value)
            expected.tuning = tuning
            refusal = bool(_core.validate(expected))
            change = lambda: controller.set_tuning(tuning)  # noqa: E731
        try:
            change()
            refused = None
        except (ValueError, IndexError) as error:
            refused = str(error)
        if self.monitor is not None:
            self.monitor.refused += refused is not None
            self.monitor.change(t, what, refused, refusal)
