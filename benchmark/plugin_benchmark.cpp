// The plugin's update() against plain JTC's on the same fake gripper, in one run (Google
// Benchmark, manual timing of update() alone). Needs a ROS master with the parameters of
// test/ros/jtc_equivalence.test: run it through tools/run_plugin_benchmark.sh.
#include <benchmark/benchmark.h>
#include <ros/ros.h>

#include <chrono>

#include "tactile_grasp_controller/ros/fake_gripper_hw.h"
#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"
#include "testable_controllers.h"

namespace tgc = tactile_grasp_controller;

namespace {

using tgc_ros_test::TestableJtc;
using tgc_ros_test::TestableTactile;

trajectory_msgs::JointTrajectory::Ptr closing(double end) {
  auto msg = boost::make_shared<trajectory_msgs::JointTrajectory>();
  msg->joint_names = {"gripper_left_finger_joint", "gripper_right_finger_joint"};
  trajectory_msgs::JointTrajectoryPoint point;
  point.positions = {end, end};
  point.time_from_start = ros::Duration(2.0);
  msg->points = {point};
  return msg;
}

// Runs `Controller` on a fresh fake gripper; with_object puts the tape roll in, so that the
// tactile controller reaches phase III. Times update() alone.
template <typename Controller>
void runCycles(benchmark::State& state, const char* ns, bool with_object) {
  tgc::core::PlantConfig config;
  config.with_object = with_object;
  tgc::ros_glue::FakeGripperHW hw(config, 0.044);
  Controller controller;
  ros::NodeHandle root, nh(ns);
  controller_interface::ControllerBase::ClaimedResources claimed;
  if (!controller.initRequest(&hw, root, nh, claimed)) {
    state.SkipWithError("init failed: are the parameters on the server?");
    return;
  }
  ros::Time time(1000.0);
  const ros::Time plant_zero = time;
  const ros::Duration period(0.001);
  controller.startRequest(time);
  controller.trajectoryCommandCB(closing(0.0));
  double last_stamp = -1.0;
  auto cycle = [&](bool timed) {
    hw.read();
    if constexpr (std::is_same_v<Controller, TestableTactile>) {
      const auto& sample = hw.plant().sample(0);
      if (sample.stamp > last_stamp) {
        last_stamp = sample.stamp;
        auto msg = boost::make_shared<tgc::TactileForces>();
        msg->header.stamp = plant_zero + ros::Duration(sample.stamp);
        msg->names = {"left", "right"};
        msg->forces = {hw.plant().sample(0).force, hw.plant().sample(1).force};
        controller.tactileCallback(msg);
      }
    }
    const auto start = std::chrono::steady_clock::now();
    controller.update(time, period);
    const auto stop = std::chrono::steady_clock::now();
    hw.write(period.toSec());
    time += period;
    return timed ? std::chrono::duration<double>(stop - start).count() : 0.0;
  };
  for (int i = 0; i < 5000; ++i) cycle(false);  // into steady holding
  for (auto _ : state) state.SetIterationTime(cycle(true));
}

void BM_JtcUpdate(benchmark::State& state) {
  runCycles<TestableJtc>(state, "plain_jtc", state.range(0));
}
void BM_PluginUpdate(benchmark::State& state) {
  runCycles<TestableTactile>(state, "tactile_controller", state.range(0));
}
// Arg 0: no object (phase I throughout); arg 1: the tape roll (the plugin holds it in phase III).
BENCHMARK(BM_JtcUpdate)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Iterations(20000)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PluginUpdate)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Iterations(20000)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "plugin_benchmark");
  ros::NodeHandle nh;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
