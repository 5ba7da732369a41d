// `make demo` until the simulation lands: the real core closes a simulated TIAGo gripper on an
// object placed off-centre, next to plain trajectory following, and prints what happened.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "tactile_grasp_controller/core/grasp_controller.h"
#include "tactile_grasp_controller/core/spring_gripper_plant.h"

using namespace tactile_grasp_controller::core;

namespace {

std::string readFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot read " + path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

struct RunSummary {
  double first_contact = -1, closure = -1, done = -1;
  double final_force[2] = {0, 0};
  double peak_force = 0;
};

// Closing trajectory: both fingers from 0.04 m to 0 m in 2 s, linear.
double trajectory(double t) { return t >= 2.0 ? 0.0 : 0.04 * (1.0 - t / 2.0); }

RunSummary run(GraspController* controller, const SpringGripperConfig& config, bool print) {
  SpringGripperPlant plant(config, 0.04);
  const double dt = 0.001;
  RunSummary summary;
  Eigen::VectorXd q(2), q_traj(2), cmd(2);
  std::vector<TactileSample> samples(2);
  q << plant.position(0), plant.position(1);
  if (controller) controller->start(0.0, q);
  for (int i = 0; i < 6000; ++i) {
    const double t = i * dt;
    q << plant.position(0), plant.position(1);
    q_traj.setConstant(trajectory(t));
    if (controller) {
      samples[0] = plant.sample(0);
      samples[1] = plant.sample(1);
      cmd = controller->update(t, dt, q, q_traj, samples);
      // Faster than real time: solve force closure between cycles, as an idle worker would.
      controller->forceClosure().processPending();
      const auto events = controller->status().events;
      if (print && events) {
        std::printf("  t = %5.3f s  ", t);
        if (events & kEventContact) std::printf("contact ");
        if (events & kEventForceClosure) {
          std::printf("force closure (margin %.3f) ", controller->status().closure.margin);
        }
        if (events & kEventGoalReached) std::printf("goal forces reached ");
        if (events & kEventContactLost) std::printf("contact lost ");
        std::printf(" q = [%.4f %.4f] m  f = [%.2f %.2f] N\n", q(0), q(1), plant.force(0),
                    plant.force(1));
      }
      if ((events & kEventContact) && summary.first_contact < 0) summary.first_contact = t;
      if ((events & kEventForceClosure) && summary.closure < 0) summary.closure = t;
      if ((events & kEventGoalReached) && summary.done < 0) summary.done = t;
    } else {
      cmd = q_traj;
    }
    plant.step(t, dt, cmd(0), cmd(1));
    summary.peak_force = std::max({summary.peak_force, plant.force(0), plant.force(1)});
  }
  summary.final_force[0] = plant.force(0);
  summary.final_force[1] = plant.force(1);
  return summary;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string root = argc > 1 ? argv[1] : ".";
  try {
    const GraspParameters parameters = parametersFromYamlFile(root + "/config/tiago_gripper.yaml");
    const std::string urdf = readFile(root + "/urdf/tiago_tactile_gripper.urdf");
    GraspController controller(parameters, urdf, /*start_worker=*/false);

    SpringGripperConfig config;
    config.object_center = 0.008;  // 8 mm towards the left finger
    config.object_stiffness = parameters.tuning.stiffness;
    config.noise_std = 0.004;  // N, Table I's sigma order of magnitude
    std::printf(
        "Scripted grasp: tape-roll-like object (k = %.0f N/m, radius %.1f mm) placed "
        "%.0f mm towards the left finger;\nboth fingers commanded from 40 mm to 0 in 2 s.\n\n",
        config.object_stiffness, config.object_radius * 1000, config.object_center * 1000);
    std::printf("Tactile grasp controller (goal %.1f N per finger, Kp %.1f, Ki %.1f):\n",
                parameters.sensors[0].goal_force, parameters.tuning.kp, parameters.tuning.ki);
    const RunSummary tactile = run(&controller, config, true);
    const RunSummary open_loop = run(nullptr, config, false);
    std::printf("\n%-34s %14s %14s\n", "", "tactile", "trajectory only");
    std::printf("%-34s %14.2f %14.2f\n", "final force left [N]", tactile.final_force[0],
                open_loop.final_force[0]);
    std::printf("%-34s %14.2f %14.2f\n", "final force right [N]", tactile.final_force[1],
                open_loop.final_force[1]);
    std::printf("%-34s %14.2f %14.2f\n", "peak force [N]", tactile.peak_force,
                open_loop.peak_force);
    std::printf("%-34s %14.3f %14s\n", "first contact [s]", tactile.first_contact, "-");
    std::printf("%-34s %14.3f %14s\n", "force closure [s]", tactile.closure, "-");
    std::printf("%-34s %14.3f %14s\n", "goal reached (FINISH) [s]", tactile.done, "-");
    if (tactile.done < 0) {
      std::fprintf(stderr, "the tactile grasp did not reach its goal forces\n");
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
