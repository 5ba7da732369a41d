#include "tactile_grasp_controller/core/sensor_kinematics.h"

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Geometry>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <algorithm>
#include <cmath>

namespace tactile_grasp_controller::core {

namespace {

Eigen::Vector3d toEigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Matrix3d toEigen(const KDL::Rotation& r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
  }
  return m;
}

template <typename Transform>
Transform toTransform(const KDL::Frame& frame) {
  Transform t;
  t.rotation = toEigen(frame.M);
  t.translation = toEigen(frame.p);
  t.turns = !t.rotation.isIdentity(0.0);
  return t;
}

bool isRevolute(KDL::Joint::JointType type) {
  return type == KDL::Joint::RotAxis || type == KDL::Joint::RotX || type == KDL::Joint::RotY ||
         type == KDL::Joint::RotZ;
}

}  // namespace

SensorKinematics::SensorKinematics(const std::string& urdf_xml, const std::string& base_link,
                                   const std::vector<std::string>& joints,
                                   const std::vector<SensorParameters>& sensors)
    : joint_count_(joints.size()) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model) throw KinematicsError("the robot description is not a valid URDF");
  if (!model->getLink(base_link)) {
    throw KinematicsError("base_link '" + base_link + "' is not a link of robot '" +
                          model->getName() + "'");
  }
  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(*model, tree)) {
    throw KinematicsError("kdl_parser cannot build a tree from robot '" + model->getName() + "'");
  }

  limits_.resize(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const auto joint = model->getJoint(joints[j]);
    if (!joint) {
      throw KinematicsError("controlled joint '" + joints[j] + "' is not in robot '" +
                            model->getName() + "'");
    }
    if (joint->type == urdf::Joint::FIXED || joint->type == urdf::Joint::FLOATING ||
        joint->type == urdf::Joint::PLANAR) {
      throw KinematicsError("controlled joint '" + joints[j] +
                            "' must be revolute, continuous or prismatic");
    }
    if (joint->limits && joint->type != urdf::Joint::CONTINUOUS) {
      limits_[j] = {joint->limits->lower, joint->limits->upper};
    }
  }

  chains_.resize(sensors.size());
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const auto& sensor = sensors[s];
    auto& c = chains_[s];
    // The chain ends at the sensor's own link, or at its parent link plus one fixed segment.
    const bool attached = !sensor.parent.empty();
    if (attached == !sensor.frame.empty()) {
      throw KinematicsError("sensor '" + sensor.name +
                            "': give either frame or parent with origin, not both or neither");
    }
    if (attached && !sensor.origin) {
      throw KinematicsError("sensor '" + sensor.name + "': parent '" + sensor.parent +
                            "' needs an origin");
    }
    const std::string& link = attached ? sensor.parent : sensor.frame;
    const std::string role = attached ? "parent" : "frame";
    if (!model->getLink(link)) {
      throw KinematicsError(
          "sensor '" + sensor.name + "': " + role + " '" + link + "' is not a link of robot '" +
          model->getName() + "'" +
          (attached ? std::string()
                    : std::string(" (without a link at the sensor, give parent and origin)")));
    }
    KDL::Chain chain;
    if (!tree.getChain(base_link, link, chain)) {
      throw KinematicsError("sensor '" + sensor.name + "': no chain from '" + base_link + "' to " +
                            role + " '" + link + "'");
    }
    if (attached) {
      const FixedOrigin& o = *sensor.origin;
      chain.addSegment(KDL::Segment(sensor.name + "_sensor",
                                    KDL::Joint(sensor.name + "_sensor_origin", KDL::Joint::None),
                                    KDL::Frame(KDL::Rotation::RPY(o.rpy.x(), o.rpy.y(), o.rpy.z()),
                                               KDL::Vector(o.xyz.x(), o.xyz.y(), o.xyz.z()))));
    }
    for (const auto& segment : chain.segments) {
      const auto& joint = segment.getJoint();
      if (joint.getType() == KDL::Joint::None) continue;
      const auto found = std::find(joints.begin(), joints.end(), joint.getName());
      if (found == joints.end()) {
        throw KinematicsError("sensor '" + sensor.name + "': joint '" + joint.getName() +
                              "' on the chain from '" + base_link + "' is not controlled");
      }
      c.joint_index.push_back(static_cast<int>(found - joints.begin()));
    }
    if (c.joint_index.empty()) {
      throw KinematicsError("sensor '" + sensor.name + "': the chain from '" + base_link + "' to " +
                            role + " '" + link + "' has no controlled joint");
    }
    reduce(chain, sensor.name, c);
    c.normal_axis = sensor.normal_axis.normalized();
  }
  jacobian_ = Eigen::MatrixXd::Zero(3 * sensors.size(), joints.size());
  update(Eigen::VectorXd::Zero(joints.size()));
}

