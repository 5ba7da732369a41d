#include "tactile_grasp_controller/ros/fake_gripper_hw.h"

namespace tactile_grasp_controller::ros_glue {

FakeGripperHW::FakeGripperHW(const core::PlantConfig& config, double q0)
    : config_(config), plant_(std::make_unique<core::GripperPlant>(config, q0, q0)) {
  for (int f = 0; f < 2; ++f) {
    hardware_interface::JointStateHandle state(kJointNames[f], &position_[f], &velocity_[f],
                                               &effort_[f]);
    state_interface_.registerHandle(state);
    position_interface_.registerHandle(hardware_interface::JointHandle(state, &command_[f]));
    command_[f] = q0;
  }
  registerInterface(&state_interface_);
  registerInterface(&position_interface_);
  read();
}

void FakeGripperHW::read() {
  for (int f = 0; f < 2; ++f) {
    position_[f] = plant_->position(f);
    velocity_[f] = plant_->velocity(f);
    effort_[f] = plant_->effort(f);
  }
}

void FakeGripperHW::write(double period) { plant_->step(period, command_[0], command_[1]); }

void FakeGripperHW::placeObject(const core::ObjectConfig& object, bool present) {
  auto config = config_;
  config.object = object;
  config.with_object = present;
  // Throws InvalidPlantConfig, leaving the current plant untouched.
  auto plant =
      std::make_unique<core::GripperPlant>(config, plant_->position(0), plant_->position(1));
  plant_ = std::move(plant);
  config_ = config;
  read();
}

}  // namespace tactile_grasp_controller::ros_glue
