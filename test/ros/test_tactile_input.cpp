// The plugin's tactile input against bad stamps, in one process on the fake gripper with
// synthetic time (both sources where the fault can exist there): a sample stamped in the
// future (+inf on the hardware interface, 100 s ahead on the topic) is rejected and counted and
// never freezes a sensor at 0 N, so the finger still stops at the first touch; a sender whose
// clock is off by less than max_stamp_skew grasps normally; one off by more is stale, the grasp
// holds, and the reason is in the state. And the removed force_closure_worker parameter is
// ignored with a warning, and non-finite parameters reach the core.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "fake_gripper_rig.h"
#include "tactile_grasp_controller/ros/parameter_loading.h"

using tgc_ros_test::kOffset;
using tgc_ros_test::Rig;
using tgc_ros_test::trajectoryTo;

namespace {

// Closes on the offset tape roll; returns how far the object was pushed (m).
double graspAndMeasure(Rig& rig, int cycles = 6000) {
  rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
  for (int i = 0; i < cycles; ++i) rig.cycle();
  return std::abs(rig.hw.plant().objectPosition() - kOffset);
}

TEST(TactileInput, AFutureStampOnTheTopicNeverFreezesASensor) {
  Rig reference;
  ASSERT_TRUE(reference.init("topic_controller"));
  const double pushed = graspAndMeasure(reference);

  Rig rig;
  ASSERT_TRUE(rig.init("topic_controller"));
  int forwarded = 0;
  rig.stamp_of = [&forwarded](double stamp) {
    return ++forwarded == 20 ? stamp + 100.0 : stamp;  // one sample 100 s ahead, early on
  };
  const double pushed_with_fault = graspAndMeasure(rig);
  EXPECT_NEAR(pushed_with_fault, pushed, 0.5e-3);
  for (int f = 0; f < 2; ++f) EXPECT_NEAR(rig.hw.plant().contactForce(f), 1.0, 0.15);
}

TEST(TactileInput, AnInfiniteStampOnTheHardwareInterfaceNeverFreezesASensor) {
  // The fake RobotHW's stamps are doubles: a driver bug can hand the controller +inf.
  Rig reference;
  ASSERT_TRUE(reference.init("hardware_controller"));
  const double pushed = graspAndMeasure(reference);

  Rig rig;
  ASSERT_TRUE(rig.init("hardware_controller"));
  rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
  for (int i = 0; i < 6000; ++i) {
    rig.hw.read();
    if (i == 100) rig.hw.corruptStamp(0, std::numeric_limits<double>::infinity());
    rig.controller.update(rig.time, rig.period);
    rig.hw.write(rig.period.toSec());
    rig.time += rig.period;
  }
  EXPECT_NEAR(std::abs(rig.hw.plant().objectPosition() - kOffset), pushed, 0.5e-3);
  for (int f = 0; f < 2; ++f) EXPECT_NEAR(rig.hw.plant().contactForce(f), 1.0, 0.15);
}

TEST(TactileInput, ASenderClockWithinTheSkewGraspsNormally) {
  Rig rig;
  ASSERT_TRUE(rig.init("topic_controller"));
  rig.stamp_of = [](double stamp) { return stamp + 0.04; };  // 40 ms ahead, skew 50 ms
  EXPECT_LT(graspAndMeasure(rig), 3e-3);
  for (int f = 0; f < 2; ++f) EXPECT_NEAR(rig.hw.plant().contactForce(f), 1.0, 0.15);
}

TEST(TactileInput, ASenderClockBeyondTheSkewIsStaleAndHolds) {
  Rig rig;
  ASSERT_TRUE(rig.init("topic_controller"));
  rig.stamp_of = [](double stamp) { return stamp + 0.5; };  // 0.5 s ahead: every one rejected
  rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
  for (int i = 0; i < 500; ++i) rig.cycle();
  const double held[2] = {rig.command(0), rig.command(1)};
  for (int i = 0; i < 1000; ++i) rig.cycle();
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(rig.command(f), held[f]) << "a stale sensor must hold the fingers";
    EXPECT_GT(rig.command(f), 0.03) << "it must not have closed";
  }
}

