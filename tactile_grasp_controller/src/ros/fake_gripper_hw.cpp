#include "tactile_grasp_controller/ros/fake_gripper_hw.h"

#include <cmath>

namespace tactile_grasp_controller::ros_glue {

FakeGripperHW::FakeGripperHW(const core::PlantConfig& config, double q0, double clock_origin)
    : config_(config),
      plant_(std::make_unique<core::GripperPlant>(config, q0, q0)),
      clock_origin_(clock_origin) {
  for (int f = 0; f < 2; ++f) {
    hardware_interface::JointStateHandle state(kJointNames[f], &position_[f], &velocity_[f],
                                               &effort_[f]);
    state_interface_.registerHandle(state);
    position_interface_.registerHandle(hardware_interface::JointHandle(state, &command_[f]));
    command_[f] = held_command_[f] = q0;
    tactile_interface_.registerHandle(
        TactileSensorHandle(kSensorNames[f], &tactile_force_[f], &tactile_stamp_[f]));
  }
  registerInterface(&state_interface_);
  registerInterface(&position_interface_);
  registerInterface(&tactile_interface_);
  read();
}

void FakeGripperHW::read() {
  for (int f = 0; f < 2; ++f) {
    position_[f] = plant_->position(f);
    velocity_[f] = plant_->velocity(f);
    effort_[f] = plant_->effort(f);
    const auto& sample = plant_->sample(f);  // faults applied by the plant's load cells
    tactile_force_[f] = sample.force;
    // A negative stamp means "never sampled" to the controller; keep that meaning.
    tactile_stamp_[f] = sample.stamp < 0.0 ? -1.0 : clock_origin_ + sample.stamp;
  }
}

void FakeGripperHW::write(double period) {
  // A servo does not move to a command that is not a number: it holds the last valid one, as
  // it holds through a period it cannot use.
  for (int f = 0; f < 2; ++f) {
    if (std::isfinite(command_[f])) held_command_[f] = command_[f];
  }
  if (!(period > 0.0) || period > core::GripperPlant::kMaxStep) return;
  plant_->step(period, held_command_[0], held_command_[1]);
}

void FakeGripperHW::placeObject(const core::ObjectConfig& object, bool present,
                                double clock_origin) {
  auto config = config_;
  config.object = object;
  config.with_object = present;
  // Throws InvalidPlantConfig, leaving the current plant untouched.
  auto plant =
      std::make_unique<core::GripperPlant>(config, plant_->position(0), plant_->position(1));
  for (int f = 0; f < 2; ++f) plant->setSensorFault(f, fault_[f], fault_value_[f]);
  plant_ = std::move(plant);
  config_ = config;
  clock_origin_ = clock_origin;
  read();
}

void FakeGripperHW::setFault(int sensor, SensorFault fault, double bias) {
  plant_->setSensorFault(sensor, fault, bias);  // throws on a bad sensor or bias
  fault_[sensor] = fault;
  fault_value_[sensor] = bias;  // a bias (N) or a stamp offset (s); unused by the others
}

}  // namespace tactile_grasp_controller::ros_glue
