#!/usr/bin/env bash
# Runs every suite (lint, gtest, rostest, pytest) after tools/setup.sh and prints one summary
# line "N passed, N failed" over all of them. Exits non-zero when anything failed.
set -uo pipefail
cd "$(dirname "$0")/.."
# The venv first (rospy through its system site-packages, and the tools installed into it),
# then Debian's interpreter before pyenv's.
export PATH="$PWD/.venv/bin:/usr/bin:${PATH}"
results=build/test_results
rm -rf "$results"
mkdir -p "$results"
checks=()

run_check() {  # name, command...: a lint check counted as one test
  local name=$1
  shift
  if "$@" >"$results/$name.log" 2>&1; then
    checks+=("$name=pass")
  else
    checks+=("$name=fail")
    echo "---- $name failed:"
    head -n 40 "$results/$name.log"
  fi
}

mapfile -t cxx_sources < <(git ls-files '*.cpp' '*.h')
python_dirs=(tactile_grasp_controller/python tactile_grasp_controller/nodes tactile_labjack_driver test tools
  benchmark)
run_check clang-format clang-format --dry-run -Werror "${cxx_sources[@]}"
run_check ruff-check .venv/bin/ruff check "${python_dirs[@]}"
run_check ruff-format .venv/bin/ruff format --check "${python_dirs[@]}"

echo "test: building and running the C++ tests (gtest, rostest)"
if ! cmake --build build --target tests -j "$(nproc)" >"$results/build-tests.log" 2>&1; then
  tail -n 40 "$results/build-tests.log"
  checks+=("build-tests=fail")
else
  # catkin writes one JUnit file per test and a failure file for a test that produced none;
  # the exit status of run_tests is not a verdict, the files are.
  cmake --build build --target run_tests >"$results/run_tests.log" 2>&1 || true
fi

echo "test: running pytest"
.venv/bin/python -m pytest -q -p no:cacheprovider --junitxml="$results/pytest.xml" test/python
pytest_status=$?
# 5: no tests collected, which the summary then shows as nothing run.
if [ $pytest_status -ne 0 ] && [ $pytest_status -ne 1 ] && [ $pytest_status -ne 5 ]; then
  checks+=("pytest-run=fail")
fi

/usr/bin/python3 tools/test_summary.py "$results" build/ros_control_status.txt "${checks[@]}"
