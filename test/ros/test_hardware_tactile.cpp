// tactile_source: hardware. The plugin reads the fingertip forces from the RobotHW's
// TactileSensorInterface, with no topic at all: it grasps an offset object on the fake gripper
// (synthetic time, no sleeps) without a single heap allocation in update(), freezes when a
// hardware sensor goes stale, and refuses a robot that lacks the interface or a sensor.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>

#include "allocation_counter.h"
#include "fake_gripper_rig.h"
#include "tactile_grasp_controller/ros/tactile_sensor_interface.h"

namespace tgc = tactile_grasp_controller;
using tgc::ros_glue::FakeGripperHW;
using tgc::ros_glue::SensorFault;
using tgc_ros_test::offsetTapeRoll;
using tgc_ros_test::Rig;
using tgc_ros_test::TestableTactile;

namespace {

constexpr double kGoalForce = 1.0;  // N, config/tiago_gripper.yaml

// Joints without tactile sensors, or with only some of them.
class PartialRobot : public hardware_interface::RobotHW {
 public:
  explicit PartialRobot(bool with_left_sensor) {
    for (int f = 0; f < 2; ++f) {
      hardware_interface::JointStateHandle state(FakeGripperHW::kJointNames[f], &position_[f],
                                                 &velocity_[f], &effort_[f]);
      states_.registerHandle(state);
      positions_.registerHandle(hardware_interface::JointHandle(state, &command_[f]));
    }
    registerInterface(&states_);
    registerInterface(&positions_);
    if (with_left_sensor) {
      tactile_.registerHandle(tgc::TactileSensorHandle("left", &force_, &stamp_));
      registerInterface(&tactile_);
    }
  }

 private:
  hardware_interface::JointStateInterface states_;
  hardware_interface::PositionJointInterface positions_;
  tgc::TactileSensorInterface tactile_;
  double position_[2] = {0.04, 0.04}, velocity_[2] = {}, effort_[2] = {}, command_[2] = {};
  double force_ = 0.0, stamp_ = -1.0;
};

bool initOn(hardware_interface::RobotHW* robot, const std::string& ns) {
  TestableTactile controller;
  ros::NodeHandle root, nh(ns);
  controller_interface::ControllerBase::ClaimedResources claimed;
  return controller.initRequest(robot, root, nh, claimed);
}

}  // namespace

TEST(HardwareTactile, GraspsAnOffsetObjectFromTheRobotsSensorsWithoutAllocating) {
  Rig rig;
  ASSERT_TRUE(rig.init("hardware_controller"));  // and started
  rig.controller.trajectoryCommandCB(tgc_ros_test::trajectoryTo(0.0, 0.0, 2.0));

  // Which finger touched first: the left one, 12 mm closer to the object.
  double first_left = -1.0, first_right = -1.0;
  long allocations = 0;
  for (int i = 0; i < 6000; ++i) {
    rig.hw.read();
    tgc_test::startCountingAllocations();
    rig.controller.update(rig.time, rig.period);
    allocations += tgc_test::stopCountingAllocations();
    rig.hw.write(rig.period.toSec());
    rig.time += rig.period;
    const double t = i * 0.001;
    if (first_left < 0 && rig.hw.plant().contactForce(0) > 0.0) first_left = t;
    if (first_right < 0 && rig.hw.plant().contactForce(1) > 0.0) first_right = t;
  }
  EXPECT_EQ(allocations, 0) << "update() allocated on the real-time thread";
  ASSERT_GE(first_left, 0.0);
  ASSERT_GE(first_right, 0.0);
  EXPECT_LT(first_left, first_right);
  // Phase III settled both fingers on the goal force: only the hardware handles told it.
  for (int f = 0; f < 2; ++f) {
    EXPECT_NEAR(rig.hw.plant().contactForce(f), kGoalForce, 0.15) << "finger " << f;
  }
  // The object was barely pushed: the closer finger stopped at first touch.
  EXPECT_LT(std::abs(rig.hw.plant().objectPosition() - 0.012), 0.002);
}

TEST(HardwareTactile, AStaleHardwareSensorFreezesTheFingers) {
  Rig rig;
  ASSERT_TRUE(rig.init("hardware_controller"));  // and started
  rig.controller.trajectoryCommandCB(tgc_ros_test::trajectoryTo(0.0, 0.0, 2.0));
  while (rig.hw.plant().contactForce(0) <= 0.0 && rig.time.toSec() < Rig::kStart + 3.0) {
    rig.cycle();
  }
  ASSERT_GT(rig.hw.plant().contactForce(0), 0.0) << "no contact to go stale on";
  rig.hw.setFault(0, SensorFault::kStale);
  for (int i = 0; i < 500; ++i) rig.cycle();  // well beyond sensor_timeout (0.1 s)
  const double left = rig.command(0), right = rig.command(1);
  double moved = 0.0;
  for (int i = 0; i < 2000; ++i) {
    rig.cycle();
    moved = std::max({moved, std::abs(rig.command(0) - left), std::abs(rig.command(1) - right)});
  }
  EXPECT_EQ(moved, 0.0) << "the fingers kept moving on stale data";
  // Frozen before the right finger could squeeze: no force beyond the goal anywhere.
  EXPECT_LT(rig.hw.plant().contactForce(1), kGoalForce + 0.2);
}

TEST(HardwareTactile, ARobotWithoutTheInterfaceIsRefused) {
  PartialRobot robot(/*with_left_sensor=*/false);
  EXPECT_FALSE(initOn(&robot, "hardware_controller"));
}

TEST(HardwareTactile, ARobotMissingAConfiguredSensorIsRefused) {
  PartialRobot robot(/*with_left_sensor=*/true);  // "right" is configured but absent
  EXPECT_FALSE(initOn(&robot, "hardware_controller"));
}

TEST(HardwareTactile, AnUnknownTactileSourceIsRefused) {
  FakeGripperHW hw(offsetTapeRoll(), 0.044);
  EXPECT_FALSE(initOn(&hw, "unknown_source_controller"));
}

TEST(HardwareTactile, TheSameRobotStillWorksThroughTheTopic) {
  // The interface on the robot does not force its use: tactile_source defaults to the topic.
  FakeGripperHW hw(offsetTapeRoll(), 0.044);
  EXPECT_TRUE(initOn(&hw, "topic_controller"));
}

TEST(HardwareTactile, AHandleNeedsItsStorage) {
  double value = 0.0;
  EXPECT_THROW(tgc::TactileSensorHandle("left", nullptr, &value),
               hardware_interface::HardwareInterfaceException);
  EXPECT_THROW(tgc::TactileSensorHandle("left", &value, nullptr),
               hardware_interface::HardwareInterfaceException);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_hardware_tactile");
  ros::NodeHandle nh;  // keeps the node alive for the controllers' handles
  return RUN_ALL_TESTS();
}
