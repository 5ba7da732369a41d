"""Which joints a grasp controlled and which one carries each sensor, by name: for recordings
without the controller's grasp state (the stock JTC), from `--joints` or the controller's
YAML."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path


def _tokens(name: str) -> set[str]:
    return set(re.split(r"[^A-Za-z0-9]+", name.lower())) - {""}


@dataclass(frozen=True)
class JointMap:
    """The controlled joints and which one carries each sensor, when the recording does not say.

    joints: the controller's joints (empty: the grasp state's, else the goal's).
    sensor_joint: (sensor, joint) pairs; a sensor not listed is on the one controlled joint
    whose name holds the sensor's name as a word (left -> gripper_left_finger_joint)."""

    joints: tuple[str, ...] = ()
    sensor_joint: tuple[tuple[str, str], ...] = ()

    @classmethod
    def parse(cls, text: str) -> JointMap:
        """'j1,j2' (the controlled joints) or 'left=j1,right=j2' (sensors on joints)."""
        items = [item.strip() for item in text.split(",") if item.strip()]
        if not items:
            raise ValueError("--joints: no joint named")
        pairs = [tuple(part.strip() for part in item.split("=", 1)) for item in items]
        if all(len(p) == 2 and all(p) for p in pairs):
            return cls(tuple(j for _, j in pairs), tuple(pairs))
        if any("=" in item for item in items):
            raise ValueError(f"--joints {text!r}: use j1,j2 or sensor=joint,sensor=joint")
        return cls(tuple(items))

    @classmethod
    def from_controller_yaml(cls, path: Path) -> JointMap:
        """The `joints` of a controller's YAML: the grasp parameters (config/tiago_gripper.yaml)
        or a controller_manager file. Of several controllers, the TactileGraspController; if
        none is one, a ValueError naming them (give --joints)."""
        import yaml

        def find(node, name, found):
            if isinstance(node, dict):
                if isinstance(node.get("joints"), list):
                    found.append((name, node))
                for key, value in node.items():
                    find(value, str(key), found)
            return found

        try:
            data = yaml.safe_load(Path(path).read_text())
        except (OSError, yaml.YAMLError) as error:
            raise ValueError(f"{path}: {str(error).splitlines()[0]}") from error
        found = find(data, "", [])
        tactile = [n for n in found if "TactileGraspController" in str(n[1].get("type", ""))]
        if len(tactile) == 1 or len(found) == 1:
            return cls(tuple(str(j) for j in (tactile or found)[0][1]["joints"]))
        if not found:
            raise ValueError(f"{path}: no `joints` list in it")
        names = ", ".join(name or "(top level)" for name, _ in found)
        raise ValueError(
            f"{path}: several controllers with joints ({names}) and no single "
            "TactileGraspController among them: give --joints"
        )

    def joint_of(self, sensor: str, joints: Sequence[str]) -> str | None:
        for s, j in self.sensor_joint:
            if s == sensor:
                return j
        words = _tokens(sensor)
        matches = [j for j in joints if words and words <= _tokens(j)]
        return matches[0] if len(matches) == 1 else None


NO_JOINT_MAP = JointMap()  # the recording says which joints
