// The grasp controller's decisions, independent of any middleware: contact detection, the
// per-joint phase machine, force closure, the PI force law and the safety envelope. A
// ros_control plugin, a simulator or a test calls update() once per control cycle.
//
// Phases, per joint (the paper, Fig. 2):
//   I   follow the trajectory command.
//   II  a sensor on one of the joint's chains is in contact: hold the measured position of the
//       moment the contact was detected.
//   III the contact set was found force-closure: q_cmd = q_III + J^+ u (eqs. 2-6), where q_III
//       is the position held in phase II. Eq. (6) writes q(t); reading it as the held contact
//       position keeps the law a position law, whose response is first order and free of
//       overshoot for any stiffness ratio (integrating from the measured position instead makes
//       the proportional term act 1000 times a second and overshoots). With
//       delay_compensation, u is computed from each force predicted to the present: the
//       sample plus k times the sensor's motion into the object since it was taken. With
//       stiffness_estimation, k is learnt from the forces against the squeeze at their
//       stamps (StiffnessEstimator; the configured k is its prior), and with a finite
//       proportional_cutoff the proportional term sees the force through a low-pass.
// Priority: a joint on several chains is in the highest phase of any of them.
//
// Lost contacts:
//   - in II, the sensor's chain returns to I and resumes the trajectory, approaching it at
//     rejoin_speed, so the finger closes again, slowly, until it touches; it closes no further
//     than reapproach_distance (along the sensor's normal) past where it was when the grasp's
//     first contact on that chain began (the stamp of the evidence's first sample, not its
//     late arrival), and retreats there at rejoin_speed if it is further in, so a light touch
//     that was lost (the object slid away) cannot push the object further; once back there,
//     the cut is lifted when a sensor on another chain touches or every sensor has touched
//     in this grasp (the object is held or bounded from the other sides);
//   - in III, force closure is broken: every phase-III chain drops to II holding its last
//     command (never a larger force), and the chain that lost contact returns to I as above.
//
// Safety envelope: goals are clamped to [0, max_force]; a force above max_force moves the
// chain back along -n at backoff_speed; URDF joint limits and max_delta_q bound the command in
// III, and an integral stops growing while a bound cuts the command in the direction it pushes
// (anti-windup by clamping); a stale or NaN sensor freezes
// its chain at its last command; a non-finite joint position freezes every joint.
//
// Real time: update() and every setter marked so allocate nothing, lock nothing and log
// nothing. Force closure with the geometric predicate is solved in the cycle in which the
// contact set changes (ForceClosureSolver, a bounded simplex on preallocated storage).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tactile_grasp_controller/core/contact_detector.h"
#include "tactile_grasp_controller/core/force_closure.h"
#include "tactile_grasp_controller/core/grasp_force_law.h"
#include "tactile_grasp_controller/core/object_frame.h"
#include "tactile_grasp_controller/core/parameters.h"
#include "tactile_grasp_controller/core/sensor_kinematics.h"
#include "tactile_grasp_controller/core/stiffness_estimator.h"

namespace tactile_grasp_controller::core {

enum class GraspOutcome : std::uint8_t {
  kRunning = 0,
  kSucceeded = 1,   // FINISH: every sensor settled on its goal
  kNotSettled = 2,  // FINISH: not settled settle_timeout after entering phase III; holding
};

// Bits of GraspStatus::events, set for the one cycle in which the event happened.
enum GraspEvent : std::uint32_t {
  kEventContact = 1u << 0,          // a sensor detected contact
  kEventContactLost = 1u << 1,      // a sensor released contact
  kEventForceClosure = 1u << 2,     // chains entered phase III
  kEventClosureBroken = 1u << 3,    // a phase-III contact was lost
  kEventGoalReached = 1u << 4,      // FINISH succeeded
  kEventSensorStale = 1u << 5,      // a sensor became stale
  kEventOverload = 1u << 6,         // a force exceeded its max_force
  kEventSensorInvalid = 1u << 7,    // a sensor gave a non-finite force
  kEventSettleTimeout = 1u << 8,    // FINISH did not settle within settle_timeout
  kEventClosureUnsolved = 1u << 9,  // the force-closure programme gave no answer (retried)
};

struct SensorStatus {
  Phase phase = Phase::kTrajectory;
  bool contact = false;
  bool stale = false;    // no accepted sample within sensor_timeout (ContactDetector)
  bool invalid = false;  // the last accepted sample's force was not finite
  bool overload = false;
  std::uint32_t rejected = 0;  // samples rejected for their stamp, since construction
  SampleRejection last_rejection = SampleRejection::kNone;
  double force = 0.0;  // N
  double goal = 0.0;   // N, after clamping
  double error = 0.0;  // N, goal - force
};

struct JointStatus {
  Phase phase = Phase::kTrajectory;
  bool frozen = false;   // held at its last command (stale sensor, bad input, finished)
  double command = 0.0;  // rad or m
  double delta = 0.0;    // rad or m, J^+ u of eq. (5), 0 outside phase III
};

struct GraspStatus {
  std::vector<SensorStatus> sensors;
  std::vector<JointStatus> joints;
  ForceClosureResult closure;  // of the last evaluation
  GraspOutcome outcome = GraspOutcome::kRunning;
  int unsettled_sensor = -1;        // kNotSettled: the sensor with the largest |error|
  double force_control_time = 0.0;  // s since this grasp first entered phase III
  double stiffness = 0.0;           // N/m, the k of eq. (3) in use (estimated or configured)
  // drift_compensation: m, how far the phase-III contacts' centroid is from where the frame
  // was taken (0 without a held frame)
  double frame_error = 0.0;
  std::uint32_t events = 0;  // GraspEvent bits of this cycle
  bool joint_state_invalid = false;
  // now or dt not usable (not finite, dt not positive): every joint held where it was commanded
  bool time_invalid = false;
};

// The detector configuration of every sensor (the CUSUM designed from the parameters).
// Non-real-time.
ContactDetector::Config contactDetectorConfig(const GraspParameters& parameters);
// The stiffness estimator's bounds and forgetting (per sample at sensor_rate).
StiffnessEstimator::Config stiffnessEstimatorConfig(const GraspParameters& parameters);
ObjectFrame::Config objectFrameConfig(const GraspParameters& parameters);

class GraspController {
 public:
  // At most this many sensors; the geometric predicate takes at most
  // ForceClosureSolver::kMaxContacts.
  static constexpr std::size_t kMaxSensors = 32;

