// fake_gripper_node: controller_manager at 1 kHz on the simulated TIAGo gripper. The fingertip
// forces reach controllers both ways a real robot offers them: on the tactile topic, the way
// the LabJack driver publishes them (TactileForces, stamped at acquisition), and through the
// RobotHW's TactileSensorInterface. It publishes the object's ground truth on
// /simulation/object, and offers knobs: ~place_object, ~push_object, ~inject_sensor_fault
// (faults act on both ways alike).
#include <controller_manager/controller_manager.h>
#include <ros/ros.h>

#include <cmath>
#include <mutex>

#include "tactile_grasp_controller/InjectSensorFault.h"
#include "tactile_grasp_controller/PlaceObject.h"
#include "tactile_grasp_controller/PushObject.h"
#include "tactile_grasp_controller/SimulatedObject.h"
#include "tactile_grasp_controller/TactileForces.h"
#include "tactile_grasp_controller/ros/fake_gripper_hw.h"

using tactile_grasp_controller::InjectSensorFault;
using tactile_grasp_controller::PlaceObject;
using tactile_grasp_controller::PushObject;
using tactile_grasp_controller::SimulatedObject;
using tactile_grasp_controller::TactileForces;
namespace core = tactile_grasp_controller::core;
using tactile_grasp_controller::ros_glue::FakeGripperHW;
using tactile_grasp_controller::ros_glue::SensorFault;

