"""The authors' control logic, as the paper and their public code describe it, written here from
that description to run beside this package's controller in the same harness (a peer, not a
port of their code):

- each finger follows the closing trajectory until its first load-cell sample above f_theta;
  it then stops where it is measured, and its contact is never released;
- once both fingers are in contact, both switch together to a per-finger joint-space PI on
  the force error mapped to a position by Hooke's law, around the measured position where the
  finger stopped: q = q_contact - (Kp e + Ki integral of e), e = (f_goal - f) / k;
- the grasp succeeds at the first instant both forces reach the goal, and the fingers then
  hold their commands.

There is no force closure test, no stale or invalid sample handling, no envelope: what the
paper's own configuration has. Units: N, m, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class AuthorsParameters:
    threshold: float = 0.21  # N, f_theta (the paper's)
    kp: float = 1.9  # 1
    ki: float = 3.2  # 1/s
    stiffness: float = 1000.0  # N/m, k of the object (Table II)
    goal_force: float = 2.0  # N per finger

    def validate(self) -> None:
        for name in ("threshold", "stiffness", "goal_force"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: > 0, got {getattr(self, name)!r}")
        for name in ("kp", "ki"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}: >= 0, got {getattr(self, name)!r}")


class AuthorsController:
    """Two fingers. `update()` returns the joint commands; the attributes give its state."""

    def __init__(self, parameters: AuthorsParameters):
        parameters.validate()
        self.parameters = parameters
        self.contact = [False, False]  # never released
        self.contact_position = [math.nan, math.nan]  # m, measured when contact was felt
        self.integral = [0.0, 0.0]  # m s
        self.delta = [0.0, 0.0]  # m, the PI's output
        self.force_control = False  # both fingers switched together
        self.succeeded = False
        self._held = [math.nan, math.nan]

    def update(self, dt: float, q: list[float], trajectory: list[float], forces: list[float]):
        """One cycle: measured positions `q`, the trajectory's `trajectory`, the latest load
        cell values `forces` (N). Returns the commands (m)."""
        p = self.parameters
        for f in (0, 1):
            if not self.contact[f] and forces[f] > p.threshold:
                self.contact[f] = True
                self.contact_position[f] = q[f]
        if self.succeeded:
            return list(self._held)
        if all(self.contact):
            self.force_control = True
        commands = []
        for f in (0, 1):
            if not self.contact[f]:
                commands.append(trajectory[f])
            elif not self.force_control:
                commands.append(self.contact_position[f])
            else:
                error = (p.goal_force - forces[f]) / p.stiffness
                self.integral[f] += error * dt
                self.delta[f] = p.kp * error + p.ki * self.integral[f]
                commands.append(self.contact_position[f] - self.delta[f])  # closing: q down
        if self.force_control and all(force >= p.goal_force for force in forces):
            self.succeeded = True
            self._held = commands
        return commands

    def phase(self, finger: int) -> int:
        """1 trajectory, 2 stopped at contact, 3 force control (the core's numbering)."""
        if self.force_control:
            return 3
        return 2 if self.contact[finger] else 1
