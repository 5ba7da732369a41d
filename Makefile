# The two commands of the README:
#   make demo   the main job (a grasp by the real controller code on a simulated gripper)
#   make test   every test suite, formatting and lint, with one summary line
#   make campaign  the fault-injection campaign (README, Tests)
# Each runs the same idempotent setup first (tools/setup.sh).
SHELL := /bin/bash
export PATH := /usr/bin:$(PATH)
VENV := .venv/bin
CXX_SOURCES = $(shell git ls-files '*.cpp' '*.h' 2>/dev/null || find tactile_grasp_controller test benchmark -name '*.cpp' -o -name '*.h')
PY_SOURCES = tactile_grasp_controller/python tactile_grasp_controller/nodes tactile_labjack_driver test \
  tools benchmark

.PHONY: setup demo test lint format bench campaign clean

setup:
	@tools/setup.sh

demo: setup
	@$(VENV)/tactile-grasp simulate all --out out/demo

test: setup
	@tools/run_tests.sh

lint:
	@clang-format --dry-run -Werror $(CXX_SOURCES)
	@$(VENV)/ruff check $(PY_SOURCES)
	@$(VENV)/ruff format --check $(PY_SOURCES)

format:
	@clang-format -i $(CXX_SOURCES)
	@$(VENV)/ruff format $(PY_SOURCES)

campaign: setup
	@$(VENV)/tactile-grasp campaign --trials 1000 --seed 1 --plant both --out out/campaign

bench: setup
	@build/devel/lib/tactile_grasp_controller/core_benchmark --benchmark_repetitions=5 \
	  --benchmark_report_aggregates_only=true
	@$(VENV)/python benchmark/simulation_benchmark.py
	@tools/run_plugin_benchmark.sh
	@tools/run_labjack_benchmark.sh
	@$(VENV)/python benchmark/labjack_stamp_benchmark.py
	@$(VENV)/python benchmark/analysis_benchmark.py
	@$(VENV)/python benchmark/analysis_benchmark.py --robot-rates

clean:
	rm -rf build
