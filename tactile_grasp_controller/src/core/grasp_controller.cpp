#include "tactile_grasp_controller/core/grasp_controller.h"

#include <algorithm>
#include <cmath>

namespace tactile_grasp_controller::core {
namespace {

FrictionModel frictionOf(const GraspParameters& p) {
  return {p.contact_model, p.friction_coefficient, p.torsion_coefficient, p.friction_cone_edges};
}

const GraspParameters& checked(const GraspParameters& p) {
  checkParameters(p);
  if (p.sensors.size() > GraspController::kMaxSensors) {
    throw InvalidParameters({{"sensors", "at most " + std::to_string(GraspController::kMaxSensors) +
                                             " sensors are supported"}});
  }
  if (p.closure_predicate == ClosurePredicate::kGeometric &&
      p.sensors.size() > ForceClosureSolver::kMaxContacts) {
    throw InvalidParameters(
        {{"sensors", "closure_predicate geometric takes at most " +
                         std::to_string(ForceClosureSolver::kMaxContacts) +
                         " sensors; use all_sensors or closure_subsets for more"}});
  }
  return p;
}

bool has(std::uint64_t mask, std::size_t bit) { return (mask >> bit) & 1u; }

// The mask of every one of n sensors.
std::uint64_t allSensors(std::size_t n) { return n >= 64 ? ~0ull : (1ull << n) - 1; }

void copyFreshness(const ContactStatus& in, SensorStatus& out) {
  out.stale = in.stale;
  out.invalid = in.invalid;
  out.rejected = in.rejected;
  out.last_rejection = in.last_rejection;
}

}  // namespace

ContactDetector::Config contactDetectorConfig(const GraspParameters& p) {
  ContactDetector::Config config;
  config.noise_threshold = p.tuning.noise_threshold;
  config.release_threshold = p.release_threshold;
  config.contact_samples = p.contact_samples;
  config.release_samples = p.release_samples;
  config.timeout = p.sensor_timeout;
  config.max_stamp_skew = p.max_stamp_skew;
  config.max_latency = p.max_sensor_latency;
  config.detection = p.contact_detection;
  if (config.detection == ContactDetection::kCusum) {
    const CusumDesign design =
        designCusum(p.noise_sigma, p.contact_min_force, p.sensor_rate, p.false_alarms_per_hour);
    config.cusum_drift = design.drift;
    config.cusum_threshold = design.threshold;
  }
  return config;
}

StiffnessEstimator::Config stiffnessEstimatorConfig(const GraspParameters& p) {
  StiffnessEstimator::Config config;
  config.floor = p.stiffness_min;
  config.ceiling = p.stiffness_max;
  config.forgetting = std::exp(-1.0 / (p.stiffness_memory * p.sensor_rate));
  config.min_excitation = p.stiffness_min_excitation;
  return config;
}

ObjectFrame::Config objectFrameConfig(const GraspParameters& p) {
  return {p.drift_kp, p.drift_ki, p.drift_max_offset, p.drift_balance_rate, p.drift_tolerance};
}

GraspController::GraspController(const GraspParameters& parameters, const std::string& urdf_xml)
    : parameters_(checked(parameters)),
      tuning_(parameters.tuning),
      kinematics_(urdf_xml, parameters.base_link, parameters.joints, parameters.sensors),
      closure_(frictionOf(parameters)) {
  const std::size_t n = parameters_.sensors.size();
  const std::size_t nj = parameters_.joints.size();
  law_.configure(n, nj, parameters_.jacobian_damping);

  detectors_.resize(n);
  const ContactDetector::Config config = contactDetectorConfig(parameters_);
  for (auto& detector : detectors_) detector.configure(config);

  joint_sensors_.resize(nj);
  joint_sensor_mask_.assign(nj, 0);
  for (std::size_t s = 0; s < n; ++s) {
    for (int j : kinematics_.chainJoints(s)) {
      joint_sensors_[j].push_back(static_cast<int>(s));
      joint_sensor_mask_[j] |= 1ull << s;
    }
  }
  for (const auto& subset : parameters_.closure_subsets) {
    std::uint64_t mask = 0;
    for (const auto& name : subset) {
      for (std::size_t s = 0; s < n; ++s) {
        if (parameters_.sensors[s].name == name) mask |= 1ull << s;
      }
    }
    subset_masks_.push_back(mask);
  }

  active_sensor_.assign(n, 0);
  integrate_.assign(n, 1);
  forces_ = control_forces_ = proportional_forces_ = Eigen::VectorXd::Zero(n);
  estimator_.configure(stiffnessEstimatorConfig(parameters_));
  estimator_.reset(tuning_.stiffness);
  stiffness_ = tuning_.stiffness;
  squeeze_reference_q_ = Eigen::VectorXd::Zero(nj);
  object_frame_.configure(objectFrameConfig(parameters_));
  frame_sensor_.assign(n, 0);
  settle_force_ = settle_stamp_ =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), kSettleSamples);
  settle_next_.assign(n, 0);
  settle_count_.assign(n, 0);
  goals_ = Eigen::VectorXd::Zero(n);
  for (std::size_t s = 0; s < n; ++s) goals_(s) = parameters_.sensors[s].goal_force;
  normals_ = Eigen::MatrixXd::Zero(3, n);
  active_joint_.assign(nj, 0);
  rejoining_.assign(nj, 0);
  entered_.assign(nj, 0);
  stopped_.assign(nj, 0);
  reapproached_.assign(nj, 0);
  clamp_direction_.assign(nj, 0);
  overload_along_ = overload_shift_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nj));
  hold_ = command_ = last_command_ = q_measured_ = Eigen::VectorXd::Zero(nj);
  first_contact_q_ = first_contact_along_ = Eigen::VectorXd::Zero(nj);
  history_q_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nj), kHistory);
  history_command_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nj), kHistory);
  history_t_ = Eigen::VectorXd::Zero(kHistory);
  status_.sensors.resize(n);
  status_.joints.resize(nj);
  status_.stiffness = stiffness_;
}