namespace {

struct Knobs {
  std::mutex mutex;
  bool place = false;
  core::ObjectConfig object;
  bool object_present = true;
  double push_force = 0.0;
  ros::Time push_until;
  bool fault_changed = false;
  std::array<SensorFault, 2> fault{SensorFault::kNone, SensorFault::kNone};
  std::array<double, 2> bias{0.0, 0.0};
};

int sensorIndex(const std::string& name) {
  for (int f = 0; f < 2; ++f) {
    if (name == FakeGripperHW::kSensorNames[f]) return f;
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "fake_gripper");
  ros::NodeHandle nh, pnh("~");

  core::PlantConfig config;
  int seed = 1;
  pnh.param("seed", seed, seed);
  config.seed = static_cast<std::uint32_t>(seed);
  pnh.param("object/mass", config.object.mass, config.object.mass);
  pnh.param("object/diameter", config.object.diameter, config.object.diameter);
  pnh.param("object/stiffness", config.object.stiffness, config.object.stiffness);
  pnh.param("object/offset", config.object.offset, config.object.offset);
  pnh.param("with_object", config.with_object, false);
  double q0 = 0.044, rate = 1000.0;
  pnh.param("initial_position", q0, q0);
  pnh.param("rate", rate, rate);

  std::unique_ptr<FakeGripperHW> hw;
  // The ROS time of the plant's t = 0: the loop's first period starts here too, so that the
  // plant's clock (and every sample stamp) keeps up with ROS time through the set-up below.
  const ros::Time origin = ros::Time::now();
  try {
    hw = std::make_unique<FakeGripperHW>(config, q0, origin.toSec());
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("fake gripper: " << e.what());
    return 1;
  }

  Knobs knobs;
  auto place = [&](PlaceObject::Request& req, PlaceObject::Response& res) {
    core::ObjectConfig object = config.object;
    object.mass = req.mass;
    object.diameter = req.diameter;
    object.stiffness = req.stiffness;
    object.offset = req.offset;
    const bool present = req.mass > 0.0;
    core::PlantConfig check = config;
    check.object = object;
    check.with_object = present;
    try {
      core::validatePlantConfig(check, hw->plant().position(0), hw->plant().position(1));
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
      return true;
    }
    std::lock_guard<std::mutex> guard(knobs.mutex);
    knobs.place = true;
    knobs.object = object;
    knobs.object_present = present;
    res.success = true;
    res.message = "ok";
    return true;
  };
  auto push = [&](PushObject::Request& req, PushObject::Response& res) {
    if (!std::isfinite(req.force) || !(req.duration >= 0.0)) {
      res.success = false;
      res.message = "force must be finite and duration >= 0";
      return true;
    }
    std::lock_guard<std::mutex> guard(knobs.mutex);
    knobs.push_force = req.force;
    knobs.push_until = ros::Time::now() + ros::Duration(req.duration);
    res.success = true;
    res.message = "ok";
    return true;
  };
  auto fault = [&](InjectSensorFault::Request& req, InjectSensorFault::Response& res) {
    const int s = sensorIndex(req.sensor);
    SensorFault kind;
    try {
      kind = core::parseLoadCellFault(req.kind);
      core::LoadCells::checkFault(kind, req.value);  // the loop must not meet a bad value
    } catch (const std::invalid_argument& e) {
      res.success = false;
      res.message = e.what();
      return true;
    }
    if (s < 0) {
      res.success = false;
      res.message = "sensor must be left or right";
      return true;
    }
    std::lock_guard<std::mutex> guard(knobs.mutex);
    knobs.fault[s] = kind;
    knobs.bias[s] = req.value;
    knobs.fault_changed = true;
    res.success = true;
    res.message = "ok";
    return true;
  };
  auto place_srv =
      pnh.advertiseService<PlaceObject::Request, PlaceObject::Response>("place_object", place);
  auto push_srv =
      pnh.advertiseService<PushObject::Request, PushObject::Response>("push_object", push);
  auto fault_srv = pnh.advertiseService<InjectSensorFault::Request, InjectSensorFault::Response>(
      "inject_sensor_fault", fault);

  std::string topic;
  pnh.param<std::string>("tactile_topic", topic, "/tactile_forces");
  ros::Publisher tactile_pub = nh.advertise<TactileForces>(topic, 10);
  ros::Publisher object_pub = nh.advertise<SimulatedObject>("/simulation/object", 10);

  controller_manager::ControllerManager cm(hw.get(), nh);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  TactileForces tactile;
  SimulatedObject object_msg;
  object_msg.contact_forces.resize(2);
  ros::Rate loop(rate);
  // Not now(): the set-up since `origin` would be missing from the plant's clock, and every
  // sample would look older than it is (by a few hundred ms under load), which a controller
  // that looks up the fingers' positions at the samples' stamps sees as misaligned data.
  ros::Time last = origin;
  std::array<double, 2> published_stamp{-1.0, -1.0};
  int cycle = 0;
  while (ros::ok()) {
    const ros::Time now = ros::Time::now();
    const ros::Duration period = now - last;
    last = now;
    {
      std::lock_guard<std::mutex> guard(knobs.mutex);
      if (knobs.place) {
        knobs.place = false;
        // A new plant, its clock at 0 now: sample stamps stay ROS times of acquisition.
        hw->placeObject(knobs.object, knobs.object_present, now.toSec());
        published_stamp = {-1.0, -1.0};
      }
      if (knobs.fault_changed) {
        knobs.fault_changed = false;
        for (int f = 0; f < 2; ++f) hw->setFault(f, knobs.fault[f], knobs.bias[f]);
      }
      hw->push(now < knobs.push_until ? knobs.push_force : 0.0);
    }
    hw->read();
    cm.update(now, period);
    hw->write(std::max(0.0, period.toSec()));

    // The topic carries each new sample once; a stale sensor drops out of the message.
    tactile.names.clear();
    tactile.forces.clear();
    double stamp = 0.0;
    for (int f = 0; f < 2; ++f) {
      if (!(hw->tactileStamp(f) > published_stamp[f])) continue;
      published_stamp[f] = stamp = hw->tactileStamp(f);
      tactile.names.push_back(FakeGripperHW::kSensorNames[f]);
      tactile.forces.push_back(hw->tactileForce(f));
    }
    if (!tactile.names.empty()) {
      tactile.header.stamp = ros::Time(stamp);  // the acquisition time (both cells sample together)
      tactile_pub.publish(tactile);
    }
    const auto& plant = hw->plant();
    if (++cycle % 10 == 0) {
      object_msg.header.stamp = now;
      object_msg.position = plant.objectPosition();
      object_msg.rest_diameter = plant.restDiameter();
      object_msg.contact_forces[0] = plant.contactForce(0);
      object_msg.contact_forces[1] = plant.contactForce(1);
      object_msg.gap = plant.gap();
      object_pub.publish(object_msg);
    }
    loop.sleep();
  }
  spinner.stop();
  return 0;
}
