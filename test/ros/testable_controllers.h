// The plugin and plain JTC with their protected entry points opened, so that a test or a
// benchmark can drive both directly with synthetic time.
#pragma once

#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"

namespace tgc_ros_test {

struct TestableTactile : tactile_grasp_controller::TactileGraspController {
  using tactile_grasp_controller::TactileGraspController::cancelCB;
  using tactile_grasp_controller::TactileGraspController::goalCB;
  using tactile_grasp_controller::TactileGraspController::initRequest;
  using tactile_grasp_controller::TactileGraspController::queryStateService;
  using tactile_grasp_controller::TactileGraspController::tactileCallback;
  using tactile_grasp_controller::TactileGraspController::trajectoryCommandCB;
};

struct TestableJtc : tactile_grasp_controller::JointTrajectoryControllerBase {
  using tactile_grasp_controller::JointTrajectoryControllerBase::cancelCB;
  using tactile_grasp_controller::JointTrajectoryControllerBase::goalCB;
  using tactile_grasp_controller::JointTrajectoryControllerBase::initRequest;
  using tactile_grasp_controller::JointTrajectoryControllerBase::queryStateService;
  using tactile_grasp_controller::JointTrajectoryControllerBase::trajectoryCommandCB;
};

}  // namespace tgc_ros_test
