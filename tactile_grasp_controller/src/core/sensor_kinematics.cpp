#include "tactile_grasp_controller/core/sensor_kinematics.h"

#include <urdf_parser/urdf_parser.h>
#include <kdl/frames.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <algorithm>

namespace tactile_grasp_controller::core {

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
    if (!tree.getChain(base_link, link, c.chain)) {
      throw KinematicsError("sensor '" + sensor.name + "': no chain from '" + base_link + "' to " +
                            role + " '" + link + "'");
    }
    if (attached) {
      const FixedOrigin& o = *sensor.origin;
      c.chain.addSegment(KDL::Segment(
          sensor.name + "_sensor", KDL::Joint(sensor.name + "_sensor_origin", KDL::Joint::None),
          KDL::Frame(KDL::Rotation::RPY(o.rpy.x(), o.rpy.y(), o.rpy.z()),
                     KDL::Vector(o.xyz.x(), o.xyz.y(), o.xyz.z()))));
    }
    for (const auto& segment : c.chain.segments) {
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
    c.unit_twists.resize(c.chain.getNrOfJoints());
    c.tips.resize(c.chain.getNrOfJoints());
    c.q.resize(c.chain.getNrOfJoints());
    c.normal_axis = sensor.normal_axis.normalized();
  }
  jacobian_ = Eigen::MatrixXd::Zero(3 * sensors.size(), joints.size());
  update(Eigen::VectorXd::Zero(joints.size()));
}

void SensorKinematics::update(const Eigen::VectorXd& q) {
  // One pass over each chain gives both the sensor frame and the Jacobian, with KDL's own
  // segment poses and twists (as ChainJntToJacSolver, without computing the chain twice).
  for (std::size_t s = 0; s < chains_.size(); ++s) {
    auto& c = chains_[s];
    for (std::size_t k = 0; k < c.joint_index.size(); ++k) c.q(k) = q(c.joint_index[k]);
    KDL::Frame pose = KDL::Frame::Identity();
    unsigned int k = 0;
    for (unsigned int i = 0; i < c.chain.getNrOfSegments(); ++i) {
      const KDL::Segment& segment = c.chain.getSegment(i);
      if (segment.getJoint().getType() == KDL::Joint::Fixed) {
        pose = pose * segment.pose(0.0);
        continue;
      }
      c.unit_twists[k] = pose.M * segment.twist(c.q(k), 1.0);
      pose = pose * segment.pose(c.q(k));
      c.tips[k] = pose.p;
      ++k;
    }
    for (int r = 0; r < 3; ++r) c.position(r) = pose.p(r);
    const KDL::Vector n =
        pose.M * KDL::Vector(c.normal_axis.x(), c.normal_axis.y(), c.normal_axis.z());
    c.normal = Eigen::Vector3d(n.x(), n.y(), n.z());
    auto rows = jacobian_.middleRows<3>(3 * static_cast<Eigen::Index>(s));
    rows.setZero();
    for (std::size_t m = 0; m < c.joint_index.size(); ++m) {
      // The linear velocity of the sensor point: the twist moved from its tip to the sensor.
      const KDL::Twist column = c.unit_twists[m].RefPoint(pose.p - c.tips[m]);
      rows.col(c.joint_index[m]) = Eigen::Vector3d(column.vel.x(), column.vel.y(), column.vel.z());
    }
  }
}

}  // namespace tactile_grasp_controller::core
