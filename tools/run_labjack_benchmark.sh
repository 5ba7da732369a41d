#!/usr/bin/env bash
# Runs benchmark/labjack_publisher_benchmark.py against a private ROS master.
set -eo pipefail  # -u: catkin's setup.bash reads unset variables
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:/usr/bin:${PATH}"
source tools/private_master.sh 11398
python benchmark/labjack_publisher_benchmark.py "$@"