  // Non-real-time. Validates the parameters (InvalidParameters) and builds the sensor chains
  // from the URDF (KinematicsError).
  GraspController(const GraspParameters& parameters, const std::string& urdf_xml);

  // Real-time. Begins a grasp: every joint in phase I, detectors and integrals reset. The
  // grasp continues from q_command, the command last sent to the joints (a preempting goal
  // starts where the last one left the fingers, so its first cycle is bounded against it);
  // where it is not a number, from q_measured; where neither is, from the last command. Within
  // the joints' limits.
  void start(double now, const Eigen::VectorXd& q_measured, const Eigen::VectorXd& q_command);
  void start(double now, const Eigen::VectorXd& q_measured) { start(now, q_measured, q_measured); }

  // Real-time. Between grasps: keeps every sensor's freshness (arrivals, rejections) current
  // without commanding anything, so that a grasp starts with the sensors' true state.
  void observe(double now, const std::vector<TactileSample>& samples);

  // Real-time. One control cycle. `q_trajectory` is what the trajectory controller would
  // command now; samples are the latest of each sensor, in parameter order. Returns q_cmd.
  const Eigen::VectorXd& update(double now, double dt, const Eigen::VectorXd& q_measured,
                                const Eigen::VectorXd& q_trajectory,
                                const std::vector<TactileSample>& samples);

  // Real-time setters (values validated by the caller with validateTuningChange() and
  // validateGoalChange() against inForce(); goals are clamped to [0, max_force] regardless).
  void setTuning(const ForceControlTuning& tuning);
  void setGoalForce(std::size_t sensor, double goal);

  const GraspStatus& status() const { return status_; }
  // A sensor that is stale or invalid: its chain is frozen.
  static bool faulty(const SensorStatus& sensor) { return sensor.stale || sensor.invalid; }
  const Eigen::VectorXd& command() const { return command_; }
  const GraspParameters& parameters() const { return parameters_; }
  const ForceControlTuning& tuning() const { return tuning_; }
  // The configured parameters with the tuning and goals set since: what a run-time change is
  // validated against. Not real-time (a copy).
  GraspParameters inForce() const;
  const SensorKinematics& kinematics() const { return kinematics_; }

 private:
  void detectContacts(double now, const std::vector<TactileSample>& samples);
  void evaluateForceClosure();
  bool predicateHolds(std::uint64_t mask) const;
  void enterForceControl(std::uint64_t mask);
  void breakForceClosure();
  void computeCommands(double dt, const Eigen::VectorXd& q_trajectory);
  void applyEnvelope(double dt, const Eigen::VectorXd& q_trajectory);
  void updateOutcome(double dt);
  bool windsUp(std::size_t sensor) const;
  double closingDirection(std::size_t joint) const;
  bool overloadPredicted() const;
  double stopWhereItIs(std::size_t joint) const;
  double motionInto(std::size_t sensor, const Eigen::Ref<const Eigen::VectorXd>& to,
                    const Eigen::Ref<const Eigen::VectorXd>& from) const;
  void holdForAntiWindup(std::size_t joint);
  void refreshJointPhases();
  void recordFirstContacts();
  void recordHistory(double now);
  int historyColumn(double stamp) const;
  bool windowSettled(std::size_t sensor) const;
  void clearSettleWindow(std::size_t sensor) { settle_count_[sensor] = 0; }
  void predictForces();
  void estimateStiffness();
  void filterProportionalForces(double dt);
  double squeezeAt(int column) const;
  Eigen::Vector3d centroid() const;
  Eigen::Vector3d imbalance() const;
  // The mean of term(s) over the frame's sensors (only those also active, with active_only);
  // zero without any. Allocation-free: term returns a fixed-size vector.
  template <typename Term>
  Eigen::Vector3d frameMean(bool active_only, Term term) const {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (std::size_t s = 0; s < detectors_.size(); ++s) {
      if (!frame_sensor_[s] || (active_only && !active_sensor_[s])) continue;
      sum += term(s);
      ++count;
    }
    return count > 0 ? Eigen::Vector3d(sum / count) : sum;
  }
  double reapproachLimit(std::size_t joint, double wanted);

