// Physics of the simulated gripper against expectations worked out independently of it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tactile_grasp_controller/core/gripper_plant.h"

namespace core = tactile_grasp_controller::core;
using core::GripperPlant;
using core::PlantConfig;

namespace {

PlantConfig quietConfig() {
  PlantConfig c;
  c.load_cell.noise_std = {0.0, 0.0};
  c.load_cell.quantum = 0.0;
  return c;
}

void run(GripperPlant& plant, double seconds, double left, double right) {
  for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) plant.step(0.001, left, right);
}

}  // namespace

TEST(GripperPlant, FreeFingerFollowsItsCommandWithinTheVelocityLimit) {
  auto c = quietConfig();
  c.with_object = false;
  GripperPlant plant(c, 0.04, 0.04);
  plant.step(0.1, 0.0, 0.04);
  // 0.1 s at most 0.05 m/s: no more than 5 mm travelled.
  EXPECT_GE(plant.position(0), 0.04 - 0.05 * 0.1 - 1e-9);
  run(plant, 2.0, 0.01, 0.04);
  EXPECT_NEAR(plant.position(0), 0.01, 1e-4);
  EXPECT_NEAR(plant.position(1), 0.04, 1e-9);
}

TEST(GripperPlant, StaticDeflectionIsForceOverStiffness) {
  // A bottle that does not slide; the left finger pressed on it with a 3 mm position error.
  auto c = quietConfig();
  c.object.mass = 10.0;
  c.object.static_friction = c.object.kinetic_friction = 10.0;
  c.object.elastic_limit = 0.05;  // stay elastic
  GripperPlant plant(c, 0.04, 0.04);
  const double surface = c.object.diameter / 2 - c.finger_offset;  // q where the left one touches
  run(plant, 3.0, surface - 0.003, 0.04);
  const double force = plant.contactForce(0);
  // The servo spring and the contact spring in series share the 3 mm.
  const double expected = 0.003 / (1.0 / c.servo.stiffness + 1.0 / c.object.stiffness);
  EXPECT_NEAR(force, expected, 0.01 * expected);
  EXPECT_NEAR(surface - plant.position(0), force / c.object.stiffness, 1e-6);
  EXPECT_NEAR(plant.objectDisplacement(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(plant.contactForce(1), 0.0);
}

TEST(GripperPlant, ObjectBelowItsStaticFrictionStaysAboveItSlides) {
  auto c = quietConfig();
  c.object.mass = 0.1;  // static friction 0.5 * 0.1 * 9.81 = 0.49 N
  const double limit = c.object.static_friction * c.object.mass * c.gravity;
  {
    GripperPlant plant(c, 0.04, 0.04);
    plant.setExternalForce(0.9 * limit);
    run(plant, 1.0, 0.04, 0.04);
    EXPECT_DOUBLE_EQ(plant.objectDisplacement(), 0.0);
  }
  {
    GripperPlant plant(c, 0.04, 0.04);
    plant.setExternalForce(1.5 * limit);
    run(plant, 0.1, 0.04, 0.04);
    // Net force 1.5 mu_s m g - mu_k m g, from rest: x = a t^2 / 2.
    const double a =
        (1.5 * limit - c.object.kinetic_friction * c.object.mass * c.gravity) / c.object.mass;
    EXPECT_NEAR(plant.objectDisplacement(), 0.5 * a * 0.1 * 0.1, 0.02 * 0.5 * a * 0.01);
  }
}

TEST(GripperPlant, FingerPushesALightObjectAlong) {
  auto c = quietConfig();
  c.object.mass = 0.002;
  GripperPlant plant(c, 0.04, 0.04);
  // Only the left finger closes: it reaches the object after 0.4 s, then pushes it along
  // (before the object meets the open right finger, at about 0.8 s).
  run(plant, 0.6, 0.0, 0.04);
  EXPECT_LT(plant.objectDisplacement(), -0.01);
  EXPECT_LT(plant.contactForce(0), 0.1);  // pushing 2 g takes almost no force
}

TEST(GripperPlant, SensorNoiseMatchesItsConfiguration) {
  PlantConfig c;
  c.with_object = false;
  c.load_cell.noise_std = {0.029, 0.023};
  c.load_cell.bias_error = {0.01, -0.02};
  c.load_cell.quantum = 0.0;
  GripperPlant plant(c, 0.04, 0.04);
  std::vector<double> left, right;
  double last_stamp = -1;
  for (int i = 0; i < 200000; ++i) {  // 200 s at 100 Hz: 20,000 samples
    plant.step(0.001, 0.04, 0.04);
    if (plant.sample(0).stamp > last_stamp) {
      last_stamp = plant.sample(0).stamp;
      left.push_back(plant.sample(0).force);
      right.push_back(plant.sample(1).force);
    }
  }
  ASSERT_NEAR(static_cast<double>(left.size()), 20000, 2);
  auto stats = [](const std::vector<double>& v) {
    double mean = 0, var = 0;
    for (double x : v) mean += x;
    mean /= v.size();
    for (double x : v) var += (x - mean) * (x - mean);
    return std::pair{mean, std::sqrt(var / (v.size() - 1))};
  };
  const auto [ml, sl] = stats(left);
  const auto [mr, sr] = stats(right);
  // Standard errors: sigma / sqrt(n) ~ 2e-4 N for the mean, ~1.4e-4 N for sigma.
  EXPECT_NEAR(ml, 0.01, 1e-3);
  EXPECT_NEAR(mr, -0.02, 1e-3);
  EXPECT_NEAR(sl, 0.029, 1e-3);
  EXPECT_NEAR(sr, 0.023, 1e-3);
}

TEST(GripperPlant, SamplesAreSlowLateAndQuantised) {
  PlantConfig c;
  c.load_cell.rate = 100;
  c.load_cell.latency = 0.01;
  c.load_cell.quantum = 0.01;
  GripperPlant plant(c, 0.04, 0.04);
  std::vector<double> stamps;
  double last = -1;
  for (int i = 0; i < 1000; ++i) {
    plant.step(0.001, 0.04, 0.04);
    const auto& s = plant.sample(0);
    if (s.stamp > last) {
      last = s.stamp;
      stamps.push_back(s.stamp);
      EXPECT_GE(plant.time() - s.stamp, 0.01 - 1e-9);  // never earlier than the latency
      EXPECT_NEAR(std::remainder(s.force, 0.01), 0.0, 1e-9);
    }
  }
  ASSERT_GE(stamps.size(), 98u);
  for (std::size_t i = 1; i < stamps.size(); ++i)
    EXPECT_NEAR(stamps[i] - stamps[i - 1], 0.01, 1e-9);
}

TEST(GripperPlant, SameSeedSameTraceOtherSeedOtherNoise) {
  auto trace = [](std::uint32_t seed) {
    PlantConfig c;
    c.seed = seed;
    GripperPlant plant(c, 0.04, 0.04);
    std::vector<double> values;
    for (int i = 0; i < 3000; ++i) {
      plant.step(0.001, 0.0, 0.0);
      values.push_back(plant.sample(0).force);
      values.push_back(plant.objectPosition());
    }
    return values;
  };
  EXPECT_EQ(trace(7), trace(7));
  EXPECT_NE(trace(7), trace(8));
}

TEST(GripperPlant, SqueezeBeyondTheElasticLimitDeformsForGood) {
  auto c = quietConfig();
  GripperPlant gentle(c, 0.04, 0.04), hard(c, 0.04, 0.04);
  const double touch = c.object.diameter / 2 - c.finger_offset;
  run(gentle, 3.0, touch - 0.001, touch - 0.001);  // ~0.5 N: elastic
  run(hard, 3.0, 0.0, 0.0);                        // the servo's full effort
  EXPECT_DOUBLE_EQ(gentle.plasticDeformation(), 0.0);
  EXPECT_DOUBLE_EQ(gentle.restDiameter(), c.object.diameter);
  EXPECT_GT(hard.plasticDeformation(), 0.01);
  // The held gap is smaller than the diameter left after release: part of the squeeze is elastic.
  EXPECT_LT(hard.gap(), hard.restDiameter());
}

TEST(GripperPlant, HeldOverloadDecaysToTheContinuousEffort) {
  auto c = quietConfig();
  c.object.mass = 10.0;
  c.object.static_friction = c.object.kinetic_friction = 10.0;
  c.object.stiffness = 5000.0;
  c.object.elastic_limit = 0.05;  // a hard object: the servo saturates against it
  GripperPlant plant(c, 0.04, 0.04);
  run(plant, 1.0, 0.0, 0.0);
  EXPECT_NEAR(plant.effortLimit(0), c.servo.max_effort, 1e-9);
  const double early = plant.contactForce(0);
  run(plant, c.servo.overload_time + 5 * c.servo.protection_time_constant, 0.0, 0.0);
  EXPECT_NEAR(plant.effortLimit(0), c.servo.continuous_effort, 0.1);
  EXPECT_LT(plant.contactForce(0), early);
  EXPECT_NEAR(plant.contactForce(0), c.servo.continuous_effort, 0.2);
}

TEST(GripperPlant, InvalidSettingsNameTheirField) {
  auto expectError = [](auto spoil, const std::string& field) {
    PlantConfig c;
    double q0 = 0.04;
    spoil(c, q0);
    try {
      GripperPlant plant(c, q0, 0.04);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const core::InvalidPlantConfig& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectError([](PlantConfig& c, double&) { c.object.mass = -0.1; }, "object.mass");
  expectError([](PlantConfig& c, double&) { c.object.diameter = 0.2; },
              "object.diameter = 0.2 is wider than the gripper's opening");
  expectError([](PlantConfig& c, double&) { c.object.stiffness = 0; }, "object.stiffness");
  expectError([](PlantConfig& c, double&) { c.object.kinetic_friction = 0.9; },
              "object.kinetic_friction");
  expectError([](PlantConfig& c, double&) { c.object.hardening = 1.0; }, "object.hardening");
  expectError([](PlantConfig& c, double&) { c.object.offset = 0.03; }, "object.offset");
  expectError([](PlantConfig& c, double&) { c.servo.max_effort = std::nan(""); },
              "servo.max_effort");
  expectError([](PlantConfig& c, double&) { c.servo.continuous_effort = 20; },
              "servo.continuous_effort");
  expectError([](PlantConfig& c, double&) { c.load_cell.rate = 0; }, "load_cell.rate");
  expectError([](PlantConfig& c, double&) { c.load_cell.noise_std[1] = -1; },
              "load_cell.noise_std[1]");
  expectError([](PlantConfig& c, double&) { c.physics_dt = 0.01; }, "physics_dt");
  expectError([](PlantConfig&, double& q0) { q0 = 0.05; }, "q0_left");
}
