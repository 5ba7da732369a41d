#include "tactile_grasp_controller/ros/trajectory_validation.h"

#include <cmath>
#include <sstream>
#include <vector>

namespace tactile_grasp_controller::ros_glue {
namespace {

bool finiteField(const std::vector<double>& values, const char* field, std::size_t point,
                 const trajectory_msgs::JointTrajectory& trajectory, std::string& why) {
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (std::isfinite(values[k])) continue;
    std::ostringstream out;
    out << "point " << point << " has " << field << " " << values[k] << " for joint '"
        << (k < trajectory.joint_names.size() ? trajectory.joint_names[k] : "?")
        << "': every number must be finite";
    why = out.str();
    return false;
  }
  return true;
}

}  // namespace

bool finiteTrajectory(const trajectory_msgs::JointTrajectory& trajectory, std::string& why) {
  for (std::size_t i = 0; i < trajectory.points.size(); ++i) {
    const auto& point = trajectory.points[i];
    if (!finiteField(point.positions, "position", i, trajectory, why) ||
        !finiteField(point.velocities, "velocity", i, trajectory, why) ||
        !finiteField(point.accelerations, "acceleration", i, trajectory, why) ||
        !finiteField(point.effort, "effort", i, trajectory, why)) {
      return false;
    }
  }
  return true;
}

}  // namespace tactile_grasp_controller::ros_glue
