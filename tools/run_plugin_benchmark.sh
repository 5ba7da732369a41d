#!/usr/bin/env bash
# Runs benchmark/plugin_benchmark.cpp: starts a private ROS master, loads the parameters of the
# JTC-equivalence rostest, runs the benchmark, stops the master. Needs ros_control (the binary is
# only built with it) and this package's build sourced.
set -eo pipefail  # -u: catkin's setup.bash reads unset variables
cd "$(dirname "$0")/.."
binary=build/devel/lib/tactile_grasp_controller/plugin_benchmark
if [ ! -x "$binary" ]; then
  echo "plugin benchmark: not built (ros_control not found); skipped"
  exit 0
fi
export PATH="/usr/bin:${PATH}"
source tools/private_master.sh 11399
rosparam set -t urdf/tiago_tactile_gripper.urdf robot_description
for ns in tactile_controller plain_jtc; do
  rosparam set "$ns/joints" "[gripper_left_finger_joint, gripper_right_finger_joint]"
  rosparam set "$ns/constraints" "{goal_time: 0.5, stopped_velocity_tolerance: 0.0}"
done
rosparam load config/tiago_gripper.yaml tactile_controller/grasp
[ -n "${TGC_BENCH_PARAMS:-}" ] && eval "$TGC_BENCH_PARAMS"
"$binary" "$@"
