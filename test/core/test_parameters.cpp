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

// A two-finger parameter set whose left sensor is `left` (a YAML flow map), the rest defaults.
std::string withLeftSensor(const std::string& left) {
  return "base_link: gripper_link\n"
         "joints: [gripper_left_finger_joint, gripper_right_finger_joint]\n"
         "sensors:\n"
         "  - " +
         left +
         "\n"
         "  - {name: right, frame: gripper_right_fingertip_sensor_link, normal_axis: [0, 1, 0]}\n";
}

// Loading `yaml` fails with an error for `field` whose message contains `fragment`.
::testing::AssertionResult yamlRejects(const std::string& yaml, const std::string& field,
                                       const std::string& fragment) {
  try {
    core::parametersFromYaml(yaml);
  } catch (const core::InvalidParameters& e) {
    for (const auto& error : e.errors()) {
      if (error.field == field && error.message.find(fragment) != std::string::npos) {
        return ::testing::AssertionSuccess();
      }
    }
    return ::testing::AssertionFailure()
           << "no error for " << field << " containing '" << fragment << "'; got: " << e.what();
  }
  return ::testing::AssertionFailure() << "accepted:\n" << yaml;
}

}  // namespace

TEST(Parameters, TiagoConfigHasThePapersValuesWhereItDoesNotGoBeyondThem) {
  const auto p = gripperParameters();
  EXPECT_TRUE(core::validate(p).empty());
  EXPECT_DOUBLE_EQ(p.tuning.kp, 1.9);
  // Beyond the paper (README, "How the controller decides"): the paper's own experiment-3
  // integral gain, with the force law predicting the delayed forces; first touch by CUSUM.
  EXPECT_DOUBLE_EQ(p.tuning.ki, 6.2);
  EXPECT_TRUE(p.delay_compensation);
  EXPECT_EQ(p.settle_criterion, core::SettleCriterion::kWindow);
  EXPECT_EQ(p.contact_detection, core::ContactDetection::kCusum);
  EXPECT_DOUBLE_EQ(p.reapproach_distance, 0.00025);
  EXPECT_DOUBLE_EQ(p.max_sensor_latency, 0.2);
  EXPECT_FALSE(p.stiffness_estimation);  // an option (README)
  EXPECT_DOUBLE_EQ(p.stiffness_memory, 0.3);
  EXPECT_DOUBLE_EQ(p.stiffness_min_excitation, 5e-5);
  EXPECT_EQ(p.proportional_cutoff, std::numeric_limits<double>::infinity());
  EXPECT_EQ(p.drift_compensation, core::DriftCompensation::kNone);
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
      {[](auto& p) { p.contact_detection = static_cast<core::ContactDetection>(9); },
       "contact_detection", "threshold or cusum"},
      {[](auto& p) { p.noise_sigma = 0; }, "noise_sigma", "must be in (0,"},
      {[](auto& p) { p.contact_min_force = -0.1; }, "contact_min_force", "must be in (0,"},
      {[&](auto& p) { p.false_alarms_per_hour = nan; }, "false_alarms_per_hour", "out of range"},
      {[](auto& p) { p.sensor_rate = 0; }, "sensor_rate", "must be in (0,"},
      {[](auto& p) { p.reapproach_distance = -0.001; }, "reapproach_distance", "must be in [0, 1]"},
      {[&](auto& p) { p.reapproach_distance = nan; }, "reapproach_distance", "out of range"},
      {[](auto& p) { p.max_sensor_latency = 0; }, "max_sensor_latency", "must be in (0, 10]"},
      {[](auto& p) { p.stiffness_min = 0.5; }, "stiffness_min", "must be in [1,"},
      {[](auto& p) { p.stiffness_max = 50.0; }, "stiffness_max", "at least stiffness_min"},
      {[](auto& p) {
         p.stiffness_estimation = true;
         p.tuning.stiffness = 50000.0;
       },
       "stiffness", "must lie within [stiffness_min"},
      {[](auto& p) { p.stiffness_memory = 0; }, "stiffness_memory", "must be in (0, 3600]"},
      {[&](auto& p) { p.stiffness_min_excitation = nan; }, "stiffness_min_excitation",
       "out of range"},
      {[](auto& p) { p.proportional_cutoff = 0; }, "proportional_cutoff", "must be in (0,"},
      {[&](auto& p) { p.proportional_cutoff = nan; }, "proportional_cutoff", "out of range"},
      {[](auto& p) { p.drift_ki = -1; }, "drift_ki", "must be in [0, 1000]"},
      {[](auto& p) { p.drift_kp = 2000; }, "drift_kp", "must be in [0, 1000]"},
      {[](auto& p) { p.drift_max_offset = 2; }, "drift_max_offset", "must be in [0, 1]"},
      {[](auto& p) { p.drift_balance_rate = -1; }, "drift_balance_rate", "must be in [0, 1000]"},
      {[](auto& p) { p.drift_tolerance = 2; }, "drift_tolerance", "must be in [0, 1]"},
      {[](auto& p) { p.drift_compensation = static_cast<core::DriftCompensation>(7); },
       "drift_compensation", "none, hold or always"},
      {[](auto& p) { p.settle_criterion = static_cast<core::SettleCriterion>(5); },
       "settle_criterion", "each_cycle or window"},
      {[](auto& p) {
         p.settle_criterion = core::SettleCriterion::kWindow;
         p.settle_time = 3.0;  // 300 samples at 100 Hz
       },
       "settle_time", "more than 255 samples"},
      {[](auto& p) { p.base_link.clear(); }, "base_link", "must name"},
      {[](auto& p) { p.joints.clear(); }, "joints", "at least one"},
      {[](auto& p) { p.joints.push_back(p.joints[0]); }, "joints", "listed twice"},
      {[](auto& p) { p.sensors.clear(); }, "sensors", "at least one"},
      {[](auto& p) { p.sensors[1].name = "left"; }, "sensors[left].name", "listed twice"},
      {[](auto& p) { p.sensors[0].frame.clear(); }, "sensors[left].frame", "URDF link"},
      {[](auto& p) {
         p.sensors[0].frame.clear();
         p.sensors[0].origin = core::FixedOrigin{};
       },
       "sensors[left].frame", "or give parent (a URDF link) and origin"},
      {[](auto& p) {
         p.sensors[0].parent = "gripper_left_finger_link";
         p.sensors[0].origin = core::FixedOrigin{};
       },
       "sensors[left].parent", "either frame or parent with origin, not both"},
      {[](auto& p) {
         p.sensors[0].frame.clear();
         p.sensors[0].parent = "gripper_left_finger_link";
       },
       "sensors[left].origin", "is required with parent"},
      {[](auto& p) { p.sensors[0].origin = core::FixedOrigin{}; }, "sensors[left].origin",
       "only used with parent"},
      {[&](auto& p) {
         p.sensors[0].frame.clear();
         p.sensors[0].parent = "gripper_left_finger_link";
         p.sensors[0].origin = core::FixedOrigin{{0.08, nan, 0.0}, {0.0, 0.0, 0.0}};
       },
       "sensors[left].origin.xyz", "three finite numbers"},
      {[](auto& p) {
         p.sensors[0].frame.clear();
         p.sensors[0].parent = "gripper_left_finger_link";
         p.sensors[0].origin = core::FixedOrigin{
             {0.08, 0.005, 0.0}, {0.0, std::numeric_limits<double>::infinity(), 0.0}};
       },
       "sensors[left].origin.rpy", "three finite numbers"},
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
      {[](auto& p) { p.overload_stiffness_ratio = -1; }, "overload_stiffness_ratio",
       "must be in [0, 100]"},
      {[](auto& p) { p.overload_stiffness_ratio = std::nan(""); }, "overload_stiffness_ratio",
       "out of range"},
      {[](auto& p) { p.rejoin_speed = -1; }, "rejoin_speed", "must be in (0, 10]"},
      {[](auto& p) { p.friction_coefficient = -0.1; }, "friction_coefficient", "out of range"},
      {[](auto& p) { p.torsion_coefficient = 2; }, "torsion_coefficient", "out of range"},
      {[](auto& p) { p.friction_cone_edges = 2; }, "friction_cone_edges", "must be in [3, 16]"},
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

TEST(Parameters, RunTimeChangesAreJudgedAsTheYamlIs) {
  const auto p = gripperParameters();  // goal 1 N, max 8 N, f_theta 0.21 N, release 0.05 N
  auto tuning = p.tuning;
  tuning.noise_threshold = 0.5;
  EXPECT_TRUE(core::validateTuningChange(p, tuning).empty());
  auto field_of = [](const std::vector<core::ParameterError>& errors, const std::string& field) {
    for (const auto& e : errors)
      if (e.field == field) return true;
    return false;
  };
  tuning.noise_threshold = 0.05;  // at the release threshold
  EXPECT_TRUE(field_of(core::validateTuningChange(p, tuning), "release_threshold"));
  tuning.noise_threshold = 9.0;  // above max_force
  EXPECT_TRUE(field_of(core::validateTuningChange(p, tuning), "sensors[left].max_force"));
  tuning.noise_threshold = 3.0;  // above the goal
  EXPECT_TRUE(field_of(core::validateTuningChange(p, tuning), "sensors[left].goal_force"));
  EXPECT_TRUE(core::validateGoalChange(p, 1, 2.0).empty());
  EXPECT_TRUE(field_of(core::validateGoalChange(p, 1, 0.1), "sensors[right].goal_force"));
  EXPECT_TRUE(field_of(core::validateGoalChange(p, 1, 9.0), "sensors[right].goal_force"));
  EXPECT_TRUE(field_of(core::validateGoalChange(p, 7, 1.0), "sensor"));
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

TEST(Parameters, YamlTakesThePapersBehaviourBack) {
  // The paper's configuration over the shipped one, as the simulation's "paper" controller.
  std::string base = tgc_test::readFile("config/tiago_gripper.yaml");
  for (const char* key : {"contact_detection:", "reapproach_distance:", "delay_compensation:",
                          "settle_criterion:", "stiffness_estimation:", "proportional_cutoff:"}) {
    base.replace(base.find(key), 1, "#");  // comment the shipped line out
  }
  const auto p =
      core::parametersFromYaml(base +
                               "\ncontact_detection: threshold\nreapproach_distance: .inf"
                               "\ndelay_compensation: false\nsettle_criterion: each_cycle"
                               "\nstiffness_estimation: false\nproportional_cutoff: .inf\n");
  EXPECT_EQ(p.contact_detection, core::ContactDetection::kThreshold);
  EXPECT_EQ(p.reapproach_distance, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(p.delay_compensation);
  EXPECT_EQ(p.settle_criterion, core::SettleCriterion::kEachCycle);
  EXPECT_FALSE(p.stiffness_estimation);
  EXPECT_EQ(p.proportional_cutoff, std::numeric_limits<double>::infinity());
  base.replace(base.find("drift_compensation:"), 1, "#");
  EXPECT_EQ(core::parametersFromYaml(base + "\ndrift_compensation: always\n").drift_compensation,
            core::DriftCompensation::kAlways);
  EXPECT_TRUE(yamlRejects(base + "\ndrift_compensation: sometimes\n", "drift_compensation",
                          "none, hold, always"));
  EXPECT_TRUE(yamlRejects(base + "\ncontact_detection: sometimes\n", "contact_detection",
                          "not one of: threshold, cusum"));
  EXPECT_TRUE(yamlRejects(base + "\nsettle_criterion: soon\n", "settle_criterion",
                          "not one of: each_cycle, window"));
  EXPECT_TRUE(
      yamlRejects(base + "\ndelay_compensation: maybe\n", "delay_compensation", "cannot be read"));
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

TEST(Parameters, SensorsGivenAsParentAndOriginLoadFromYaml) {
  const auto p = core::parametersFromYaml(
      withLeftSensor("{name: left, parent: gripper_left_finger_link, normal_axis: [0, -1, 0], "
                     "origin: {xyz: [0.08, 0.005, -0.01], rpy: [0.1, -0.2, 1.5707963]}}"));
  ASSERT_EQ(p.sensors.size(), 2u);
  const auto& left = p.sensors[0];
  EXPECT_TRUE(left.frame.empty());
  EXPECT_EQ(left.parent, "gripper_left_finger_link");
  ASSERT_TRUE(left.origin.has_value());
  EXPECT_EQ(left.origin->xyz, Eigen::Vector3d(0.08, 0.005, -0.01));
  EXPECT_EQ(left.origin->rpy, Eigen::Vector3d(0.1, -0.2, 1.5707963));
  // The other sensor keeps its frame; nothing else changes.
  EXPECT_EQ(p.sensors[1].frame, "gripper_right_fingertip_sensor_link");
  EXPECT_TRUE(p.sensors[1].parent.empty());
  EXPECT_FALSE(p.sensors[1].origin.has_value());
  // As in a URDF <origin>, xyz or rpy may be left out: zero.
  const auto only_xyz = core::parametersFromYaml(
      withLeftSensor("{name: left, parent: gripper_left_finger_link, origin: {xyz: [0.08, 0, 0]}, "
                     "normal_axis: [0, -1, 0]}"));
  EXPECT_EQ(only_xyz.sensors[0].origin->rpy, Eigen::Vector3d::Zero());
  EXPECT_EQ(only_xyz.sensors[0].origin->xyz, Eigen::Vector3d(0.08, 0, 0));
}

TEST(Parameters, YamlSensorFrameErrorsNameTheField) {
  const std::string parent = "name: left, parent: gripper_left_finger_link, ";
  EXPECT_TRUE(yamlRejects(withLeftSensor("{name: left, normal_axis: [0, -1, 0]}"),
                          "sensors[left].frame", "or give parent"));
  EXPECT_TRUE(yamlRejects(withLeftSensor("{" + parent +
                                         "frame: gripper_left_fingertip_sensor_link,"
                                         " origin: {xyz: [0, 0, 0]}}"),
                          "sensors[left].parent", "not both"));
  EXPECT_TRUE(yamlRejects(withLeftSensor("{" + parent + "normal_axis: [0, -1, 0]}"),
                          "sensors[left].origin", "required with parent"));
  EXPECT_TRUE(yamlRejects(withLeftSensor("{name: left, frame: gripper_left_fingertip_sensor_link, "
                                         "origin: {xyz: [0, 0, 0]}}"),
                          "sensors[left].origin", "only used with parent"));
  EXPECT_TRUE(yamlRejects(withLeftSensor("{" + parent + "origin: {xyz: [0.08, 0.005]}}"),
                          "sensors[0].origin.xyz", "three components"));
  EXPECT_TRUE(yamlRejects(withLeftSensor("{" + parent + "origin: {xyz: [a, b, c]}}"),
                          "sensors[0].origin.xyz", "cannot be read"));
  EXPECT_TRUE(yamlRejects(withLeftSensor("{" + parent + "origin: {xyz: [0, 0, 0], rpy: 0}}"),
                          "sensors[0].origin.rpy", "cannot be read"));
  EXPECT_TRUE(
      yamlRejects(withLeftSensor("{" + parent + "origin: {xyz: [0, 0, 0], rpy: [.nan, 0, 0]}}"),
                  "sensors[left].origin.rpy", "three finite numbers"));
  EXPECT_TRUE(
      yamlRejects(withLeftSensor("{" + parent + "origin: {xyz: [0, 0, 0], quat: [0, 0, 0, 1]}}"),
                  "sensors[0].origin.quat", "not a key of origin"));
  EXPECT_TRUE(yamlRejects(withLeftSensor("{" + parent + "origin: [0.08, 0.005, 0]}"),
                          "sensors[0].origin", "must be a map"));
  EXPECT_TRUE(yamlRejects(withLeftSensor("{" + parent + "offset: [0.08, 0.005, 0]}"),
                          "sensors[0].offset", "not a known sensor parameter"));
}

TEST(Parameters, StockTiagoSensorsReplaceOnlyTheSensors) {
  const auto base = gripperParameters();
  const auto p = tgc_test::gripperParametersWith("config/tiago_gripper_stock_urdf.yaml");
  EXPECT_TRUE(core::validate(p).empty());
  ASSERT_EQ(p.sensors.size(), 2u);
  const char* parents[] = {"gripper_left_finger_link", "gripper_right_finger_link"};
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ(p.sensors[s].name, base.sensors[s].name);
    EXPECT_TRUE(p.sensors[s].frame.empty());
    EXPECT_EQ(p.sensors[s].parent, parents[s]);
    ASSERT_TRUE(p.sensors[s].origin.has_value());
    EXPECT_DOUBLE_EQ(p.sensors[s].goal_force, base.sensors[s].goal_force);
    EXPECT_DOUBLE_EQ(p.sensors[s].max_force, base.sensors[s].max_force);
  }
  EXPECT_EQ(p.base_link, base.base_link);
  EXPECT_EQ(p.joints, base.joints);
  EXPECT_DOUBLE_EQ(p.tuning.kp, base.tuning.kp);
  EXPECT_DOUBLE_EQ(p.tuning.noise_threshold, base.tuning.noise_threshold);
}
