// Helpers shared by the core tests: files of the repository, the TIAGo gripper and the
// three-finger hand set-ups, and a closed loop of the controller with the spring plant.
#pragma once

#include <string>
#include <vector>

#include "spring_plant.h"
#include "tactile_grasp_controller/core/grasp_controller.h"

namespace tgc_test {

namespace core = tactile_grasp_controller::core;

std::string sourcePath(const std::string& relative);
std::string readFile(const std::string& relative);

core::GraspParameters gripperParameters();
std::string gripperUrdf();
// config/tiago_gripper.yaml with the top-level keys of `overlay` (a YAML file of the
// repository) put over it, as rosparam does when a launch file loads both into one namespace.
core::GraspParameters gripperParametersWith(const std::string& overlay);
core::GraspParameters handParameters();
std::string handUrdf();

// One closed-loop run of the controller on the spring gripper plant at 1 kHz, closing both
// fingers from 40 mm to 0 in 2 s. Force closure is solved in the cycle (deterministic).
struct LoopTrace {
  std::vector<double> time, force_left, force_right, q_left, q_right, cmd_left, cmd_right;
  std::vector<core::Phase> phase_left, phase_right;
  std::vector<std::uint32_t> events;
  core::GraspOutcome outcome = core::GraspOutcome::kRunning;
  double first_index_of(std::uint32_t event) const;  // time of the first cycle with the event
};
LoopTrace runGripperLoop(core::GraspController& controller, const SpringGripperConfig& plant,
                         double duration);

}  // namespace tgc_test
