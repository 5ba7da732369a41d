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
# HOLD: in phase III the force law runs in every cycle (FINISH, once settled, freezes the
# joints and skips it).
rosparam set tactile_controller/grasp/mode hold
[ -n "${TGC_BENCH_PARAMS:-}" ] && eval "$TGC_BENCH_PARAMS"  # e.g. a parameter to vary
if [ $# -gt 0 ]; then
  "$binary" "$@"
  exit
fi
# One process per case, five processes per case: a case measured after others in the same
# process runs on their leftovers (heap layout, threads) and its tail grew by up to 5x (the
# plugin's phase I after plain JTC's three cases), and the tail of one process differs from the
# next by as much. Each process reports the medians of its 5 repetitions; the table is the
# median over the processes, with their range.
processes=${TGC_BENCH_PROCESSES:-5}
# Plain JTC, the plugin and the two controls (a busy wait, and a walk over 12 KB of memory as
# long as the plugin's cycle) alternate, process by process, so that all see the same spells of
# a busy host.
# Last, the cold cycles (each timed right after the caches were emptied), three processes each.
{
  for phase in 0 1 2; do
    for ((i = 0; i < processes; ++i)); do
      for case in BusyWait/$((200 + 300 * (phase % 2))) MemoryWalk/12288 JtcUpdate/$phase/0 \
                  PluginUpdate/$phase/0; do
        "$binary" --benchmark_filter="^BM_${case}/" | grep -E "_median " || true
      done
    done
  done
  for phase in 0 1 2; do
    for ((i = 0; i < 3; ++i)); do
      for case in JtcUpdate/$phase/1 PluginUpdate/$phase/1; do
        "$binary" --benchmark_filter="^BM_${case}/" | grep -E "_median " || true
      done
    done
  done
} | /usr/bin/python3 tools/benchmark_medians.py
