"""The summary line of `make test` counts what really ran."""

import importlib.util
import sys
from pathlib import Path

SPEC = importlib.util.spec_from_file_location(
    "test_summary", Path(__file__).resolve().parents[2] / "tools" / "test_summary.py"
)
test_summary = importlib.util.module_from_spec(SPEC)
sys.modules["test_summary"] = test_summary  # dataclasses look their module up
SPEC.loader.exec_module(test_summary)

JUNIT = """<?xml version="1.0"?>
<testsuites>
  <testsuite name="s">
    <testcase classname="A" name="ok"/>
    <testcase classname="A" name="ok2"/>
    <testcase classname="A" name="broken"><failure message="x"/></testcase>
    <testcase classname="A" name="skip"><skipped/></testcase>
  </testsuite>
</testsuites>
"""


def test_counts_passes_failures_skips_and_checks(tmp_path):
    (tmp_path / "a.xml").write_text(JUNIT)
    totals = test_summary.summarize(tmp_path, tmp_path / "none", ["lint=pass", "fmt=fail"])
    assert (totals.passed, totals.failed, totals.skipped) == (3, 2, 1)
    assert "a.xml: A.broken" in totals.failures
    assert "fmt" in totals.failures


def test_unreadable_result_file_is_a_failure(tmp_path):
    (tmp_path / "crash.xml").write_text("<testsuite><testcase")
    totals = test_summary.summarize(tmp_path, tmp_path / "none", [])
    assert totals.failed == 1


def test_exit_status_and_skip_note(tmp_path, capsys):
    status = tmp_path / "status.txt"
    status.write_text("missing: controller_interface\n")
    (tmp_path / "a.xml").write_text(JUNIT.replace('<failure message="x"/>', ""))
    assert test_summary.main(["x", str(tmp_path), str(status)]) == 0
    out = capsys.readouterr().out
    assert "plugin and its rostests were skipped, not passed" in out
    assert out.strip().splitlines()[-1] == "3 passed, 0 failed, 1 skipped"
    empty = tmp_path / "empty"
    empty.mkdir()
    assert test_summary.main(["x", str(empty), str(status)]) == 1  # nothing ran