void GraspController::setTuning(const ForceControlTuning& tuning) {
  // A k set by hand is the new prior: what was learnt of the old one is dropped.
  if (tuning.stiffness != tuning_.stiffness) {
    estimator_.reset(tuning.stiffness);
    stiffness_ = parameters_.stiffness_estimation ? estimator_.estimate() : tuning.stiffness;
    status_.stiffness = stiffness_;
  }
  tuning_ = tuning;
  for (auto& detector : detectors_) detector.setNoiseThreshold(tuning.noise_threshold);
}

GraspParameters GraspController::inForce() const {
  GraspParameters in_force = parameters_;
  in_force.tuning = tuning_;
  for (std::size_t s = 0; s < in_force.sensors.size(); ++s) {
    in_force.sensors[s].goal_force = goals_(static_cast<Eigen::Index>(s));
  }
  return in_force;
}

void GraspController::setGoalForce(std::size_t sensor, double goal) {
  if (sensor >= parameters_.sensors.size()) return;
  const double max_force = parameters_.sensors[sensor].max_force;
  const double clamped = std::isfinite(goal) ? std::clamp(goal, 0.0, max_force) : 0.0;
  if (clamped != goals_(sensor)) clearSettleWindow(sensor);  // settled on the new goal only
  goals_(sensor) = clamped;
}

void GraspController::start(double now, const Eigen::VectorXd& q_measured,
                            const Eigen::VectorXd& q_command) {
  (void)now;
  for (auto& detector : detectors_) detector.reset();
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    law_.resetIntegral(s);
    clearSettleWindow(s);
  }
  contact_mask_ = force_control_mask_ = 0;
  filter_started_ = false;
  std::fill(frame_sensor_.begin(), frame_sensor_.end(), 0);
  frame_held_ = false;
  estimator_.reset(tuning_.stiffness);  // a new grasp may hold another object
  stiffness_ = parameters_.stiffness_estimation ? estimator_.estimate() : tuning_.stiffness;
  std::fill(active_sensor_.begin(), active_sensor_.end(), 0);
  std::fill(clamp_direction_.begin(), clamp_direction_.end(), 0);
  std::fill(active_joint_.begin(), active_joint_.end(), 0);
  std::fill(rejoining_.begin(), rejoining_.end(), 0);
  std::fill(entered_.begin(), entered_.end(), 0);
  std::fill(stopped_.begin(), stopped_.end(), 0);
  hold_ = q_measured;
  first_contact_along_.setZero();
  first_contact_pending_ = 0;
  touched_mask_ = 0;
  std::fill(reapproached_.begin(), reapproached_.end(), 0);
  // A new grasp continues from the last command (JTC starts a new trajectory from its
  // desired state): its first cycle is bounded against what was last sent, as any other.
  // Per joint: the command last sent if it is a number, else the measured position if it is
  // one, else what this controller last commanded; within the joint's limits.
  const bool given = q_command.size() == q_measured.size();
  for (std::size_t j = 0; j < status_.joints.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    double value = command_(i);
    if (given && std::isfinite(q_command(i))) {
      value = q_command(i);
    } else if (std::isfinite(q_measured(i))) {
      value = q_measured(i);
    }
    const JointLimits& limits = kinematics_.limits(j);
    command_(i) = std::clamp(value, limits.lower, limits.upper);
  }
  last_command_ = command_;
  closure_dirty_ = false;
  closure_retry_in_ = 0;
  settled_time_ = 0.0;
  for (std::size_t s = 0; s < status_.sensors.size(); ++s) {
    // Freshness is the sensor's, not the grasp's: it carries over.
    const ContactStatus& in = detectors_[s].status();
    status_.sensors[s] = SensorStatus{};
    copyFreshness(in, status_.sensors[s]);
  }
  for (auto& j : status_.joints) j = JointStatus{};
  status_.closure = ForceClosureResult{};
  status_.outcome = GraspOutcome::kRunning;
  status_.unsettled_sensor = -1;
  status_.force_control_time = 0.0;
  status_.stiffness = stiffness_;
  status_.frame_error = 0.0;
  status_.events = 0;
  started_ = true;
}

void GraspController::observe(double now, const std::vector<TactileSample>& samples) {
  if (samples.size() != detectors_.size() || !std::isfinite(now)) return;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    copyFreshness(detectors_[s].update(now, samples[s]), status_.sensors[s]);
  }
}

