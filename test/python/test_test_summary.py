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


# Result files as the runners write them, copied from real runs (long output trimmed): rosunit
# (a rostest node whose setUpClass or tearDownClass raised), rostest, catkin's MISSING file,
# gtest, pytest, and a writer that puts a suite's error beside its cases.
RESULTS = Path(__file__).resolve().parent / "junit_results"


def totals_of(tmp_path, files):
    """Totals of a results folder holding each fixture under the name its runner gives it."""
    for name, fixture in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text((RESULTS / fixture).read_text())
    return test_summary.summarize(tmp_path, tmp_path / "none", [])


def test_a_rostest_node_that_died_in_set_up_class_is_a_failure(tmp_path):
    totals = totals_of(
        tmp_path,
        {
            "pkg/rostest-test_ros_labjack_publisher.xml": "rostest_ran.xml",
            "pkg/rosunit-labjack_publisher.xml": "rosunit_set_up_class_died.xml",
        },
    )
    assert (totals.passed, totals.failed) == (1, 1)
    assert totals.failures == [
        "rosunit-labjack_publisher.xml: suite 'unittest.suite.TestSuite' ran no test case "
        "and reports 1 errors/failures"
    ]


def test_errors_beyond_the_cases_count_once(tmp_path):
    totals = totals_of(tmp_path, {"rosunit-x.xml": "rosunit_tear_down_class_died.xml"})
    assert (totals.passed, totals.failed) == (2, 1)
    assert totals.failures[0].endswith("reports 1 errors/failures, its test cases show 0")


def test_a_failure_outside_the_cases_is_a_failure(tmp_path):
    totals = totals_of(tmp_path, {"driver.xml": "suite_level_error.xml"})
    assert (totals.passed, totals.failed) == (1, 1)
    assert totals.failures == ["driver.xml: suite 'Driver' has 1 error outside its test cases"]


def test_failures_shown_by_cases_are_not_counted_twice(tmp_path):
    totals = totals_of(
        tmp_path,
        {
            "rostest-test_ros_dying.xml": "rostest_no_result.xml",
            "gtest-t.xml": "gtest_failure_disabled_skipped.xml",
            "pytest.xml": "pytest_collection_error.xml",
        },
    )
    # rostest: 1 failed; gtest: 1 passed, 1 failed, 2 skipped; pytest: 1 passed, 1 failed.
    assert (totals.passed, totals.failed, totals.skipped) == (2, 3, 2)
    assert not any("suite" in failure for failure in totals.failures)


def test_catkins_missing_result_file_is_one_failure(tmp_path):
    totals = totals_of(tmp_path, {"MISSING-gtest-test_parameters.xml": "catkin_missing.xml"})
    assert (totals.passed, totals.failed) == (0, 1)
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "MISSING-rostest-x.xml").write_text('<testsuite tests="0" failures="0" errors="0"/>')
    totals = test_summary.summarize(empty, tmp_path / "none", [])
    assert totals.failures == ["MISSING-rostest-x.xml: the test wrote no result file"]
    assert totals.failed == 1


def test_a_suite_that_ran_nothing_fails_the_run(tmp_path, capsys):
    status = tmp_path / "status.txt"
    status.write_text("found\n")
    results = tmp_path / "results"
    totals_of(results, {"rosunit-labjack_publisher.xml": "rosunit_set_up_class_died.xml"})
    assert test_summary.main(["x", str(results), str(status), "lint=pass"]) == 1
    out = capsys.readouterr().out.strip().splitlines()
    assert out[0].startswith("FAILED rosunit-labjack_publisher.xml: suite")
    assert out[-1] == "1 passed, 1 failed"
