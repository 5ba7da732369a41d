// update() must not touch the heap: a counting operator new, per thread, around 100,000
// control cycles that include contacts, force closure (solved in the cycle), phase changes,
// lost contacts, stale data and run-time parameter changes.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>
#include <random>

#include "allocation_counter.h"
#include "spring_plant.h"
#include "tactile_grasp_controller/core/grasp_controller.h"
#include "test_support.h"

namespace core = tactile_grasp_controller::core;

TEST(Allocation, CounterSeesEveryKindOfAllocation) {
  // The counter itself must be able to fail the test below: operator new, Eigen's aligned
  // allocator, and plain malloc all count.
  tgc_test::startCountingAllocations();
  auto* vector = new std::vector<int>(100);
  const long after_new = tgc_test::stopCountingAllocations();
  tgc_test::startCountingAllocations();
  Eigen::VectorXd eigen_vector(100);
  const long by_eigen = tgc_test::stopCountingAllocations();
  tgc_test::startCountingAllocations();
  void* volatile raw = std::malloc(10);  // volatile: the pair must not be optimised away
  const long by_malloc = tgc_test::stopCountingAllocations();
  delete vector;
  std::free(raw);
  EXPECT_GE(after_new, 1);
  EXPECT_GE(by_eigen, 1);
  EXPECT_GE(by_malloc, 1);
}

TEST(Allocation, UpdateAllocatesNothingOverAHundredThousandCycles) {
  for (auto drift : {core::DriftCompensation::kNone, core::DriftCompensation::kHold}) {
    auto p = tgc_test::gripperParameters();
    p.tuning.mode = core::ForceControlMode::kHold;
    p.drift_compensation = drift;  // the shipped configuration, and with the object frame held
    p.drift_tolerance = 0.0005;
    p.stiffness_estimation = drift == core::DriftCompensation::kHold;  // and the options
    if (drift == core::DriftCompensation::kHold) p.proportional_cutoff = 2.0;
    core::GraspController controller(p, tgc_test::gripperUrdf());
    tgc_test::SpringGripperConfig config;
    config.object_center = 0.006;
    config.noise_std = 0.004;
    tgc_test::SpringGripperPlant plant(config, 0.04);

    Eigen::VectorXd q(2), traj(2), cmd(2);
    std::vector<core::TactileSample> samples(2);
    q << plant.position(0), plant.position(1);
    controller.start(0.0, q);
    std::uint32_t events = 0;
    long phase_changes = 0;
    core::Phase last_phase = core::Phase::kTrajectory;
    core::ForceControlTuning tuning = controller.tuning();
    double frame_time = 0.0;  // s with the object frame held (frame_error > 0)

    tgc_test::startCountingAllocations();
    const double dt = 0.001;
    for (int i = 0; i < 100000; ++i) {
      const double t = i * dt;
      const int in_grasp = i % 20000;  // five grasps of 20 s
      if (in_grasp == 0) controller.start(t, q);
      q << plant.position(0), plant.position(1);
      traj.setConstant(in_grasp >= 2000 ? 0.0 : 0.04 * (1.0 - in_grasp / 2000.0));
      samples[0] = plant.sample(0);
      samples[1] = plant.sample(1);
      if (in_grasp > 12000 && in_grasp < 12300) samples[1].stamp = 0.0;  // right sensor stale
      if (in_grasp == 13000) samples[0].force = std::nan("");            // a NaN sample
      if (in_grasp == 14000) {
        tuning.ki = 6.2;  // run-time parameter change
        controller.setTuning(tuning);
        controller.setGoalForce(0, 2.0);
      }
      cmd = controller.update(t, dt, q, traj, samples);
      if (in_grasp > 16000 && in_grasp < 16500) cmd << 0.045, 0.045;  // opened: contact lost
      plant.step(t, dt, cmd(0), cmd(1));
      events |= controller.status().events;
      if (controller.status().frame_error > 0.0) frame_time += dt;
      if (controller.status().joints[0].phase != last_phase) {
        ++phase_changes;
        last_phase = controller.status().joints[0].phase;
      }
    }
    const long allocations = tgc_test::stopCountingAllocations();

    EXPECT_EQ(allocations, 0);
    // The run really went through what it claims to cover.
    EXPECT_TRUE(events & core::kEventContact);
    EXPECT_TRUE(events & core::kEventForceClosure);
    EXPECT_TRUE(events & core::kEventContactLost);
    EXPECT_TRUE(events & core::kEventSensorStale);
    EXPECT_GE(phase_changes, 10);
    if (drift == core::DriftCompensation::kHold) EXPECT_GT(frame_time, 1.0);  // the frame was held
  }
}

TEST(Allocation, ForceClosureAllocatesNothingOnAnyContactSet) {
  // Random, antipodal, duplicated and frictionless sets of 0 to 8 contacts, both contact
  // models and coarse and fine cones: the solver was sized once, before counting.
  std::mt19937 rng(15);
  std::normal_distribution<double> normal(0.0, 1.0);
  core::FrictionModel soft, point;
  soft.cone_edges = 16;
  point.contact_model = core::ContactModel::kPointWithFriction;
  point.cone_edges = 4;
  core::ForceClosureSolver soft_solver(soft), point_solver(point);
  std::array<core::Contact, core::ForceClosureSolver::kMaxContacts> contacts{};
  int closures = 0, pivots = 0;
  tgc_test::startCountingAllocations();
  for (int trial = 0; trial < 4000; ++trial) {
    const std::size_t n = static_cast<std::size_t>(trial % 9);
    for (std::size_t i = 0; i < n; ++i) {
      contacts[i].position = 0.03 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      contacts[i].normal = -contacts[i].position.normalized();
      if (trial % 3 == 1 && i % 2 == 1) {  // antipodal to the previous one
        contacts[i].position = -contacts[i - 1].position;
        contacts[i].normal = -contacts[i - 1].normal;
      }
      if (trial % 5 == 2 && i > 0) contacts[i] = contacts[i - 1];  // duplicated
    }
    core::ForceClosureSolver& solver = trial % 2 ? soft_solver : point_solver;
    const auto& result = solver.evaluate(contacts.data(), n);
    closures += result.force_closure ? 1 : 0;
    pivots += result.iterations;
  }
  const long allocations = tgc_test::stopCountingAllocations();
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(closures, 500);  // the solver really ran to the end on many of them
  EXPECT_GT(pivots, 10000);
}

TEST(Allocation, ThreeFingerHandEnteringPhaseThreeAllocatesNothing) {
  // The geometric predicate on three chains: each fingertip's contact is evaluated in the cycle
  // in which it arrives, and the third closes the grasp, all under the counter.
  core::GraspController controller(tgc_test::handParameters(), tgc_test::handUrdf());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(9), traj = q;
  std::vector<core::TactileSample> samples(3);
  std::uint32_t events = 0;
  tgc_test::startCountingAllocations();
  for (int grasp = 0; grasp < 20; ++grasp) {
    const double t0 = grasp * 1.0;
    controller.start(t0, q);
    for (int i = 1; i <= 200; ++i) {
      const double t = t0 + 0.001 * i;
      for (int s = 0; s < 3; ++s) samples[s] = {i > 20 + 40 * s ? 0.5 : 0.0, t};
      controller.update(t, 0.001, q, traj, samples);
      events |= controller.status().events;
    }
  }
  const long allocations = tgc_test::stopCountingAllocations();
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(events & core::kEventForceClosure);
  EXPECT_EQ(controller.status().joints[7].phase, core::Phase::kForceControl);
}