const Eigen::VectorXd& GraspController::update(double now, double dt,
                                               const Eigen::VectorXd& q_measured,
                                               const Eigen::VectorXd& q_trajectory,
                                               const std::vector<TactileSample>& samples) {
  if (!started_) start(now, q_measured);
  status_.events = 0;
  last_command_ = command_;

  status_.joint_state_invalid = !q_measured.allFinite();
  // A clock that is not a number would judge no sample stale, a dt that is not positive would
  // unwind the integral: neither moves a joint.
  status_.time_invalid = !std::isfinite(now) || !std::isfinite(dt) || !(dt > 0.0);
  if (status_.joint_state_invalid || status_.time_invalid || samples.size() != detectors_.size()) {
    // Nothing can be trusted: hold every joint where it was commanded; a phase-I joint
    // rejoins its trajectory gradually afterwards, never in one step. The sensors' freshness
    // goes on being judged (a dropout during a joint-state fault is still reported).
    if (!status_.time_invalid) observe(now, samples);
    for (std::size_t j = 0; j < status_.joints.size(); ++j) {
      status_.joints[j].frozen = true;
      if (status_.joints[j].phase == Phase::kTrajectory && !rejoining_[j]) {
        rejoining_[j] = kCatchingUp;
      }
    }
    return command_;
  }
  q_measured_ = q_measured;
  recordHistory(now);

  detectContacts(now, samples);
  // Kinematics only where they are used: force control, a closure request, a back-off. Phase I
  // needs none, which keeps the trajectory-following cycle cheap.
  bool overload = false, fault = false;
  for (const auto& sensor : status_.sensors) {
    overload = overload || sensor.overload;
    fault = fault || faulty(sensor);
  }
  if (closure_retry_in_ > 0 && --closure_retry_in_ == 0) closure_dirty_ = contact_mask_ != 0;
  if (force_control_mask_ != 0 || closure_dirty_ || overload || fault ||
      first_contact_pending_ != 0) {
    kinematics_.update(q_measured_);
    for (std::size_t s = 0; s < detectors_.size(); ++s) normals_.col(s) = kinematics_.normal(s);
  }
  recordFirstContacts();
  evaluateForceClosure();
  computeCommands(dt, q_trajectory);
  applyEnvelope(dt, q_trajectory);
  updateOutcome(dt);
  return command_;
}

void GraspController::detectContacts(double now, const std::vector<TactileSample>& samples) {
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    auto& out = status_.sensors[s];
    const bool was_stale = out.stale;
    const bool was_invalid = out.invalid;
    const bool was_contact = out.contact;
    const ContactStatus& in = detectors_[s].update(now, samples[s]);
    copyFreshness(in, out);
    out.force = in.force;
    out.contact = in.contact;
    out.goal = goals_(s);
    out.error = out.goal - out.force;
    forces_(s) = in.force;
    if (in.new_sample && has(force_control_mask_, s)) {
      settle_force_(s, settle_next_[s]) = in.force;
      settle_stamp_(s, settle_next_[s]) = in.stamp;
      settle_next_[s] = (settle_next_[s] + 1) % kSettleSamples;
      if (settle_count_[s] < kSettleSamples) ++settle_count_[s];
    }
    if (out.stale && !was_stale) status_.events |= kEventSensorStale;
    if (out.invalid && !was_invalid) status_.events |= kEventSensorInvalid;

    const bool overload = !faulty(out) && in.force > parameters_.sensors[s].max_force;
    if (overload && !out.overload) status_.events |= kEventOverload;
    out.overload = overload;

    if (out.contact && !was_contact) {
      status_.events |= kEventContact;
      contact_mask_ |= 1ull << s;
      closure_dirty_ = true;
      first_contact_pending_ |= 1ull << s;
      touched_mask_ |= 1ull << s;
      // Phase II: every phase-I joint of this chain stops where it is.
      for (int j : kinematics_.chainJoints(s)) {
        if (status_.joints[j].phase == Phase::kTrajectory) {
          status_.joints[j].phase = Phase::kContact;
          hold_(j) = q_measured_(j);
          rejoining_[j] = 0;
        }
      }
    } else if (!out.contact && was_contact) {
      status_.events |= kEventContactLost;
      contact_mask_ &= ~(1ull << s);
      if (has(force_control_mask_, s)) breakForceClosure();
      closure_dirty_ = closure_dirty_ && contact_mask_ != 0;
    }
  }
  refreshJointPhases();
}

void GraspController::breakForceClosure() {
  status_.events |= kEventClosureBroken;
  force_control_mask_ = 0;
  std::fill(frame_sensor_.begin(), frame_sensor_.end(), 0);
  frame_held_ = false;
  status_.frame_error = 0.0;
  for (std::size_t j = 0; j < status_.joints.size(); ++j) {
    if (status_.joints[j].phase == Phase::kForceControl) {
      status_.joints[j].phase = Phase::kContact;
      hold_(j) = command_(j);  // keep the force it had, never more
    }
  }
  // The remaining contacts are evaluated afresh.
  closure_dirty_ = contact_mask_ != 0;
}

// A joint is in the highest phase of its chains; a joint that leaves II for I approaches the
// trajectory gradually.
void GraspController::refreshJointPhases() {
  for (std::size_t j = 0; j < status_.joints.size(); ++j) {
    Phase phase = Phase::kTrajectory;
    for (int s : joint_sensors_[j]) {
      if (has(force_control_mask_, s)) {
        phase = Phase::kForceControl;
        break;
      }
      if (has(contact_mask_, s)) phase = Phase::kContact;
    }
    auto& joint = status_.joints[j];
    if (joint.phase != Phase::kTrajectory && phase == Phase::kTrajectory) rejoining_[j] = 1;
    joint.phase = phase;
  }
}

// The newest recorded cycle not after `stamp`; the oldest one if the stamp is older than the
// history, the current one if it is not finite.
int GraspController::historyColumn(double stamp) const {
  int column = (history_next_ + kHistory - 1) % kHistory;  // this cycle
  if (!std::isfinite(stamp)) return column;
  for (int k = 0; k < history_size_; ++k) {
    column = (history_next_ + kHistory - 1 - k) % kHistory;
    if (history_t_(column) <= stamp) break;
  }
  return column;
}

// drift_compensation: whether the frame is held in this mode.
bool GraspController::holdsFrame() const {
  return parameters_.drift_compensation == DriftCompensation::kAlways ||
         (parameters_.drift_compensation == DriftCompensation::kHold &&
          tuning_.mode == ForceControlMode::kHold);
}

