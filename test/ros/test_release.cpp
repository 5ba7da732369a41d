// Release after a grasp, through JTC's own command path (the command topic), on the fake
// gripper with synthetic time and no wall-clock thread: an opening trajectory starts from the
// command being sent, never from JTC's old closing trajectory, so it never commands a closing
// step, the true force never exceeds the held force by more than 0.1 N and the object keeps its
// shape. A topic message that JTC rejects changes nothing. Both tactile sources.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fake_gripper_rig.h"

namespace tgc = tactile_grasp_controller;
using tgc_ros_test::Rig;
using tgc_ros_test::trajectoryTo;

namespace {

struct Release {
  double min_command[2];
  double peak_force;
};

// Opens the gripper and watches every cycle of the release.
Release release(Rig& rig, double held0, double held1) {
  rig.controller.trajectoryCommandCB(trajectoryTo(0.044, 0.044, 1.0));
  Release out{{held0, held1}, 0.0};
  for (int i = 0; i < 1500; ++i) {
    rig.cycle();
    for (int f = 0; f < 2; ++f) out.min_command[f] = std::min(out.min_command[f], rig.command(f));
    out.peak_force = std::max(out.peak_force, rig.maxForce());
  }
  return out;
}

class ReleaseTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ReleaseTest, OpeningAfterAGraspNeverSqueezes) {
  Rig rig;
  ASSERT_TRUE(rig.init(GetParam()));
  rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
  for (int i = 0; i < 6000; ++i) rig.cycle();  // grasp, settle, FINISH succeeds and holds
  const double held[2] = {rig.command(0), rig.command(1)};
  const double held_force = rig.maxForce();
  ASSERT_GT(held_force, 0.5) << "the grasp must hold the object before the release";
  ASSERT_GT(held[0], 0.01) << "the fingers must be on the object, not closed";

  const Release r = release(rig, held[0], held[1]);
  for (int f = 0; f < 2; ++f) {
    EXPECT_GE(r.min_command[f], held[f] - 1e-9) << "finger " << f << " commanded a closing step";
  }
  EXPECT_LE(r.peak_force, held_force + 0.1);
  EXPECT_NEAR(rig.hw.plant().restDiameter(), 0.051, 1e-4);
  EXPECT_GT(rig.command(0), 0.043);  // and it did open
}

TEST_P(ReleaseTest, ATopicMessageThatJtcRejectsChangesNothing) {
  Rig rig;
  ASSERT_TRUE(rig.init(GetParam()));
  rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
  for (int i = 0; i < 6000; ++i) rig.cycle();
  const double held[2] = {rig.command(0), rig.command(1)};
  const double held_force = rig.maxForce();

  // JTC rejects an unknown joint; the plugin rejects a non-finite number before JTC sees it.
  auto unknown = trajectoryTo(0.0, 0.0, 1.0);
  unknown->joint_names[1] = "thumb";
  auto nan = trajectoryTo(0.0, 0.0, 1.0);
  nan->points[0].positions[0] = std::numeric_limits<double>::quiet_NaN();
  auto inf_velocity = trajectoryTo(0.0, 0.0, 1.0);
  inf_velocity->points[0].velocities = {0.0, std::numeric_limits<double>::infinity()};
  for (const auto& bad : {unknown, nan, inf_velocity}) {
    rig.controller.trajectoryCommandCB(bad);
    for (int i = 0; i < 500; ++i) {
      rig.cycle();
      for (int f = 0; f < 2; ++f) {
        ASSERT_TRUE(std::isfinite(rig.command(f)));
        ASSERT_NEAR(rig.command(f), held[f], 1e-9) << "the held grasp changed";
      }
      ASSERT_LE(rig.maxForce(), held_force + 0.1);
    }
  }
  const Release r = release(rig, held[0], held[1]);
  for (int f = 0; f < 2; ++f) EXPECT_GE(r.min_command[f], held[f] - 1e-9);
  EXPECT_LE(r.peak_force, held_force + 0.1);
  EXPECT_NEAR(rig.hw.plant().restDiameter(), 0.051, 1e-4);
}

TEST_P(ReleaseTest, ANewGraspDuringAGraspStartsFromTheHeldCommand) {
  Rig rig;
  ASSERT_TRUE(rig.init(GetParam()));
  rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
  for (int i = 0; i < 6000; ++i) rig.cycle();
  const double held_force = rig.maxForce();
  // The same grasp again (a preemption by the topic): it starts where the fingers are held and
  // feels the object at once, never a jump towards JTC's old end point.
  rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
  double peak = 0.0;
  for (int i = 0; i < 3000; ++i) {
    rig.cycle();
    peak = std::max(peak, rig.maxForce());
  }
  EXPECT_LE(peak, std::max(held_force, 1.0) + 0.25);
  EXPECT_NEAR(rig.hw.plant().restDiameter(), 0.051, 1e-4);
}

// A release that starts in the future, sent while a grasp is still in phase I: JTC runs the old
// closing trajectory until then, so the plugin keeps feeling (it judges what JTC will run).
TEST_P(ReleaseTest, AReleaseStartingLaterKeepsTheGraspFeelingUntilThen) {
  Rig rig;
  ASSERT_TRUE(rig.init(GetParam()));
  rig.controller.trajectoryCommandCB(trajectoryTo(0.0, 0.0, 2.0));
  for (int i = 0; i < 300; ++i) rig.cycle();
  ASSERT_LT(rig.maxForce(), 0.01) << "still phase I";
  auto release = trajectoryTo(0.044, 0.044, 1.0);
  release->header.stamp = rig.time + ros::Duration(2.5);
  rig.controller.trajectoryCommandCB(release);
  double peak = 0.0, min_cmd = 1.0;
  for (int i = 0; i < 5000; ++i) {
    rig.cycle();
    peak = std::max(peak, rig.maxForce());
    min_cmd = std::min(min_cmd, rig.command(0));
  }
  EXPECT_LE(peak, 1.5) << "a release squeezed harder than the grasp goal force";
}

// A trajectory that closes and then opens again is a grasp, whatever its last point.
TEST_P(ReleaseTest, ATrajectoryThatClosesAndReopensIsAGrasp) {
  Rig rig;
  ASSERT_TRUE(rig.init(GetParam()));
  auto msg = trajectoryTo(0.0, 0.0, 2.0);
  trajectory_msgs::JointTrajectoryPoint back;
  back.positions = {0.044, 0.044};
  back.time_from_start = ros::Duration(3.0);
  msg->points.push_back(back);
  rig.controller.trajectoryCommandCB(msg);
  double peak = 0.0;
  for (int i = 0; i < 4000; ++i) {
    rig.cycle();
    peak = std::max(peak, rig.maxForce());
  }
  EXPECT_LE(peak, 1.5);
}

INSTANTIATE_TEST_SUITE_P(BothTactileSources, ReleaseTest,
                         ::testing::Values("topic_controller", "hardware_controller"));

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_release");
  ros::NodeHandle nh;  // keeps the node alive for the controllers' handles
  return RUN_ALL_TESTS();
}