  GraspParameters parameters_;
  ForceControlTuning tuning_;
  SensorKinematics kinematics_;
  ForceClosureSolver closure_;
  GraspForceLaw law_;
  std::vector<ContactDetector> detectors_;
  std::vector<std::vector<int>> joint_sensors_;   // sensors whose chain contains the joint
  std::vector<std::uint64_t> joint_sensor_mask_;  // the same, as bits
  std::vector<std::uint64_t> subset_masks_;

  // Per sensor.
  std::uint64_t contact_mask_ = 0;
  std::uint64_t force_control_mask_ = 0;
  std::vector<std::uint8_t> active_sensor_, integrate_;
  Eigen::VectorXd forces_, goals_;
  Eigen::VectorXd control_forces_;       // what the PI law sees: forces_, or their prediction
  Eigen::VectorXd proportional_forces_;  // what its proportional term sees (low-passed)
  double filtered_squeeze_force_ = 0.0;  // N, the low-passed mean of the phase-III forces
  bool filter_started_ = false;
  // stiffness_estimation: k learnt from force against squeeze; squeeze_reference_q_ is where
  // the joints were when the phase-III set last changed (the squeeze's zero).
  StiffnessEstimator estimator_;
  Eigen::VectorXd squeeze_reference_q_;
  double stiffness_ = 0.0;  // N/m, in use
  // drift_compensation: the frame held at the phase-III contacts' centroid, its sensors.
  ObjectFrame object_frame_;
  std::vector<std::uint8_t> frame_sensor_;
  bool frame_held_ = false;  // the frame holds the object this cycle
  bool holdsFrame() const;
  bool frameMayStart() const;
  Eigen::Vector3d commandedTranslation() const;
  // settle_criterion window: each phase-III sensor's latest new samples (a ring per row).
  static constexpr int kSettleSamples = ParameterLimits::kMaxSettleSamples + 1;
  static constexpr int kMinSettleSamples = 3;
  Eigen::MatrixXd settle_force_, settle_stamp_;
  std::vector<int> settle_next_, settle_count_;
  Eigen::MatrixXd normals_;
  std::array<Contact, ForceClosureSolver::kMaxContacts> contacts_{};

  // Per joint.
  // rejoining_: 0 on its trajectory, 1 back to it at rejoin_speed (after contact),
  // kCatchingUp within max_delta_q per cycle (after a freeze).
  static constexpr std::uint8_t kCatchingUp = 2;
  std::vector<std::uint8_t> active_joint_, rejoining_;
  // entered_: the joint entered force control this cycle; stopped_: an approaching joint held
  // where its finger was (a fault or an overload), once, until that ends.
  std::vector<std::uint8_t> entered_, stopped_;
  std::vector<std::int8_t> clamp_direction_;  // +1 / -1: a bound cut the command up / down
  // Per joint, this cycle: the overloaded sensor's J.n (0: none) and the back-off's step.
  Eigen::VectorXd overload_along_, overload_shift_;
  // Where each joint was when the grasp's first contact on one of its chains was detected,
  // and how far that sensor moves along its normal per unit of the joint (0: not recorded).
  Eigen::VectorXd first_contact_q_, first_contact_along_;
  std::uint64_t first_contact_pending_ = 0;  // sensors whose first contact awaits kinematics
  std::vector<std::uint8_t> reapproached_;   // back within reapproach_distance since the cut
  std::uint64_t touched_mask_ = 0;           // sensors that had contact in this grasp
  // The measured joint positions of the last kHistory cycles (a ring), to find where a joint
  // was when a contact's first sample was taken.
  static constexpr int kHistory = 1024;
  Eigen::MatrixXd history_q_;
  Eigen::MatrixXd history_command_;  // the command in force (sent the cycle before)
  Eigen::VectorXd history_t_;
  int history_next_ = 0, history_size_ = 0;
  Eigen::VectorXd hold_, command_, last_command_, q_measured_;

  // Force closure bookkeeping.
  bool closure_dirty_ = false;  // the contact set changed since the last evaluation
  // An unsolved evaluation is retried on a later cycle (the contacts move), at most this often.
  static constexpr int kClosureRetryCycles = 10;
  int closure_retry_in_ = 0;  // cycles until the retry; 0: none pending
  double settled_time_ = 0.0;
  bool started_ = false;

  GraspStatus status_;
};

}  // namespace tactile_grasp_controller::core