// The frame is taken once the contacts have equalised their forces on the goals (every frame
// sensor within goal_tolerance), where the per-sensor loops have slid the object as little as
// the paper's do, so that the frame does not freeze the unequal forces of force closure; or
// once a frame joint stands at its joint limit, beyond which the per-sensor loops would finish
// the squeeze by pushing the object with the other finger.
bool GraspController::frameMayStart() const {
  bool reached = true;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (!frame_sensor_[s]) continue;
    if (!active_sensor_[s] || std::abs(goals_(s) - forces_(s)) > parameters_.goal_tolerance) {
      reached = false;
    }
  }
  if (reached) return true;
  for (std::size_t j = 0; j < status_.joints.size(); ++j) {
    if (!active_joint_[j]) continue;
    const JointLimits& limits = kinematics_.limits(j);
    if (last_command_(j) <= limits.lower || last_command_(j) >= limits.upper) return true;
  }
  return false;
}

// m, the contacts' common motion the law commanded last cycle (the mean of the frame rows).
Eigen::Vector3d GraspController::commandedTranslation() const {
  return frameMean(false, [&](std::size_t s) {
    return Eigen::Vector3d(law_.control().segment<3>(3 * static_cast<Eigen::Index>(s)));
  });
}

// m, the centroid of the frame's contacts (kinematics of this cycle): what the frame holds.
// Not the object's position estimated from the forces' imbalance (centroid less
// sum_i n_i f_i / (N k)): when the table holds the object, moving the fingers together changes
// the centroid and that term alike, the estimate does not move, and its integral wanders.
Eigen::Vector3d GraspController::centroid() const {
  return frameMean(false, [&](std::size_t s) { return Eigen::Vector3d(kinematics_.position(s)); });
}

// m, how far the contacts' unequal forces would shift the object between compliant contacts,
// sum_i n_i f_i / (N k): the frame is moved against it, slowly and within drift_tolerance,
// so that an object creeping towards one pad is followed instead of squeezed unevenly.
Eigen::Vector3d GraspController::imbalance() const {
  return frameMean(true, [&](std::size_t s) {
    return Eigen::Vector3d(normals_.col(s) * (control_forces_(s) / stiffness_));
  });
}

// m, the squeeze at a recorded cycle: the mean over the phase-III sensors of each one's motion
// into the object since the squeeze reference (kinematics of this cycle).
double GraspController::squeezeAt(int column) const {
  double squeeze = 0.0;
  int active = 0;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (!active_sensor_[s]) continue;
    squeeze += motionInto(s, history_q_.col(column), squeeze_reference_q_);
    ++active;
  }
  return active > 0 ? squeeze / active : 0.0;
}

// stiffness_estimation: each phase-III sensor's new sample against the squeeze when it was
// taken (its stamp in the history, so the sensors' latency does not bias k). One estimate for
// the grasp: a grasped object moves with the fingers, so only the squeeze, the mean of their
// motions, indents it.
void GraspController::estimateStiffness() {
  if (!parameters_.stiffness_estimation) return;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    const ContactStatus& in = detectors_[s].status();
    if (!active_sensor_[s] || !in.new_sample) continue;
    estimator_.update(squeezeAt(historyColumn(in.stamp)), in.force);
  }
  stiffness_ = estimator_.estimate();
}

// proportional_cutoff: a first-order low-pass at the control rate on the squeeze's force (the
// mean over the phase-III sensors) that the proportional term sees. Each sensor's difference
// from that mean passes unfiltered: the prediction takes the latency out of the squeeze but
// not out of the fingers' difference (an object that cannot slide), and a filter's lag there
// would take what margin the latency leaves. When force control begins the filter starts at
// the mean goal, so that the proportional term rises from zero instead of stepping the
// command (a bumpless transfer: the first latency after entry is blind, and a step sized by a
// misjudged k runs into the object before any sample can tell).
void GraspController::filterProportionalForces(double dt) {
  proportional_forces_ = control_forces_;
  const double cutoff = parameters_.proportional_cutoff;
  if (!std::isfinite(cutoff)) return;
  double mean = 0.0, goal = 0.0;
  int active = 0;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (!active_sensor_[s]) continue;
    mean += control_forces_(s);
    goal += goals_(s);
    ++active;
  }
  if (active == 0) {
    filter_started_ = false;
    return;
  }
  mean /= active;
  if (!filter_started_) filtered_squeeze_force_ = goal / active;
  filter_started_ = true;
  filtered_squeeze_force_ +=
      (1.0 - std::exp(-2.0 * M_PI * cutoff * dt)) * (mean - filtered_squeeze_force_);
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (active_sensor_[s]) proportional_forces_(s) += filtered_squeeze_force_ - mean;
  }
}

// Smith predictor on Hooke's law: each phase-III force as it is now, from the sample taken
// `latency` ago plus k times the squeeze since then. The squeeze is the mean of the active
// sensors' motions into the object (kinematics of this cycle): a grasped object that slides
// moves with the fingers, so one finger's own motion is not its indentation; their mean is
// what compresses it (both forces alike).
void GraspController::predictForces() {
  control_forces_ = forces_;
  if (!parameters_.delay_compensation) return;
  double squeeze = 0.0;  // m, the mean motion into the object since each sensor's sample
  int active = 0;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (!active_sensor_[s]) continue;
    const int column = historyColumn(detectors_[s].status().stamp);
    squeeze += motionInto(s, q_measured_, history_q_.col(column));
    ++active;
  }
  if (active == 0) return;
  squeeze /= active;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (active_sensor_[s]) control_forces_(s) = forces_(s) + stiffness_ * squeeze;
  }
}

