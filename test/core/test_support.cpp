#include "test_support.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tgc_test {

std::string sourcePath(const std::string& relative) {
  return std::string(TGC_SOURCE_DIR) + "/" + relative;
}

std::string readFile(const std::string& relative) {
  std::ifstream file(sourcePath(relative));
  if (!file) throw std::runtime_error("cannot read " + relative);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

core::GraspParameters gripperParameters() {
  return core::parametersFromYamlFile(sourcePath("config/tiago_gripper.yaml"));
}

std::string gripperUrdf() { return readFile("urdf/tiago_tactile_gripper.urdf"); }

core::GraspParameters gripperParametersWith(const std::string& overlay) {
  YAML::Node merged = YAML::LoadFile(sourcePath("config/tiago_gripper.yaml"));
  for (const auto& item : YAML::LoadFile(sourcePath(overlay))) {
    merged[item.first.as<std::string>()] = item.second;
  }
  YAML::Emitter text;
  text << merged;
  return core::parametersFromYaml(text.c_str());
}

core::GraspParameters handParameters() {
  core::GraspParameters p;
  p.base_link = "hand_base";
  p.joints = {"palm_joint", "a_joint1", "a_joint2", "a_joint3", "b_joint1",
              "b_joint2",   "b_joint3", "c_joint1", "c_joint2"};
  for (const char* f : {"a", "b", "c"}) {
    core::SensorParameters s;
    s.name = f;
    s.frame = std::string(f) + "_tip_sensor";
    s.normal_axis = Eigen::Vector3d(-1, 0, 0);
    s.goal_force = 1.0;
    s.max_force = 5.0;
    p.sensors.push_back(s);
  }
  return p;
}

std::string handUrdf() { return readFile("test/urdf/three_finger_hand.urdf"); }

double LoopTrace::first_index_of(std::uint32_t event) const {
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (events[i] & event) return time[i];
  }
  return -1.0;
}

LoopTrace runGripperLoop(core::GraspController& controller, const SpringGripperConfig& config,
                         double duration) {
  tgc_test::SpringGripperPlant plant(config, 0.04);
  const double dt = 0.001;
  Eigen::VectorXd q(2), traj(2);
  std::vector<core::TactileSample> samples(2);
  q << plant.position(0), plant.position(1);
  controller.start(0.0, q);
  LoopTrace trace;
  const int steps = static_cast<int>(duration / dt);
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    q << plant.position(0), plant.position(1);
    traj.setConstant(t >= 2.0 ? 0.0 : 0.04 * (1.0 - t / 2.0));
    samples[0] = plant.sample(0);
    samples[1] = plant.sample(1);
    const Eigen::VectorXd cmd = controller.update(t, dt, q, traj, samples);
    plant.step(t, dt, cmd(0), cmd(1));
    const auto& status = controller.status();
    trace.time.push_back(t);
    trace.force_left.push_back(plant.force(0));
    trace.force_right.push_back(plant.force(1));
    trace.q_left.push_back(plant.position(0));
    trace.q_right.push_back(plant.position(1));
    trace.cmd_left.push_back(cmd(0));
    trace.cmd_right.push_back(cmd(1));
    trace.phase_left.push_back(status.joints[0].phase);
    trace.phase_right.push_back(status.joints[1].phase);
    trace.events.push_back(status.events);
  }
  trace.outcome = controller.status().outcome;
  return trace;
}

}  // namespace tgc_test
