// Every parameter of the grasp controller, in one place, with the validation that guards it.
// Units are SI: N, m, rad, s. Non-real-time: validation and loading allocate.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tactile_grasp_controller/core/phase.h"

namespace tactile_grasp_controller::core {

// A fixed transform in URDF's <origin> convention: the child frame is translated by xyz (m) in
// the parent frame and rotated by rpy (rad): roll about x, pitch about y, yaw about z, fixed
// axes, R = Rz(yaw) Ry(pitch) Rx(roll).
struct FixedOrigin {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
};

// One fingertip force sensor. Its frame, whose origin is the contact point, is given in one of
// two ways: `frame`, a URDF link, or `parent`, a URDF link, and `origin`, the sensor frame's
// fixed pose relative to it (for robot descriptions without a link at the sensor).
struct SensorParameters {
  std::string name;                   // as in the tactile message
  std::string frame;                  // URDF link whose origin is the contact point, or empty
  std::string parent;                 // URDF link the sensor is fixed to, or empty
  std::optional<FixedOrigin> origin;  // with parent only (required there): sensor in parent
  // Unit vector, in the sensor frame, pointing from the sensor into the object: the direction
  // in which a positive force pushes the object.
  Eigen::Vector3d normal_axis{0.0, 0.0, 1.0};
  double goal_force = 1.0;  // N, target normal force in phase III
  double max_force = 10.0;  // N, hard limit: goals are clamped to it, forces above it back off
};

// The parameters that may change at run time (services, dynamic_reconfigure). Plain values
// only, so that a copy of the same shape never allocates.
struct ForceControlTuning {
  double kp = 1.9;                // 1, proportional gain of eq. (4)
  double ki = 3.2;                // 1/s, integral gain of eq. (4)
  double stiffness = 1000.0;      // N/m, object stiffness k of eq. (3)
  double noise_threshold = 0.21;  // N, f_theta: contact above it
  ForceControlMode mode = ForceControlMode::kFinish;
};

struct GraspParameters {
  // Kinematics.
  std::string base_link;            // hand base frame; every vector is expressed in it
  std::vector<std::string> joints;  // controlled joints, in the controller's order
  std::vector<SensorParameters> sensors;

  ForceControlTuning tuning;

  // Contact detection.
  // threshold: contact_samples samples above f_theta (the paper's); cusum: a CUSUM designed
  // from noise_sigma, contact_min_force, sensor_rate and false_alarms_per_hour (cusum.h)
  ContactDetection contact_detection = ContactDetection::kThreshold;
  double noise_sigma = 0.045;           // N, the calibrated noise of one sample (cusum)
  double contact_min_force = 0.1;       // N, the smallest touch to find quickly (cusum)
  double false_alarms_per_hour = 0.01;  // 1/h per sensor, on noise alone (cusum)
  double sensor_rate = 100.0;           // Hz, the sensors' sample rate (cusum)
  double release_threshold = 0.1;       // N, contact is released below it (hysteresis, < f_theta)
  int contact_samples = 1;              // consecutive new samples above f_theta to declare contact
  int release_samples = 3;      // consecutive new samples below release_threshold to release
  double sensor_timeout = 0.1;  // s, a sensor without an accepted sample for this long is stale
  // s, largest offset between a sample's stamp and the controller's clock that is accepted:
  // stamps later than now + skew or earlier than now - (max_sensor_latency + skew) are rejected
  double max_stamp_skew = 0.05;
  // s, the oldest a sample may be when it arrives (acquisition to the controller), beyond
  // max_stamp_skew: older samples are rejected. Staleness is judged by arrival, apart from it.
  double max_sensor_latency = 0.1;

  // Phase III.
  // Predict each force to the present before the PI law uses it: the measured force plus
  // stiffness times the sensor's motion into the object since the sample was taken (a Smith
  // predictor on Hooke's law), so that the sensors' latency is not in the loop. The paper's: off.
  bool delay_compensation = false;
  double goal_tolerance = 0.05;  // N, |f - f_goal| within it counts as reached (FINISH)
  double settle_time = 0.5;      // s, FINISH succeeds after this long within tolerance
  // each_cycle (every cycle within goal_tolerance for settle_time) or window (the mean and the
  // standard deviation of the new samples of the last settle_time, so that the sensor's noise
  // alone cannot keep FINISH from succeeding)
  SettleCriterion settle_criterion = SettleCriterion::kEachCycle;
  double settle_timeout = 15.0;    // s, FINISH fails if not settled this long after entering III
  double jacobian_damping = 1e-3;  // m, damped least squares lambda in J^T (J J^T + l^2 I)^-1
  // Learn the k of eq. (3) and of the prediction online from the phase-III forces against the
  // squeeze at their stamps (stiffness_estimator.h); `stiffness` is the prior and what is used
  // until the squeeze has varied by stiffness_min_excitation. The paper's: off.
  bool stiffness_estimation = false;
  double stiffness_min = 100.0;              // N/m, floor of the estimate
  double stiffness_max = 1.0e5;              // N/m, ceiling of the estimate
  double stiffness_memory = 0.3;             // s, forgetting time constant (at sensor_rate)
  double stiffness_min_excitation = 5.0e-5;  // m, sd of the squeeze in the memory to learn
  // Hold the object where force closure found it (object_frame.h): the common translation of
  // the phase-III contacts follows a PI law on the object's position instead of the forces, so
  // that a push is resisted rather than given way to; none, hold (in HOLD mode) or always.
  // The paper's: none (its section III-C leaves drift to future work).
  DriftCompensation drift_compensation = DriftCompensation::kNone;
  double drift_kp = 0.5;           // 1, proportional gain on the centroid's offset
  double drift_ki = 2.0;           // 1/s, integral gain
  double drift_max_offset = 0.01;  // m, bound of the integral term per axis
  // 1/s and m: the frame follows the forces' balance this fast, no further than drift_tolerance
  // from where it was taken (an object creeping towards one pad, a table that holds it)
  double drift_balance_rate = 1.0;
  double drift_tolerance = 0.0;
  // Hz, cut-off of a first-order low-pass on the force that the proportional term of eq. (4)
  // sees (the integral needs none), so that Kp does not pass the sensor noise into the
  // command; infinite: unfiltered (the paper's)
  double proportional_cutoff = std::numeric_limits<double>::infinity();