// settle_criterion window: the new samples of the last settle_time (their stamps), at least
// kMinSettleSamples of them, have a mean within goal_tolerance of the goal and a standard
// deviation at most goal_tolerance; false until the ring holds a sample at least settle_time
// older than the newest, or is full.
bool GraspController::windowSettled(std::size_t s) const {
  const int count = settle_count_[s];
  if (count == 0) return false;
  const int newest = (settle_next_[s] + kSettleSamples - 1) % kSettleSamples;
  const double since = settle_stamp_(s, newest) - parameters_.settle_time;
  double sum = 0.0, sum2 = 0.0;
  int used = 0;
  bool covered = false;
  for (int k = 0; k < count; ++k) {
    const int i = (newest + kSettleSamples - k) % kSettleSamples;
    if (settle_stamp_(s, i) <= since) {
      covered = true;
      break;
    }
    sum += settle_force_(s, i);
    sum2 += settle_force_(s, i) * settle_force_(s, i);
    ++used;
  }
  // A full ring covers the window too (a sensor faster than sensor_rate); fewer than
  // kMinSettleSamples samples say nothing of the noise.
  covered = covered || count == kSettleSamples;
  if (!covered || used < kMinSettleSamples) return false;
  const double mean = sum / used;
  const double variance = std::max(0.0, sum2 / used - mean * mean);
  const double tolerance = parameters_.goal_tolerance;
  return std::abs(mean - goals_(s)) <= tolerance && variance <= tolerance * tolerance;
}

void GraspController::recordHistory(double now) {
  history_q_.col(history_next_) = q_measured_;
  history_command_.col(history_next_) = last_command_;
  history_t_(history_next_) = now;
  history_next_ = (history_next_ + 1) % kHistory;
  if (history_size_ < kHistory) ++history_size_;
}

// The first contact of the grasp on each joint's chains: where the joint was when the
// contact's first sample was taken (the newest recorded cycle not after its stamp; the oldest
// one if the stamp is older than the history, the current one if it is not finite) and how
// far the sensor moves along its normal per unit of joint motion (kinematics of this cycle).
void GraspController::recordFirstContacts() {
  if (first_contact_pending_ == 0) return;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (!has(first_contact_pending_, s)) continue;
    const int column = historyColumn(detectors_[s].status().onset_stamp);
    const auto rows = kinematics_.jacobian().middleRows<3>(3 * static_cast<Eigen::Index>(s));
    for (int j : kinematics_.chainJoints(s)) {
      if (first_contact_along_(j) != 0.0) continue;  // an earlier contact of the grasp holds
      first_contact_q_(j) = history_q_(j, column);
      first_contact_along_(j) = rows.col(j).dot(normals_.col(s));
    }
  }
  first_contact_pending_ = 0;
}

// The trajectory command of a phase-I joint that had contact in this grasp, cut at
// reapproach_distance past its first contact (the rejoin rate limit then applies). Once the
// joint is back within the cut and a sensor on another chain touches, or every sensor has
// touched in this grasp, the object is held or bounded from the other sides and cannot be
// pushed away: the cut is lifted, so that the finger closes onto it (at rejoin_speed) instead
// of waiting short of it.
double GraspController::reapproachLimit(std::size_t j, double wanted) {
  const double along = first_contact_along_(j);
  const double distance = parameters_.reapproach_distance;
  if (!std::isfinite(distance) || std::abs(along) < 1e-9) return wanted;
  // m pushed past the first contact, for a command.
  auto into = [&](double q) { return (q - first_contact_q_(j)) * along; };
  if (into(last_command_(j)) <= distance + 1e-12) reapproached_[j] = 1;
  const bool held_elsewhere = (contact_mask_ & ~joint_sensor_mask_[j]) != 0;
  const bool all_touched = touched_mask_ == allSensors(detectors_.size());
  if (reapproached_[j] && (held_elsewhere || all_touched)) return wanted;
  if (into(wanted) <= distance) return wanted;
  return first_contact_q_(j) + distance / along;
}

bool GraspController::predicateHolds(std::uint64_t mask) const {
  if (parameters_.closure_predicate == ClosurePredicate::kAllSensors) {
    return mask == allSensors(detectors_.size());
  }
  for (std::uint64_t subset : subset_masks_) {
    if ((mask & subset) == subset) return true;
  }
  return false;
}

// In the cycle in which the contact set changed: the chains that are in contact now enter
// phase III now if the set is force-closure.
void GraspController::evaluateForceClosure() {
  if (!closure_dirty_) return;
  closure_dirty_ = false;
  closure_retry_in_ = 0;
  // Only contacts not yet in phase III can extend the grasp; a set already controlled needs
  // no evaluation.
  if ((contact_mask_ & ~force_control_mask_) == 0) return;
  if (parameters_.closure_predicate != ClosurePredicate::kGeometric) {
    const bool closure = predicateHolds(contact_mask_);
    status_.closure = ForceClosureResult{closure, closure, closure ? 6 : 0, closure ? 1.0 : 0.0};
    if (closure) enterForceControl(contact_mask_);
    return;
  }
  std::size_t count = 0;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (!has(contact_mask_, s)) continue;
    contacts_[count].position = kinematics_.position(s);
    contacts_[count].normal = kinematics_.normal(s);
    ++count;
  }
  status_.closure = closure_.evaluate(contacts_.data(), count);
  if (status_.closure.force_closure) {
    enterForceControl(contact_mask_);
  } else if (!status_.closure.solved) {
    // No answer (iteration limit, a numerical breakdown): the chains stay in phase II, which is
    // safe, and the set is evaluated again in a few cycles, when the contacts have moved.
    status_.events |= kEventClosureUnsolved;
    closure_retry_in_ = kClosureRetryCycles;
  }
}

