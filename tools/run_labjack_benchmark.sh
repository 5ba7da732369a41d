#!/usr/bin/env bash
# Runs benchmark/labjack_publisher_benchmark.py against a private ROS master.
set -eo pipefail  # -u: catkin's setup.bash reads unset variables
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:/usr/bin:${PATH}"
source build/devel/setup.bash
export ROS_MASTER_URI=http://127.0.0.1:11398
rosmaster --core -p 11398 >/dev/null 2>&1 &
master=$!
trap 'kill $master 2>/dev/null || true' EXIT
until rosparam list >/dev/null 2>&1; do sleep 0.1; done
python benchmark/labjack_publisher_benchmark.py "$@"
