// Sensor kinematics from a URDF: one KDL chain from the hand base to each sensor frame (a URDF
// link, or a parent link followed by the sensor's fixed origin), its forward kinematics
// (contact point and normal) and the stacked sensor Jacobian of eq. (5), mapped onto the
// controller's joint order.
//
// kdl_parser builds the chains; update() then evaluates each one in a form reduced from KDL's
// segments when it is built: the fixed transforms between moving joints multiplied out, each
// joint a rotation about or a translation along its axis. That is what KDL's solvers compute
// (the tests hold it to ChainFkSolverPos_recursive and ChainJntToJacSolver), in fixed-size
// Eigen inside this library: a third of the instructions of KDL's segment-by-segment walk,
// which also spread the real-time cycle over another shared library.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "tactile_grasp_controller/core/parameters.h"

namespace KDL {
class Chain;
}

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
  // A rigid transform: x_parent = rotation * x_child + translation.
  struct Transform {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    bool turns = false;  // rotation is not the identity (most URDF origins do not turn)
  };
  // A moving joint of a chain: the frame before it is the previous joint's moved frame (or the
  // base) times `before`; the joint turns that frame about `axis` through its origin, or moves
  // it along `axis`, by its position.
  struct ChainJoint {
    Transform before;
    Eigen::Vector3d axis;  // unit, in the joint's frame
    bool revolute = true;
    // Filled by update(): the axis and the joint frame's origin in the base frame.
    Eigen::Vector3d world_axis = Eigen::Vector3d::Zero();
    Eigen::Vector3d world_origin = Eigen::Vector3d::Zero();
  };
  struct SensorChain {
    std::vector<ChainJoint> joints;
    Transform after;               // from the last joint's moved frame to the sensor frame
    std::vector<int> joint_index;  // for each moving chain joint, its controller index
    Eigen::Vector3d normal_axis;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  };

  // Builds c.joints and c.after from the KDL chain of `sensor` (non-real-time).
  static void reduce(const KDL::Chain& chain, const std::string& sensor, SensorChain& c);

  std::size_t joint_count_ = 0;
  std::vector<SensorChain> chains_;
  std::vector<JointLimits> limits_;
  Eigen::MatrixXd jacobian_;
};

}  // namespace tactile_grasp_controller::core