void GraspController::enterForceControl(std::uint64_t mask) {
  status_.events |= kEventForceClosure;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (has(mask, s) && !has(force_control_mask_, s)) {
      law_.resetIntegral(s);
      clearSettleWindow(s);
    }
  }
  const bool first = force_control_mask_ == 0;
  force_control_mask_ |= mask;
  for (std::size_t s = 0; s < detectors_.size(); ++s)
    frame_sensor_[s] = has(force_control_mask_, s);
  // A new grasp's frame starts with the law (computeCommands); one that gains contacts holds
  // the object where it is now.
  if (first) {
    frame_held_ = false;
  } else if (frame_held_) {
    object_frame_.retarget(centroid());
  }
  settled_time_ = 0.0;
  // A new squeeze reference for a new set of sensors; the estimate carries over (same object).
  squeeze_reference_q_ = q_measured_;
  estimator_.restart();
  for (std::size_t j = 0; j < status_.joints.size(); ++j) {
    const Phase before = status_.joints[j].phase;
    bool enters = false;
    for (int s : joint_sensors_[j]) enters = enters || has(mask, s);
    if (enters && before != Phase::kForceControl) {
      // q_III: the position it held in II, or its current command if it came from I.
      hold_(j) = before == Phase::kContact ? hold_(j) : command_(j);
      entered_[j] = 1;
    }
  }
  refreshJointPhases();
}

// Anti-windup by clamping: sensor s's integral may not grow while a joint of its chain was cut by
// a bound on the last cycle in the very direction in which this error would push it.
bool GraspController::windsUp(std::size_t s) const {
  const auto rows = kinematics_.jacobian().middleRows<3>(3 * static_cast<Eigen::Index>(s));
  const double error = goals_(s) - control_forces_(s);
  for (int j : kinematics_.chainJoints(s)) {
    if (clamp_direction_[j] == 0) continue;
    const double push = rows.col(j).dot(normals_.col(s)) * error;
    if ((push > 0.0 && clamp_direction_[j] > 0) || (push < 0.0 && clamp_direction_[j] < 0)) {
      return true;
    }
  }
  return false;
}

void GraspController::computeCommands(double dt, const Eigen::VectorXd& q_trajectory) {
  const std::size_t n = detectors_.size();
  const std::size_t nj = status_.joints.size();
  for (std::size_t s = 0; s < n; ++s) {
    active_sensor_[s] = has(force_control_mask_, s) && !faulty(status_.sensors[s]);
  }
  estimateStiffness();
  predictForces();
  filterProportionalForces(dt);
  status_.stiffness = stiffness_;
  bool frame_winds_up = false;  // with a held frame the squeeze is shared: one bound stops all
  for (std::size_t s = 0; s < n; ++s) {
    integrate_[s] = active_sensor_[s] && !windsUp(s);  // only phase III integrates
    frame_winds_up = frame_winds_up || (active_sensor_[s] && frame_sensor_[s] && !integrate_[s]);
    status_.sensors[s].phase = has(force_control_mask_, s) ? Phase::kForceControl
                               : has(contact_mask_, s)     ? Phase::kContact
                                                           : Phase::kTrajectory;
  }
  if (holdsFrame() && frame_winds_up) {
    for (std::size_t s = 0; s < n; ++s) integrate_[s] = integrate_[s] && !frame_sensor_[s];
  }
  // A joint is frozen when a faulty sensor sits on one of its chains, or once FINISH ended
  // (settled or not).
  const bool finished = status_.outcome != GraspOutcome::kRunning;
  bool any_force_control = false;
  for (std::size_t j = 0; j < nj; ++j) {
    bool frozen = finished;
    for (int s : joint_sensors_[j]) frozen = frozen || faulty(status_.sensors[s]);
    status_.joints[j].frozen = frozen;
    active_joint_[j] = status_.joints[j].phase == Phase::kForceControl && !frozen;
    any_force_control = any_force_control || active_joint_[j];
  }

  const Eigen::VectorXd* dq = nullptr;
  if (any_force_control) {
    ForceControlTuning tuning = tuning_;
    tuning.stiffness = stiffness_;
    const Eigen::Vector3d* translation = nullptr;
    if (holdsFrame() && (frame_held_ || frameMayStart())) {
      const Eigen::Vector3d here = centroid();
      if (!frame_held_) {  // the squeeze is done or blocked: from now on, no step
        object_frame_.start(here, commandedTranslation());
        frame_held_ = true;
      }
      object_frame_.rebalance(imbalance(), dt);
      status_.frame_error = (here - object_frame_.anchor()).norm();
      translation = &object_frame_.update(here, dt);
    } else {
      // Let go (FINISH chosen at run time): the law's integrals take the translation over.
      if (frame_held_)
        law_.absorbTranslation(frame_sensor_, object_frame_.translation(), tuning.ki);
      frame_held_ = false;
      status_.frame_error = 0.0;
    }
    dq = &law_.compute(tuning, control_forces_, proportional_forces_, goals_, normals_,
                       kinematics_.jacobian(), active_sensor_, active_joint_, integrate_, dt,
                       translation != nullptr ? &frame_sensor_ : nullptr, translation);
  }

  for (std::size_t j = 0; j < nj; ++j) {
    auto& joint = status_.joints[j];
    joint.delta = 0.0;
    if (joint.frozen) {
      command_(j) = last_command_(j);
      // Not yet in contact, the finger stops where it is, as at a contact: a command ahead
      // of a lagging finger would take it on into an object no sensor can now feel. A
      // joint in contact keeps its command (and its grip: the servo's push is the force).
      if (joint.phase == Phase::kTrajectory && !stopped_[j]) command_(j) = stopWhereItIs(j);
      stopped_[j] = joint.phase == Phase::kTrajectory;
      // The trajectory moves on meanwhile: once the fault heals, the joint catches up with
      // it within max_delta_q per cycle instead of jumping to it (a disconnect while closing
      // is centimetres); a rejoin after contact keeps its slower rejoin_speed.
      if (joint.phase == Phase::kTrajectory && !rejoining_[j]) rejoining_[j] = kCatchingUp;
      continue;
    }
    switch (joint.phase) {
      case Phase::kTrajectory:
        command_(j) =
            std::isfinite(q_trajectory(j)) ? reapproachLimit(j, q_trajectory(j)) : last_command_(j);
        // Cut short of the trajectory: it keeps rejoining, so that lifting the cut later
        // cannot step the command.
        if (std::isfinite(q_trajectory(j)) && command_(j) != q_trajectory(j)) rejoining_[j] = 1;
        break;
      case Phase::kContact:
        command_(j) = hold_(j);
        break;
      case Phase::kForceControl:
        joint.delta = (*dq)(j);
        command_(j) = hold_(j) + joint.delta;  // eq. (6)
        break;
    }
  }
}