  // Safety envelope.
  double max_delta_q = 5e-5;    // rad or m per cycle, largest command change in II and III
  double backoff_speed = 0.01;  // m/s, retreat along -n while a force exceeds max_force
  // 1, how many times stiffer than k the object may be: in force control no joint closes
  // while the commands sent since a sensor's sample could, at that stiffness, have pushed its
  // force past max_force (a latency the samples cannot show; 0: off, only measured overloads)
  double overload_stiffness_ratio = 5.0;
  // m/s or rad/s, how fast a chain that lost contact in phase II returns to its trajectory:
  // slowly, so that the sensor's latency does not let it run into the object again
  double rejoin_speed = 0.01;
  // m, how far past the position of its first contact a chain that lost contact may close
  // again (measured along the sensor's normal); infinite: back onto the trajectory (paper's)
  double reapproach_distance = std::numeric_limits<double>::infinity();

  // Force closure.
  ClosurePredicate closure_predicate = ClosurePredicate::kGeometric;
  std::vector<std::vector<std::string>> closure_subsets;  // sensor names, kSubsets only
  ContactModel contact_model = ContactModel::kSoftFinger;
  double friction_coefficient = 0.3;   // 1, conservative Coulomb mu
  double torsion_coefficient = 0.005;  // m, mu_tau in |f_tau| <= mu_tau f_z
  int friction_cone_edges = 8;         // sides of the inscribed pyramid approximating a cone
};

// One rejected field: its YAML/ROS name and why.
struct ParameterError {
  std::string field;
  std::string message;  // "kp = -1 is out of range: must be > 0"
};

// Thrown by the checked entry points with every error of a parameter set in what().
class InvalidParameters : public std::invalid_argument {
 public:
  explicit InvalidParameters(std::vector<ParameterError> errors);
  const std::vector<ParameterError>& errors() const { return errors_; }

 private:
  std::vector<ParameterError> errors_;
};

// Limits shared by validation and the run-time setters (services clamp or reject with them).
struct ParameterLimits {
  static constexpr double kMaxGain = 1000.0;
  static constexpr double kMinStiffness = 1.0;    // N/m
  static constexpr double kMaxStiffness = 1.0e7;  // N/m
  static constexpr double kMaxForce = 1000.0;     // N
  static constexpr int kMaxSamples = 1000;
  // settle_criterion window: at most this many samples in settle_time * sensor_rate
  static constexpr int kMaxSettleSamples = 255;
  static constexpr int kMinConeEdges = 3;
  // The force-closure programme is solved in the control cycle: with 8 contacts and 16 edges
  // (153 rows) it takes at most about 150 pivots; at 64 edges it may need more than its limit.
  static constexpr int kMaxConeEdges = 16;
};

std::vector<ParameterError> validate(const ForceControlTuning& tuning);
std::vector<ParameterError> validate(const GraspParameters& parameters);

// Validate one sensor goal against its max_force: goals above the maximum are rejected here
// (services) and clamped in the controller (never a larger force).
std::vector<ParameterError> validateGoalForce(const SensorParameters& sensor, double goal);

// A run-time change judged exactly as the YAML is: validate() of the parameters in force with
// the change made. The services, dynamic_reconfigure and the bindings all use these, so that no
// setter accepts what the YAML would refuse (f_theta at or below the release threshold, above a
// max_force or a goal; a goal at or below f_theta). Not real-time: they copy the parameters.
std::vector<ParameterError> validateTuningChange(GraspParameters in_force,
                                                 const ForceControlTuning& tuning);
std::vector<ParameterError> validateGoalChange(GraspParameters in_force, std::size_t sensor,
                                               double goal);

// Throws InvalidParameters when validate() finds anything.
void checkParameters(const GraspParameters& parameters);

// YAML: the keys are the field names above (see config/tiago_gripper.yaml). Unknown keys are
// errors, so that a typo cannot silently fall back to a default. Both throw
// InvalidParameters (or std::runtime_error for unreadable YAML) and validate the result.
GraspParameters parametersFromYaml(const std::string& yaml_text);
GraspParameters parametersFromYamlFile(const std::string& path);

}  // namespace tactile_grasp_controller::core
