// What JTC lets through but no robot should receive: a trajectory point with a number that is
// not finite. Non-real-time.
#pragma once

#include <trajectory_msgs/JointTrajectory.h>

#include <string>

namespace tactile_grasp_controller::ros_glue {

// True when every position, velocity, acceleration and effort of every point is finite;
// otherwise false with `why` naming the first offending point, field and joint.
bool finiteTrajectory(const trajectory_msgs::JointTrajectory& trajectory, std::string& why);

}  // namespace tactile_grasp_controller::ros_glue