void GraspController::applyEnvelope(double dt, const Eigen::VectorXd& q_trajectory) {
  const std::size_t n = detectors_.size();
  const std::size_t nj = status_.joints.size();
  const Eigen::MatrixXd& jacobian = kinematics_.jacobian();
  const double damping2 = parameters_.jacobian_damping * parameters_.jacobian_damping;

  // Back off along -n on every overloaded chain: the reference itself moves, so the retreat
  // accumulates until the force is below max_force again.
  overload_along_.setZero();
  for (std::size_t s = 0; s < n; ++s) {
    if (!status_.sensors[s].overload) continue;
    const auto rows = jacobian.middleRows<3>(3 * static_cast<Eigen::Index>(s));
    const double step = parameters_.backoff_speed * dt;
    for (int j : kinematics_.chainJoints(s)) {
      if (status_.joints[j].phase == Phase::kTrajectory || status_.joints[j].frozen) continue;
      // Per-joint share of the motion of the sensor along -n (damped, one column at a time).
      const double along = rows.col(j).dot(normals_.col(s));
      const double shift = -step * along / (along * along + damping2);
      hold_(j) += shift;
      command_(j) += shift;
      overload_along_(j) = along;
      overload_shift_(j) = shift;
    }
  }

  for (std::size_t j = 0; j < nj; ++j) {
    auto& joint = status_.joints[j];
    // Phase II commands a measured (or already commanded) position and needs no bound.
    const bool bounded =
        joint.phase == Phase::kForceControl || (joint.phase == Phase::kTrajectory && rejoining_[j]);
    if (!bounded || joint.frozen) continue;
    const double wanted = command_(j);
    const double previous = last_command_(j);
    const JointLimits& limits = kinematics_.limits(j);
    const double step = joint.phase == Phase::kForceControl || rejoining_[j] == kCatchingUp
                            ? parameters_.max_delta_q
                            : parameters_.rejoin_speed * dt;
    double low = previous - step, high = previous + step;
    if (entered_[j]) {
      // A finger lags its command while its servo pushes on the object (at the entry of force
      // control from phase I, by millimetres): on that cycle, opening as far as where the
      // finger already is moves nothing, it only takes the push off. Afterwards the lag is
      // the grip (the servo's static error), and max_delta_q bounds opening too: one spike
      // must not let go of the object.
      const double q = q_measured_(j);
      const double closing = closingDirection(j);
      if (closing > 0.0) low = std::min(low, q);
      if (closing < 0.0) high = std::max(high, q);
    }
    double value = std::clamp(wanted, low, high);
    // An overloaded chain never closes: however much more the force law asks for (a late or
    // misjudged loop may ask a lot), it backs off until the force is below max_force again.
    if (overload_along_(j) * (value - previous) > 0.0) value = previous + overload_shift_(j);
    value = std::clamp(value, limits.lower, limits.upper);
    // Remember which way the bound cut the command, for the next cycle's anti-windup.
    clamp_direction_[j] = joint.phase != Phase::kForceControl ? 0
                          : value < wanted                    ? 1
                          : value > wanted                    ? -1
                                                              : 0;
    if (value == wanted && joint.phase == Phase::kTrajectory && wanted == q_trajectory(j)) {
      rejoining_[j] = 0;  // caught up with the trajectory: plain phase I again
    }
    command_(j) = value;
  }
  // An overload anywhere: no joint closes, in any phase. The other fingers push through the
  // object (a finger whose cell is stuck, feeling nothing, would squeeze as plain JTC does).
  // A finger still closing stops where it is, as in phase II: a command held ahead of a
  // lagging finger would go on pushing it for as long as the servo takes to get there.
  bool any_overload = false;
  for (const auto& sensor : status_.sensors) any_overload = any_overload || sensor.overload;
  for (std::size_t j = 0; any_overload && j < nj; ++j) {
    const bool approaching = status_.joints[j].phase == Phase::kTrajectory;
    const double stop = approaching && !stopped_[j] ? stopWhereItIs(j) : last_command_(j);
    stopped_[j] = stopped_[j] || approaching;
    if (closingDirection(j) * (command_(j) - stop) <= 0.0) continue;
    holdForAntiWindup(j);
    command_(j) = stop;
    // Held off its trajectory: afterwards it rejoins it at rejoin_speed, as after a lost
    // contact (the overload says the object is there: a finger whose cell feels nothing may
    // be the one pushing it).
    if (status_.joints[j].phase == Phase::kTrajectory) rejoining_[j] = 1;
  }
  // A predicted overload: no joint closes further (the measured one above also stops them).
  const bool predicted = !any_overload && overloadPredicted();
  for (std::size_t j = 0; predicted && j < nj; ++j) {
    if (closingDirection(j) * (command_(j) - last_command_(j)) <= 0.0) continue;
    holdForAntiWindup(j);
    command_(j) = last_command_(j);
    if (status_.joints[j].phase == Phase::kTrajectory && !rejoining_[j]) {
      rejoining_[j] = kCatchingUp;
    }
  }
  for (std::size_t j = 0; j < nj; ++j) {
    status_.joints[j].command = command_(j);
    entered_[j] = 0;
    // A stop lasts while its cause does (a frozen joint's, or an overload's).
    if (!any_overload && !status_.joints[j].frozen) stopped_[j] = 0;
  }
}

