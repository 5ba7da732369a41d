// fake_gripper_node: controller_manager at 1 kHz on the simulated TIAGo gripper. It publishes
// the fingertip forces on the tactile topic the way the LabJack driver does (TactileForces,
// stamped at acquisition), the object's ground truth on /simulation/object, and offers knobs:
// ~place_object, ~push_object, ~inject_sensor_fault.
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

namespace {

enum class Fault { kNone, kStale, kNan, kBias };

struct Knobs {
  std::mutex mutex;
  bool place = false;
  core::ObjectConfig object;
  bool object_present = true;
  double push_force = 0.0;
  ros::Time push_until;
  std::array<Fault, 2> fault{Fault::kNone, Fault::kNone};
  std::array<double, 2> bias{0.0, 0.0};
};

int sensorIndex(const std::string& name) { return name == "left" ? 0 : name == "right" ? 1 : -1; }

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
  try {
    hw = std::make_unique<FakeGripperHW>(config, q0);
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
    Fault kind;
    if (req.kind == "none")
      kind = Fault::kNone;
    else if (req.kind == "stale")
      kind = Fault::kStale;
    else if (req.kind == "nan")
      kind = Fault::kNan;
    else if (req.kind == "bias")
      kind = Fault::kBias;
    else {
      res.success = false;
      res.message = "kind must be none, stale, nan or bias";
      return true;
    }
    if (s < 0) {
      res.success = false;
      res.message = "sensor must be left or right";
      return true;
    }
    std::lock_guard<std::mutex> guard(knobs.mutex);
    knobs.fault[s] = kind;
    knobs.bias[s] = kind == Fault::kBias ? req.value : 0.0;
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
  tactile.names = {"left", "right"};
  tactile.forces.resize(2);
  SimulatedObject object_msg;
  object_msg.contact_forces.resize(2);
  ros::Rate loop(rate);
  ros::Time plant_start = ros::Time::now();  // ROS time of the plant's t = 0
  ros::Time last = plant_start;
  double last_stamp = -1.0;
  int cycle = 0;
  while (ros::ok()) {
    const ros::Time now = ros::Time::now();
    const ros::Duration period = now - last;
    last = now;
    {
      std::lock_guard<std::mutex> guard(knobs.mutex);
      if (knobs.place) {
        knobs.place = false;
        hw->placeObject(knobs.object, knobs.object_present);  // a new plant, its clock at 0
        plant_start = now;
        last_stamp = -1.0;
      }
      hw->push(now < knobs.push_until ? knobs.push_force : 0.0);
    }
    hw->read();
    cm.update(now, period);
    hw->write(std::max(0.0, period.toSec()));

    const auto& plant = hw->plant();
    const auto& left = plant.sample(0);
    if (left.stamp > last_stamp) {  // both load cells sample together
      last_stamp = left.stamp;
      std::array<Fault, 2> faults;
      std::array<double, 2> bias;
      {
        std::lock_guard<std::mutex> guard(knobs.mutex);
        faults = knobs.fault;
        bias = knobs.bias;
      }
      tactile.names.clear();
      tactile.forces.clear();
      for (int f = 0; f < 2; ++f) {
        if (faults[f] == Fault::kStale) continue;
        tactile.names.push_back(f == 0 ? "left" : "right");
        tactile.forces.push_back(faults[f] == Fault::kNan ? std::nan("")
                                                          : plant.sample(f).force + bias[f]);
      }
      // Plant time runs with ROS time from `plant_start`: the stamp is the acquisition time.
      tactile.header.stamp = plant_start + ros::Duration(left.stamp);
      if (!tactile.names.empty()) tactile_pub.publish(tactile);
    }
    if (++cycle % 10 == 0) {
      object_msg.header.stamp = now;
      object_msg.position = plant.objectPosition();
      object_msg.rest_diameter = plant.restDiameter();
      object_msg.contact_forces[0] = plant.contactForce(0);
      object_msg.contact_forces[1] = plant.contactForce(1);
      object_pub.publish(object_msg);
    }
    loop.sleep();
  }
  spinner.stop();
  return 0;
}