TEST(TactileInput, ANanJointPositionAtGraspStartHoldsEveryJointAtItsCommand) {
  for (const char* ns : {"topic_controller", "hardware_controller"}) {
    Rig rig;
    ASSERT_TRUE(rig.init(ns));
    for (int i = 0; i < 50; ++i) rig.cycle();
    const double held[2] = {rig.command(0), rig.command(1)};
    rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
    for (int i = 0; i < 500; ++i) {
      rig.hw.read();
      if (rig.topic) rig.forwardSamples();
      rig.hw.corruptPosition(0, std::numeric_limits<double>::quiet_NaN());
      rig.controller.update(rig.time, rig.period);
      rig.hw.write(rig.period.toSec());
      rig.time += rig.period;
      for (int f = 0; f < 2; ++f) {
        ASSERT_TRUE(std::isfinite(rig.command(f))) << ns << " cycle " << i;
        ASSERT_EQ(rig.command(f), held[f]) << ns << " cycle " << i;
      }
    }
  }
}

// Counts the warnings that name a parameter.
class WarningCounter : public ros::console::LogAppender {
 public:
  explicit WarningCounter(std::string name) : name_(std::move(name)) {}
  void log(ros::console::Level level, const char* message, const char*, const char*, int) override {
    if (level == ros::console::levels::Warn &&
        std::string(message).find(name_) != std::string::npos) {
      ++count;
    }
  }
  int count = 0;

 private:
  std::string name_;
};

TEST(TactileInput, TheRemovedForceClosureWorkerParameterIsIgnoredWithAWarning) {
  // A configuration written for the release that solved force closure on a worker thread
  // still loads: the parameter is ignored, a warning says so, and the grasp is the same.
  ros::NodeHandle nh;
  XmlRpc::XmlRpcValue configuration;
  ASSERT_TRUE(nh.getParam("topic_controller", configuration));
  nh.setParam("worker_controller", configuration);
  nh.setParam("worker_controller/force_closure_worker", true);
  WarningCounter warnings("force_closure_worker");
  ros::console::register_appender(&warnings);
  Rig rig;
  const bool started = rig.init("worker_controller");
  ros::console::deregister_appender(&warnings);
  ASSERT_TRUE(started);
  EXPECT_EQ(warnings.count, 1);
  Rig reference;
  ASSERT_TRUE(reference.init("topic_controller"));
  EXPECT_NEAR(graspAndMeasure(rig), graspAndMeasure(reference), 1e-9);
  for (int f = 0; f < 2; ++f) EXPECT_NEAR(rig.hw.plant().contactForce(f), 1.0, 0.15);
}

}  // namespace

// The paper's unbounded re-approach, `reapproach_distance: .inf`, set on the parameter server
// (rosparam loads `.inf` as +inf) reaches the core as infinity, not as an unreadable `inf`.
TEST(TactileInput, NonFiniteParametersReachTheCoreAsYamlSpellsThem) {
  XmlRpc::XmlRpcValue grasp;
  ASSERT_TRUE(ros::NodeHandle("topic_controller").getParam("grasp", grasp));
  grasp["reapproach_distance"] = std::numeric_limits<double>::infinity();
  const auto p = tactile_grasp_controller::ros_glue::parametersFromXmlRpc(grasp);
  EXPECT_EQ(p.reapproach_distance, std::numeric_limits<double>::infinity());
  XmlRpc::XmlRpcValue numbers;
  numbers[0] = std::numeric_limits<double>::infinity();
  numbers[1] = -std::numeric_limits<double>::infinity();
  numbers[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tactile_grasp_controller::ros_glue::toYaml(numbers), "[.inf, -.inf, .nan]");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_tactile_input");
  ros::NodeHandle nh;  // keeps the node alive for the controllers' handles
  return RUN_ALL_TESTS();
}