// A force-control joint held from closing: its sensors' integrals must not wind up meanwhile
// (the next cycle's anti-windup sees the cut as any other bound's).
void GraspController::holdForAntiWindup(std::size_t j) {
  if (status_.joints[j].phase != Phase::kForceControl) return;
  clamp_direction_[j] = closingDirection(j) > 0.0 ? 1 : -1;  // as applyEnvelope: +1 cut down
}

// overload_stiffness_ratio: the samples are a latency late, and a servo reaches its command
// later still, so a force law that misjudges k (too low: too high a gain) can squeeze far past
// max_force before any sample shows it. Each force-control sensor's force is bounded by its
// sample plus ratio x k times the commanded squeeze since the sample was taken (its chain's
// motion into the object, or the mean of all such sensors' if larger: a finger pushing the
// object squeezes the other too). The commands since the sample, not the positions: the
// finger goes where it is commanded, however late. How far it lagged its command when the
// sample was taken is not counted (in a steady hold that lag is the grip, the servo's static
// error): the bound holds for a servo that had caught up then.
bool GraspController::overloadPredicted() const {
  const double ratio = parameters_.overload_stiffness_ratio;
  if (!(ratio > 0.0) || force_control_mask_ == 0) return false;
  std::array<double, 64> own{};  // m per sensor (masks are 64 bits: at most 64 sensors)
  double total = 0.0;
  int active = 0;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (!active_sensor_[s]) continue;
    const int column = historyColumn(detectors_[s].status().stamp);
    own[s] = motionInto(s, command_, history_command_.col(column));
    total += own[s];
    ++active;
  }
  if (active == 0) return false;
  const double mean = total / active;
  for (std::size_t s = 0; s < detectors_.size(); ++s) {
    if (!active_sensor_[s]) continue;
    const double squeeze = std::max({own[s], mean, 0.0});
    const double bound = detectors_[s].status().force + ratio * stiffness_ * squeeze;
    if (bound > parameters_.sensors[s].max_force) return true;
  }
  return false;
}

// m, how far sensor s moves into the object (along its normal) when its chain's joints go
// from `from` to `to` (kinematics of this cycle).
double GraspController::motionInto(std::size_t s, const Eigen::Ref<const Eigen::VectorXd>& to,
                                   const Eigen::Ref<const Eigen::VectorXd>& from) const {
  const auto rows = kinematics_.jacobian().middleRows<3>(3 * static_cast<Eigen::Index>(s));
  double motion = 0.0;
  for (int j : kinematics_.chainJoints(s)) {
    motion += rows.col(j).dot(normals_.col(s)) * (to(j) - from(j));
  }
  return motion;
}

// The last command, or where the finger is if that is less deep (a servo lagging behind).
double GraspController::stopWhereItIs(std::size_t j) const {
  const double q = q_measured_(j);
  return closingDirection(j) * (last_command_(j) - q) > 0.0 ? q : last_command_(j);
}

// Which way joint j moves its sensors into the object: the sum of J.n over the sensors whose
// chain holds it (the kinematics as last computed; 0 before any).
double GraspController::closingDirection(std::size_t j) const {
  const Eigen::MatrixXd& jacobian = kinematics_.jacobian();
  double along = 0.0;
  for (int s : joint_sensors_[j]) {
    along += jacobian.middleRows<3>(3 * s).col(static_cast<Eigen::Index>(j)).dot(normals_.col(s));
  }
  return along;
}

void GraspController::updateOutcome(double dt) {
  if (force_control_mask_ != 0 || status_.force_control_time > 0.0) {
    status_.force_control_time += dt;
  }
  if (tuning_.mode != ForceControlMode::kFinish || status_.outcome != GraspOutcome::kRunning) {
    return;
  }
  const std::size_t n = detectors_.size();
  const bool window = parameters_.settle_criterion == SettleCriterion::kWindow;
  bool settled = force_control_mask_ == allSensors(n);
  for (std::size_t s = 0; settled && s < n; ++s) {
    const auto& sensor = status_.sensors[s];
    settled = !faulty(sensor) &&
              (window ? windowSettled(s)
                      : std::abs(sensor.goal - sensor.force) <= parameters_.goal_tolerance);
  }
  settled_time_ = settled ? settled_time_ + dt : 0.0;
  // A window already spans settle_time; each_cycle needs settle_time of settled cycles.
  if (settled && (window || settled_time_ >= parameters_.settle_time)) {
    status_.outcome = GraspOutcome::kSucceeded;
    status_.events |= kEventGoalReached;
  } else if (status_.force_control_time > parameters_.settle_timeout) {
    // Never settled: hold what it has (never a larger force) and say which sensor is off.
    status_.outcome = GraspOutcome::kNotSettled;
    status_.events |= kEventSettleTimeout;
    double worst = -1.0;
    for (std::size_t s = 0; s < n; ++s) {
      const double error = std::abs(status_.sensors[s].goal - status_.sensors[s].force);
      if (error > worst) {
        worst = error;
        status_.unsettled_sensor = static_cast<int>(s);
      }
    }
  }
}

}  // namespace tactile_grasp_controller::core
