// With no contact, TactileGraspController commands exactly what plain JTC commands, sample
// for sample, on the same fake hardware and the same trajectory (synthetic time, no sleeps).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include "tactile_grasp_controller/ros/fake_gripper_hw.h"
#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"
#include "testable_controllers.h"

namespace tgc = tactile_grasp_controller;

namespace {

using tgc_ros_test::TestableJtc;
using tgc_ros_test::TestableTactile;

tgc::core::PlantConfig emptyGripper() {
  tgc::core::PlantConfig config;
  config.with_object = false;  // nothing to touch: the load cells read noise only
  return config;
}

trajectory_msgs::JointTrajectory::Ptr closing() {
  auto msg = boost::make_shared<trajectory_msgs::JointTrajectory>();
  msg->joint_names = {"gripper_left_finger_joint", "gripper_right_finger_joint"};
  trajectory_msgs::JointTrajectoryPoint mid, end;
  mid.positions = {0.03, 0.035};
  mid.time_from_start = ros::Duration(0.7);
  end.positions = {0.005, 0.01};
  end.time_from_start = ros::Duration(2.0);
  msg->points = {mid, end};
  return msg;
}

}  // namespace

TEST(JtcEquivalence, WithoutContactTheCommandsAreJtcsSampleForSample) {
  ros::NodeHandle root;
  tgc::ros_glue::FakeGripperHW hw_tactile(emptyGripper(), 0.044), hw_jtc(emptyGripper(), 0.044);
  TestableTactile tactile;
  TestableJtc jtc;
  ros::NodeHandle tactile_nh("tactile_controller"), jtc_nh("plain_jtc");
  controller_interface::ControllerBase::ClaimedResources claimed;
  ASSERT_TRUE(tactile.initRequest(&hw_tactile, root, tactile_nh, claimed));
  ASSERT_TRUE(jtc.initRequest(&hw_jtc, root, jtc_nh, claimed));

  ros::Time time(1000.0);
  const ros::Duration period(0.001);
  const ros::Time plant_zero = time;
  ASSERT_TRUE(tactile.startRequest(time));
  ASSERT_TRUE(jtc.startRequest(time));
  tactile.trajectoryCommandCB(closing());
  jtc.trajectoryCommandCB(closing());

  auto* tactile_if = hw_tactile.get<hardware_interface::PositionJointInterface>();
  auto* jtc_if = hw_jtc.get<hardware_interface::PositionJointInterface>();
  double last_stamp = -1.0;
  int compared = 0;
  for (int i = 0; i < 3000; ++i) {  // 3 s: the whole trajectory and a second of holding
    hw_tactile.read();
    hw_jtc.read();
    const auto& sample = hw_tactile.plant().sample(0);
    if (sample.stamp > last_stamp) {
      last_stamp = sample.stamp;
      auto msg = boost::make_shared<tgc::TactileForces>();
      msg->header.stamp = plant_zero + ros::Duration(sample.stamp);
      msg->names = {"left", "right"};
      msg->forces = {hw_tactile.plant().sample(0).force, hw_tactile.plant().sample(1).force};
      tactile.tactileCallback(msg);
    }
    tactile.update(time, period);
    jtc.update(time, period);
    for (const char* joint : tgc::ros_glue::FakeGripperHW::kJointNames) {
      const double a = tactile_if->getHandle(joint).getCommand();
      const double b = jtc_if->getHandle(joint).getCommand();
      ASSERT_EQ(a, b) << joint << " at cycle " << i;
      ++compared;
    }
    hw_tactile.write(period.toSec());
    hw_jtc.write(period.toSec());
    time += period;
  }
  EXPECT_EQ(compared, 6000);
  // The comparison covered motion: the fingers closed most of the way.
  EXPECT_LT(hw_tactile.plant().position(0), 0.01);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_jtc_equivalence");
  ros::NodeHandle nh;  // keeps the node alive for the controllers' handles
  return RUN_ALL_TESTS();
}
