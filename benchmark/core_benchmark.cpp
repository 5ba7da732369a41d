// Google Benchmark of the core's real-time update and of force-closure evaluation.
// Targets on the project's 2-core machines: gripper update <= 2 us, three-finger hand update
// <= 15 us, 5-contact force closure median <= 10 us (in the control cycle). Figures go into the
// README.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "clp_force_closure.h"
#include "tactile_grasp_controller/core/force_closure.h"
#include "tactile_grasp_controller/core/grasp_controller.h"
#include "tactile_grasp_controller/core/gripper_plant.h"
#include "test_support.h"

using namespace tactile_grasp_controller::core;

namespace {

// Steady phase-III update: every sensor in contact, force control running.
void runUpdate(benchmark::State& state, const GraspParameters& p, const std::string& urdf) {
  GraspController controller(p, urdf);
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
  for (int i = 0; i < 2000; ++i) step();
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
std::vector<Contact> onEquator(int n) {
  std::vector<Contact> contacts(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    contacts[i].position = 0.04 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    contacts[i].normal = -contacts[i].position.normalized();
  }
  return contacts;
}

// The real-time solver, sized once, as the control cycle runs it.
void BM_ForceClosure(benchmark::State& state) {
  const auto contacts = onEquator(static_cast<int>(state.range(0)));
  ForceClosureSolver solver{FrictionModel{}};
  for (auto _ : state) {
    const auto& result = solver.evaluate(contacts.data(), contacts.size());
    if (!result.force_closure) state.SkipWithError("expected force closure");
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_ForceClosure)->Arg(2)->Arg(3)->Arg(5)->Arg(8)->Unit(benchmark::kMicrosecond);

// Random contact sets (positions in a 6 cm ball, normals towards the centroid plus noise, most
// of them force-closure): the median, p99 and largest time of one evaluation over the sets.
void BM_ForceClosureRandomSets(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::vector<Contact>> sets(1000, std::vector<Contact>(n));
  for (auto& set : sets) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (auto& c : set) {
      c.position = 0.03 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      centroid += c.position / n;
    }
    for (auto& c : set) {
      const Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
      c.normal = ((centroid - c.position).normalized() + 0.4 * noise).normalized();
    }
  }
  ForceClosureSolver solver{FrictionModel{}};
  int worst = 0;
  double pivots = 0.0, closures = 0.0;
  std::vector<double> times;  // us per set, for the median and the tail over the sets
  for (auto _ : state) {
    for (const auto& set : sets) {
      const auto begin = std::chrono::steady_clock::now();
      const auto& result = solver.evaluate(set.data(), set.size());
      benchmark::DoNotOptimize(result);
      times.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin)
              .count());
      worst = std::max(worst, result.iterations);
      pivots += result.iterations;
      closures += result.force_closure ? 1.0 : 0.0;
    }
  }
  std::sort(times.begin(), times.end());
  state.counters["median_us"] = times[times.size() / 2];
  state.counters["p99_us"] = times[times.size() * 99 / 100];
  state.counters["max_us"] = times.back();
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sets.size()));
  const double evaluations = static_cast<double>(state.iterations()) * sets.size();
  state.counters["worst_pivots"] = worst;
  state.counters["mean_pivots"] = pivots / evaluations;
  state.counters["closure_share"] = closures / evaluations;
}
BENCHMARK(BM_ForceClosureRandomSets)->Arg(5)->Arg(8)->Unit(benchmark::kMillisecond);

// The solver before this one, for the record: CLP's primal simplex with its default settings,
// built afresh per evaluation, as it ran on the worker thread.
void BM_ForceClosureClp(benchmark::State& state) {
  const auto contacts = onEquator(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const auto result = tgc_test::clpForceClosure(contacts, FrictionModel{},
                                                  tgc_test::ClpSettings::kAsTheWorkerRanIt);
    if (!result.force_closure) state.SkipWithError("expected force closure");
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_ForceClosureClp)->Arg(2)->Arg(3)->Arg(5)->Arg(8)->Unit(benchmark::kMicrosecond);

// The three-finger hand's update() in the cycle in which the third fingertip touches: the
// contact set is evaluated and all nine joints enter phase III in that cycle.
void BM_HandUpdateEnteringPhaseThree(benchmark::State& state) {
  GraspController controller(tgc_test::handParameters(), tgc_test::handUrdf());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(9), traj = q;
  std::vector<TactileSample> samples(3);
  double t = 0.0;
  for (auto _ : state) {
    controller.start(t, q);
    for (int i = 1; i <= 3; ++i) {
      t += 0.001;
      for (int s = 0; s < 3; ++s) samples[s] = {s < i ? 0.5 : 0.0, t};
      const auto begin = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(controller.update(t, 0.001, q, traj, samples));
      const auto end = std::chrono::steady_clock::now();
      if (i == 3) state.SetIterationTime(std::chrono::duration<double>(end - begin).count());
    }
    if (controller.status().joints[7].phase != Phase::kForceControl) {
      state.SkipWithError("the third contact did not close the grasp");
      break;
    }
  }
}
BENCHMARK(BM_HandUpdateEnteringPhaseThree)->UseManualTime()->Unit(benchmark::kMicrosecond);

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
    GraspController controller(parameters, urdf);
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
      plant.step(0.001, cmd(0), cmd(1));
    }
    benchmark::DoNotOptimize(plant.gap());
  }
}
BENCHMARK(BM_ClosedLoopTenSecondGrasp)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
