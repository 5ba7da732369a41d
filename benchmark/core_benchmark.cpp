// Google Benchmark of the core's real-time update and of force-closure evaluation.
// Targets on the project's 2-core machines: gripper update <= 2 us, three-finger hand update
// <= 15 us, 5-contact force closure <= 100 us. Figures go into the README.
#include <benchmark/benchmark.h>

#include <cmath>

#include "tactile_grasp_controller/core/force_closure.h"
#include "tactile_grasp_controller/core/grasp_controller.h"
#include "tactile_grasp_controller/core/gripper_plant.h"
#include "test_support.h"

using namespace tactile_grasp_controller::core;

namespace {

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
  runUpdate(state, tgc_test::gripperParameters(), tgc_test::gripperUrdf());
}
BENCHMARK(BM_GripperUpdate);

void BM_HandUpdate(benchmark::State& state) {
  auto parameters = tgc_test::handParameters();
  parameters.closure_predicate = ClosurePredicate::kAllSensors;
  runUpdate(state, parameters, tgc_test::handUrdf());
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

// Ten seconds of the simulated gripper closing on the tape roll at the 1 kHz control rate
// (ten physics steps each): the target is at most 0.1 s, 100 times faster than real time.
void BM_PlantTenSecondGrasp(benchmark::State& state) {
  for (auto _ : state) {
    GripperPlant plant(PlantConfig{}, 0.044, 0.044);
    for (int i = 0; i < 10000; ++i) plant.step(0.001, 0.0, 0.0);
    benchmark::DoNotOptimize(plant.gap());
  }
}
BENCHMARK(BM_PlantTenSecondGrasp)->Unit(benchmark::kMillisecond);

// The same ten seconds closed through the controller (the C++ side of one simulated grasp).
void BM_ClosedLoopTenSecondGrasp(benchmark::State& state) {
  const auto parameters = tgc_test::gripperParameters();
  const auto urdf = tgc_test::gripperUrdf();
  for (auto _ : state) {
    GripperPlant plant(PlantConfig{}, 0.044, 0.044);
    GraspController controller(parameters, urdf, false);
    Eigen::VectorXd q(2), traj(2);
    std::vector<TactileSample> samples(2);
    q << 0.044, 0.044;
    controller.start(0.0, q);
    for (int i = 0; i < 10000; ++i) {
      const double t = i * 0.001;
      q << plant.position(0), plant.position(1);
      traj.setConstant(t >= 2.0 ? 0.0 : 0.044 * (1.0 - t / 2.0));
      samples[0] = plant.sample(0);
      samples[1] = plant.sample(1);
      const Eigen::VectorXd& cmd = controller.update(t, 0.001, q, traj, samples);
      controller.forceClosure().processPending();
      plant.step(0.001, cmd(0), cmd(1));
    }
    benchmark::DoNotOptimize(plant.gap());
  }
}
BENCHMARK(BM_ClosedLoopTenSecondGrasp)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