void SensorKinematics::reduce(const KDL::Chain& chain, const std::string& sensor, SensorChain& c) {
  // KDL's segment: pose(q) = joint.pose(q) * f, where joint.pose(q) is a rotation about the
  // joint's axis or a translation along it, at the joint's origin, and f = pose(0) with the
  // joint at zero taken out. Fixed segments and the origins fold into the transforms between.
  KDL::Frame pending = KDL::Frame::Identity();  // fixed transform since the last moving joint
  for (const auto& segment : chain.segments) {
    const KDL::Joint& joint = segment.getJoint();
    if (joint.getType() == KDL::Joint::None) {
      pending = pending * segment.pose(0.0);
      continue;
    }
    const KDL::Frame at_origin = pending * KDL::Frame(joint.JointOrigin());
    ChainJoint moving;
    moving.before = toTransform<Transform>(at_origin);
    moving.axis = toEigen(joint.JointAxis()).normalized();
    moving.revolute = isRevolute(joint.getType());
    // The rest of the segment: from the moved joint frame to the segment's tip.
    pending = KDL::Frame(joint.JointOrigin()).Inverse() * segment.pose(0.0);
    // A joint with a scale or an offset (never made by kdl_parser) would move otherwise.
    for (const double q : {0.37, -1.3}) {
      const KDL::Frame expected = segment.pose(q);
      const KDL::Frame moved =
          KDL::Frame(joint.JointOrigin()) *
          (moving.revolute ? KDL::Frame(KDL::Rotation::Rot2(joint.JointAxis(), q))
                           : KDL::Frame(joint.JointAxis() * (q / joint.JointAxis().Norm()))) *
          pending;
      if (!KDL::Equal(expected, moved, 1e-9)) {
        throw KinematicsError("sensor '" + sensor + "': joint '" + joint.getName() +
                              "' has a scale or offset, which is not supported");
      }
    }
    c.joints.push_back(moving);
  }
  c.after = toTransform<Transform>(pending);
}

void SensorKinematics::update(const Eigen::VectorXd& q) {
  for (std::size_t s = 0; s < chains_.size(); ++s) {
    auto& c = chains_[s];
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < c.joints.size(); ++k) {
      ChainJoint& joint = c.joints[k];
      translation += rotation * joint.before.translation;
      if (joint.before.turns) rotation = rotation * joint.before.rotation;
      joint.world_axis = rotation * joint.axis;
      joint.world_origin = translation;
      const double position = q(c.joint_index[k]);
      if (joint.revolute) {
        rotation = rotation * Eigen::AngleAxisd(position, joint.axis).toRotationMatrix();
      } else {
        translation += position * joint.world_axis;
      }
    }
    translation += rotation * c.after.translation;
    if (c.after.turns) rotation = rotation * c.after.rotation;
    c.position = translation;
    c.normal = rotation * c.normal_axis;
    auto rows = jacobian_.middleRows<3>(3 * static_cast<Eigen::Index>(s));
    rows.setZero();
    for (std::size_t k = 0; k < c.joints.size(); ++k) {
      // The linear velocity of the sensor point for a unit velocity of joint k.
      const ChainJoint& joint = c.joints[k];
      rows.col(c.joint_index[k]) = joint.revolute
                                       ? joint.world_axis.cross(c.position - joint.world_origin)
                                       : joint.world_axis;
    }
  }
}

}  // namespace tactile_grasp_controller::core
