#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "tactile_grasp_controller/core/parameters.h"
#include "test_support.h"

namespace core = tactile_grasp_controller::core;
using tgc_test::gripperParameters;

namespace {

// The error list names `field` and its message contains `fragment`.
::testing::AssertionResult rejects(const core::GraspParameters& p, const std::string& field,
                                   const std::string& fragment) {
  const auto errors = core::validate(p);
  for (const auto& e : errors) {
    if (e.field == field && e.message.find(fragment) != std::string::npos) {
      return ::testing::AssertionSuccess();
    }
  }
  std::string all;
  for (const auto& e : errors) all += "\n  " + e.field + ": " + e.message;
  return ::testing::AssertionFailure()
         << "no error for " << field << " containing '" << fragment << "'; got:" << all;
}

}  // namespace

TEST(Parameters, TiagoConfigHasThePapersValues) {
  const auto p = gripperParameters();
  EXPECT_TRUE(core::validate(p).empty());
  EXPECT_DOUBLE_EQ(p.tuning.kp, 1.9);
  EXPECT_DOUBLE_EQ(p.tuning.ki, 3.2);
  EXPECT_DOUBLE_EQ(p.tuning.noise_threshold, 0.21);
  EXPECT_EQ(p.contact_samples, 1);
  ASSERT_EQ(p.sensors.size(), 2u);
  EXPECT_EQ(p.joints[0], "gripper_left_finger_joint");
}

TEST(Parameters, EveryInvalidFieldIsNamedWithItsRange) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    std::function<void(core::GraspParameters&)> spoil;
    std::string field, fragment;
  };
  const std::vector<Case> cases = {
      {[](auto& p) { p.tuning.kp = -1; }, "kp", "must be in [0, 1000]"},
      {[&](auto& p) { p.tuning.kp = nan; }, "kp", "out of range"},
      {[](auto& p) { p.tuning.ki = 1e6; }, "ki", "must be in [0, 1000]"},
      {[](auto& p) { p.tuning.kp = p.tuning.ki = 0; }, "kp", "cannot both be 0"},
      {[](auto& p) { p.tuning.stiffness = 0; }, "stiffness", "must be in [1, 1e+07]"},
      {[](auto& p) { p.tuning.noise_threshold = 0; }, "noise_threshold", "must be in (0,"},
      {[](auto& p) { p.tuning.mode = static_cast<core::ForceControlMode>(7); }, "mode",
       "hold or finish"},
      {[](auto& p) { p.base_link.clear(); }, "base_link", "must name"},
      {[](auto& p) { p.joints.clear(); }, "joints", "at least one"},
      {[](auto& p) { p.joints.push_back(p.joints[0]); }, "joints", "listed twice"},
      {[](auto& p) { p.sensors.clear(); }, "sensors", "at least one"},
      {[](auto& p) { p.sensors[1].name = "left"; }, "sensors[left].name", "listed twice"},
      {[](auto& p) { p.sensors[0].frame.clear(); }, "sensors[left].frame", "URDF link"},
      {[](auto& p) {
         p.sensors[0].normal_axis = {0, 2, 0};
       },
       "sensors[left].normal_axis", "unit vector"},
      {[](auto& p) { p.sensors[0].max_force = 0.1; }, "sensors[left].max_force", "out of range"},
      {[](auto& p) { p.sensors[0].goal_force = 9; }, "sensors[left].goal_force",
       "must be in (0, 8]"},
      {[](auto& p) { p.sensors[0].goal_force = 0.2; }, "sensors[left].goal_force",
       "above noise_threshold"},
      {[](auto& p) { p.release_threshold = 0.3; }, "release_threshold", "below noise_threshold"},
      {[](auto& p) { p.contact_samples = 0; }, "contact_samples", "must be in [1, 1000]"},
      {[](auto& p) { p.release_samples = 0; }, "release_samples", "must be in [1, 1000]"},
      {[](auto& p) { p.sensor_timeout = 0; }, "sensor_timeout", "must be in (0, 10]"},
      {[](auto& p) { p.goal_tolerance = -1; }, "goal_tolerance", "out of range"},
      {[](auto& p) { p.settle_time = -1; }, "settle_time", "out of range"},
      {[](auto& p) { p.jacobian_damping = 0; }, "jacobian_damping", "must be in (0, 1]"},
      {[](auto& p) { p.max_delta_q = 0; }, "max_delta_q", "must be in (0, 1]"},
      {[](auto& p) { p.backoff_speed = 0; }, "backoff_speed", "must be in (0, 1]"},
      {[](auto& p) { p.rejoin_speed = -1; }, "rejoin_speed", "must be in (0, 10]"},
      {[](auto& p) { p.friction_coefficient = -0.1; }, "friction_coefficient", "out of range"},
      {[](auto& p) { p.torsion_coefficient = 2; }, "torsion_coefficient", "out of range"},
      {[](auto& p) { p.friction_cone_edges = 2; }, "friction_cone_edges", "must be in [3, 64]"},
      {[](auto& p) { p.closure_predicate = core::ClosurePredicate::kSubsets; }, "closure_subsets",
       "at least one subset"},
      {[](auto& p) {
         p.closure_predicate = core::ClosurePredicate::kSubsets;
         p.closure_subsets = {{"left", "thumb"}};
       },
       "closure_subsets", "'thumb' is not a configured sensor"},
      {[](auto& p) { p.closure_subsets = {{"left"}}; }, "closure_subsets", "only used with"},
  };
  for (const auto& c : cases) {
    auto p = gripperParameters();
    c.spoil(p);
    EXPECT_TRUE(rejects(p, c.field, c.fragment));
    EXPECT_THROW(core::checkParameters(p), core::InvalidParameters) << c.field;
  }
}

