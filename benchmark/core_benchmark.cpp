// Google Benchmark of the core's real-time update and of force-closure evaluation.
// Targets on the project's 2-core machines: gripper update <= 2 us, three-finger hand update
// <= 15 us, 5-contact force closure <= 100 us. Figures go into the README.
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "tactile_grasp_controller/core/force_closure.h"
#include "tactile_grasp_controller/core/grasp_controller.h"

using namespace tactile_grasp_controller::core;

namespace {

std::string readFile(const std::string& path) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

GraspParameters handParameters() {
  GraspParameters p;
  p.base_link = "hand_base";
  p.joints = {"palm_joint", "a_joint1", "a_joint2", "a_joint3", "b_joint1",
              "b_joint2",   "b_joint3", "c_joint1", "c_joint2"};
  for (const char* f : {"a", "b", "c"}) {
    SensorParameters s;
    s.name = f;
    s.frame = std::string(f) + "_tip_sensor";
    s.normal_axis = Eigen::Vector3d(-1, 0, 0);
    p.sensors.push_back(s);
  }
  p.closure_predicate = ClosurePredicate::kAllSensors;
  return p;
}

// Steady phase-III update: every sensor in contact, force control running.
void runUpdate(benchmark::State& state, const GraspParameters& p, const std::string& urdf) {
  GraspController controller(p, urdf, false);
  const auto nj = static_cast<Eigen::Index>(p.joints.size());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(nj, 0.02), traj = q;
  std::vector<TactileSample> samples(p.sensors.size());
  controller.start(0.0, q);
  double t = 0.0;
  const double dt = 0.001;
  long cycle = 0;
  auto step = [&] {
    t += dt;
    if (++cycle % 10 == 0) {
      for (auto& s : samples) s = {0.8 + 0.01 * std::sin(t), t};
    }
    benchmark::DoNotOptimize(controller.update(t, dt, q, traj, samples));
  };
  for (int i = 0; i < 2000; ++i) {
    step();
    controller.forceClosure().processPending();
  }
  if (controller.status().joints[0].phase != Phase::kForceControl) {
    state.SkipWithError("the benchmark grasp did not reach phase III");
    return;
  }
  for (auto _ : state) step();
}

void BM_GripperUpdate(benchmark::State& state) {
  const std::string root = TGC_SOURCE_DIR;
  runUpdate(state, parametersFromYamlFile(root + "/config/tiago_gripper.yaml"),
            readFile(root + "/urdf/tiago_tactile_gripper.urdf"));
}
BENCHMARK(BM_GripperUpdate);

void BM_HandUpdate(benchmark::State& state) {
  const std::string root = TGC_SOURCE_DIR;
  runUpdate(state, handParameters(), readFile(root + "/test/urdf/three_finger_hand.urdf"));
}
BENCHMARK(BM_HandUpdate);

// n contacts evenly spaced on a sphere's equator, normals to its centre.
void BM_ForceClosure(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<Contact> contacts(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    contacts[i].position = 0.04 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    contacts[i].normal = -contacts[i].position.normalized();
  }
  FrictionModel friction;
  for (auto _ : state) {
    const auto result = evaluateForceClosure(contacts, friction);
    if (!result.force_closure) state.SkipWithError("expected force closure");
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_ForceClosure)->Arg(2)->Arg(3)->Arg(5)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
