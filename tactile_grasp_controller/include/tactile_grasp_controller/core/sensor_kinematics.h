// Sensor kinematics from a URDF: one KDL chain from the hand base to each sensor frame (a URDF
// link, or a parent link followed by the sensor's fixed origin), its forward kinematics
// (contact point and normal) and the stacked sensor Jacobian of eq. (5), mapped onto the
// controller's joint order.
#pragma once

#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "tactile_grasp_controller/core/parameters.h"

namespace tactile_grasp_controller::core {

class KinematicsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JointLimits {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

class SensorKinematics {
 public:
  // Non-real-time: every chain and solver is built here. Throws KinematicsError naming the
  // culprit: an unparsable URDF, a missing base link, sensor frame or sensor parent link (with
  // the sensor's name), a sensor with neither or both of frame and parent or a parent without
  // origin, a controlled joint missing from the URDF, a chain with no controlled joint, or a
  // movable joint on a chain that is not controlled.
  SensorKinematics(const std::string& urdf_xml, const std::string& base_link,
                   const std::vector<std::string>& joints,
                   const std::vector<SensorParameters>& sensors);

  // Real-time: recompute every sensor's pose and the stacked Jacobian at q (controller order).
  void update(const Eigen::VectorXd& q);

  std::size_t jointCount() const { return joint_count_; }
  std::size_t sensorCount() const { return chains_.size(); }

  // In the base frame, valid after update().
  const Eigen::Vector3d& position(std::size_t sensor) const { return chains_[sensor].position; }
  const Eigen::Vector3d& normal(std::size_t sensor) const { return chains_[sensor].normal; }
  // 3 rows per sensor (linear velocity of the sensor origin), one column per controlled joint;
  // joints off a sensor's chain have zero columns in its rows.
  const Eigen::MatrixXd& jacobian() const { return jacobian_; }

  // Controller joint indices on the chain from the base to `sensor`.
  const std::vector<int>& chainJoints(std::size_t sensor) const {
    return chains_[sensor].joint_index;
  }
  const JointLimits& limits(std::size_t joint) const { return limits_[joint]; }

 private:
  struct SensorChain {
    KDL::Chain chain;
    KDL::JntArray q;
    // Per movable joint, filled by update(): its twist for a unit joint velocity (world frame,
    // reference point at its segment's tip) and that tip.
    std::vector<KDL::Twist> unit_twists;
    std::vector<KDL::Vector> tips;
    std::vector<int> joint_index;  // for each movable chain joint, its controller index
    Eigen::Vector3d normal_axis;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  };

  std::size_t joint_count_ = 0;
  std::vector<SensorChain> chains_;
  std::vector<JointLimits> limits_;
  Eigen::MatrixXd jacobian_;
};

}  // namespace tactile_grasp_controller::core