TEST(Parameters, TuningIsValidatedOnItsOwn) {
  core::ForceControlTuning tuning;
  EXPECT_TRUE(core::validate(tuning).empty());
  tuning.stiffness = -5;
  ASSERT_EQ(core::validate(tuning).size(), 1u);
  EXPECT_EQ(core::validate(tuning)[0].field, "stiffness");
}

TEST(Parameters, GoalAboveMaximumIsRejected) {
  const auto p = gripperParameters();
  EXPECT_TRUE(core::validateGoalForce(p.sensors[0], 2.0).empty());
  const auto errors = core::validateGoalForce(p.sensors[0], 9.0);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "sensors[left].goal_force");
}

TEST(Parameters, ExceptionTextListsEveryError) {
  auto p = gripperParameters();
  p.tuning.kp = -1;
  p.sensor_timeout = -1;
  try {
    core::checkParameters(p);
    FAIL() << "expected InvalidParameters";
  } catch (const core::InvalidParameters& e) {
    EXPECT_EQ(e.errors().size(), 2u);
    EXPECT_NE(std::string(e.what()).find("kp: -1 is out of range"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("sensor_timeout"), std::string::npos);
  }
}

TEST(Parameters, YamlRejectsUnknownKeysWrongTypesAndBadSyntax) {
  const std::string base = tgc_test::readFile("config/tiago_gripper.yaml");
  try {
    core::parametersFromYaml(base + "\nkp_gain: 2.0\n");
    FAIL() << "unknown key accepted";
  } catch (const core::InvalidParameters& e) {
    EXPECT_EQ(e.errors().at(0).field, "kp_gain");
  }
  try {
    core::parametersFromYaml(base + "\ncontact_samples: many\n");
    FAIL() << "wrong type accepted";
  } catch (const core::InvalidParameters& e) {
    EXPECT_EQ(e.errors().at(0).field, "contact_samples");
  }
  try {
    core::parametersFromYaml(base + "\nmode: sometimes\n");
    FAIL() << "unknown mode accepted";
  } catch (const core::InvalidParameters& e) {
    EXPECT_EQ(e.errors().at(0).field, "mode");
  }
  EXPECT_THROW(core::parametersFromYaml("kp: [1, 2"), std::runtime_error);
  EXPECT_THROW(core::parametersFromYaml("- just\n- a list\n"), std::runtime_error);
  EXPECT_THROW(core::parametersFromYamlFile("/nonexistent/grasp.yaml"), std::runtime_error);
}

TEST(Parameters, YamlValuesAreValidated) {
  const std::string base = tgc_test::readFile("config/tiago_gripper.yaml");
  try {
    core::parametersFromYaml(base + "\nki: -3\n");
    FAIL() << "negative ki accepted";
  } catch (const core::InvalidParameters& e) {
    EXPECT_EQ(e.errors().at(0).field, "ki");
  }
}

TEST(Parameters, EnumNamesRoundTrip) {
  for (auto mode : {core::ForceControlMode::kHold, core::ForceControlMode::kFinish}) {
    EXPECT_EQ(core::parseForceControlMode(core::toString(mode)), mode);
  }
  for (auto predicate : {core::ClosurePredicate::kGeometric, core::ClosurePredicate::kAllSensors,
                         core::ClosurePredicate::kSubsets}) {
    EXPECT_EQ(core::parseClosurePredicate(core::toString(predicate)), predicate);
  }
  EXPECT_THROW(core::parseContactModel("rigid"), std::invalid_argument);
}
