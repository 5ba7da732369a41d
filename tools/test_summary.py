"""Totals the JUnit files of every suite and the lint checks into one line.

Usage: test_summary.py RESULTS_DIR ROS_CONTROL_STATUS_FILE [name=pass|fail ...]
Prints the failures, a note when the plugin tests were skipped, and last
"N passed, N failed"; exits 1 when anything failed or nothing ran.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Totals:
    passed: int = 0
    failed: int = 0
    skipped: int = 0
    failures: list[str] = field(default_factory=list)


def read_junit(path: Path, totals: Totals) -> None:
    """Adds the test cases of one JUnit file, and one failure for each suite whose errors or
    failures its test cases do not show (a suite that died before its first case, e.g. a rostest
    node whose setUpClass raised, writes errors="1" tests="0" and no case). An unreadable file,
    and a file catkin wrote because a test left none (MISSING-*.xml), count as one failure."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as error:
        totals.failed += 1
        totals.failures.append(f"{path.name}: unreadable result file ({error})")
        return
    failed_before = totals.failed
    for case in root.iter("testcase"):
        name = f"{case.get('classname', '')}.{case.get('name', '')}"
        if failed(case):
            totals.failed += 1
            totals.failures.append(f"{path.name}: {name}")
        elif case.find("skipped") is not None or case.get("status") == "notrun":
            totals.skipped += 1
        else:
            totals.passed += 1
    for suite in suites(root):
        problem = suite_level_problem(suite)
        if problem:
            totals.failed += 1
            totals.failures.append(f"{path.name}: suite {suite.get('name', '?')!r} {problem}")
    if path.name.startswith("MISSING-") and totals.failed == failed_before:
        totals.failed += 1
        totals.failures.append(f"{path.name}: the test wrote no result file")


def failed(case: ET.Element) -> bool:
    return case.find("failure") is not None or case.find("error") is not None


def suites(root: ET.Element) -> list[ET.Element]:
    """Every <testsuite> (gtest and pytest put theirs in a <testsuites> root), or a <testsuites>
    root that holds none."""
    inner = list(root.iter("testsuite"))
    return inner if inner else [root] if root.tag == "testsuites" else []


def suite_level_problem(suite: ET.Element) -> str | None:
    """Why the suite failed beyond its test cases, or None."""
    cases = list(suite.iter("testcase"))
    shown = sum(failed(case) for case in cases)
    declared = count(suite, "errors") + count(suite, "failures")
    direct = [child.tag for child in suite if child.tag in ("failure", "error")]
    if direct:
        return f"has {len(direct)} {'/'.join(sorted(set(direct)))} outside its test cases"
    if declared > shown:
        if not cases:
            return f"ran no test case and reports {declared} errors/failures"
        return f"reports {declared} errors/failures, its test cases show {shown}"
    return None


def count(element: ET.Element, attribute: str) -> int:
    try:
        return int(element.get(attribute, "0"))
    except ValueError:
        return 0


def summarize(results: Path, status_file: Path, checks: list[str]) -> Totals:
    totals = Totals()
    for path in sorted(results.rglob("*.xml")):
        read_junit(path, totals)
    for check in checks:
        name, _, verdict = check.partition("=")
        if verdict == "pass":
            totals.passed += 1
        else:
            totals.failed += 1
            totals.failures.append(name)
    return totals


def main(argv: list[str]) -> int:
    results, status_file, checks = Path(argv[1]), Path(argv[2]), argv[3:]
    totals = summarize(results, status_file, checks)
    for failure in totals.failures:
        print(f"FAILED {failure}")
    status = status_file.read_text().strip() if status_file.exists() else "missing: unknown"
    if status.startswith("missing"):
        print(
            "NOTE: ros_control is not installed "
            f"({status.removeprefix('missing: ')}): the plugin and its rostests were "
            "skipped, not passed."
        )
    line = f"{totals.passed} passed, {totals.failed} failed"
    if totals.skipped:
        line += f", {totals.skipped} skipped"
    print(line)
    return 1 if totals.failed or totals.passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
