// The seam with JTC: every new trajectory, from a goal or the command topic, passes through
// updateTrajectoryCommand (JTC's goalCB and trajectoryCommandCB both call it).
#include <algorithm>
#include <cmath>

#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"
#include "tactile_grasp_controller/ros/trajectory_validation.h"

namespace tactile_grasp_controller {
namespace {

// The uptime at which the last joint's trajectory ends (0 for an empty one).
template <typename Trajectory>
double endTime(const Trajectory& trajectory) {
  double end = 0.0;
  for (const auto& joint : trajectory) {
    if (!joint.empty()) end = std::max(end, joint.back().endTime());
  }
  return end;
}

}  // namespace

// ---- Non-real-time -------------------------------------------------------------------------

// What JTC will actually run, not what the message says: the installed trajectory (the old
// one up to a future start time, the joints a partial goal leaves out, every point, not just
// the last) sampled from now to its end. A grasp when any sample moves any sensor towards its
// contact normal, from the command being sent (the Jacobian there: exact for the prismatic
// gripper, first order for a hand).
bool TactileGraspController::closesAnySensor(const Trajectory& trajectory, const SentCommand& sent,
                                             double from) {
  const auto nj = static_cast<Eigen::Index>(this->joint_names_.size());
  Eigen::VectorXd q0(nj);
  for (Eigen::Index j = 0; j < nj; ++j) q0(j) = sent.position[static_cast<std::size_t>(j)];
  if (!q0.allFinite()) return true;  // unknown: feel, do not trust
  planning_kinematics_->update(q0);
  const double end = std::max(from, endTime(trajectory));
  const double step = std::max(0.01, (end - from) / 10000.0);
  typename Segment::State state(1);
  Eigen::VectorXd delta(nj);
  for (double t = from;; t = std::min(t + step, end)) {
    for (Eigen::Index j = 0; j < nj; ++j) {
      trajectory_interface::sample(trajectory[static_cast<std::size_t>(j)], t, state);
      delta(j) = state.position[0] - q0(j);
    }
    if (!delta.allFinite()) return true;
    for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) {
      const Eigen::Vector3d motion =
          planning_kinematics_->jacobian().middleRows<3>(3 * static_cast<Eigen::Index>(s)) * delta;
      if (motion.dot(planning_kinematics_->normal(s)) > 1e-9) return true;
    }
    if (t >= end) return false;
  }
}

// JTC's current trajectory with every joint the loop holds replaced by a hold at its command.
auto TactileGraspController::holdAtSentCommand(const Trajectory& current, const SentCommand& sent)
    -> TrajectoryPtr {
  // From now on, so that time_from_start on the state topic reads as JTC's own hold.
  const double now = this->time_data_.readFromRT()->uptime.toSec();
  auto hold = std::make_shared<Trajectory>(current);
  for (std::size_t j = 0; j < hold->size() && j < this->joint_names_.size(); ++j) {
    if (!sent.held[j]) continue;
    typename Segment::State state(1);
    state.position[0] = sent.position[j];
    state.velocity[0] = 0.0;
    state.acceleration[0] = 0.0;
    (*hold)[j].assign(1, Segment(now, state, now, state));
  }
  return hold;
}

// A copy of the trajectory just installed whose segments carry no goal: swapped in by the loop
// at the first contact, it keeps the motion and ends JTC's tolerance checks of the goal.
void TactileGraspController::prepareDetachedCopy(RealtimeGoalHandlePtr gh) {
  retire(detached_);
  detached_.reset();
  if (!gh || !installed_) return;
  detached_ = std::make_shared<Trajectory>(*installed_);
  for (auto& joint : *detached_) {
    for (auto& segment : joint) segment.setGoalHandle(RealtimeGoalHandlePtr());
  }
}

bool TactileGraspController::updateTrajectoryCommand(const JointTrajectoryConstPtr& msg,
                                                     RealtimeGoalHandlePtr gh,
                                                     std::string* error_string) {
  if (!ready_.load(std::memory_order_acquire) || !this->isRunning() || !msg) {
    // JTC's own answers (not running, null message).
    return JointTrajectoryControllerBase::updateTrajectoryCommand(msg, gh, error_string);
  }
  std::string invalid;
  if (!ros_glue::finiteTrajectory(*msg, invalid)) {
    invalid = "Rejected trajectory: " + invalid;
    ROS_ERROR_STREAM_NAMED(this->name_, invalid);
    if (error_string) *error_string = invalid;
    return false;
  }

  std::lock_guard<std::mutex> guard(trajectory_mutex_);
  // A result the loop set on the previous goal goes out now, before JTC replaces the timer
  // that would have sent it (JTC sends its own aborts from its update()).
  if (previous_goal_) previous_goal_->runNonRealtime(ros::TimerEvent());
  sent_out_.read(last_sent_seen_);
  const SentCommand& sent = last_sent_seen_;
  const bool empty = msg->points.empty();

  TrajectoryPtr before;
  this->curr_trajectory_box_.get(before);
  bool accepted = false;
  if (sent.overriding && empty) {
    // Stop during a grasp: hold at the command being sent, the goal carried by the hold as
    // JTC's own stop does.
    SentCommand all = sent;
    all.held.fill(true);
    TrajectoryPtr hold = holdAtSentCommand(*before, all);
    for (auto& joint : *hold) joint.front().setGoalHandle(gh);
    this->curr_trajectory_box_.set(hold);
    accepted = true;
  } else {
    TrajectoryPtr hold;
    if (sent.overriding) {
      hold = holdAtSentCommand(*before, sent);
      this->curr_trajectory_box_.set(hold);
    }
    accepted = JointTrajectoryControllerBase::updateTrajectoryCommand(msg, gh, error_string);
    if (!accepted && sent.overriding) this->curr_trajectory_box_.set(before);  // unchanged
    retire(hold);
  }
  if (!accepted) return false;

  // JTC installed it: keep it (and the ones before) alive here, and hand the loop what it is.
  retire(installed_);
  this->curr_trajectory_box_.get(installed_);
  const double now = this->time_data_.readFromRT()->uptime.toSec();
  const bool grasp = !empty && closesAnySensor(*installed_, sent, now);
  if (gh) {
    // Sized here, so that neither the loop's result nor JTC's first feedback of this goal
    // allocates in the real-time thread (JTC's own would, 7 times).
    gh->preallocated_result_->error_string.reserve(256);
    auto& feedback = *gh->preallocated_feedback_;
    const std::size_t nj = this->joint_names_.size();
    // Exactly the fields JTC fills, so the feedback reads as JTC's.
    for (auto* point : {&feedback.desired, &feedback.actual, &feedback.error}) {
      point->positions.resize(nj);
      point->velocities.resize(nj);
    }
    feedback.desired.accelerations.resize(nj);
    previous_goal_ = gh;
  }
  prepareDetachedCopy(grasp ? gh : RealtimeGoalHandlePtr());
  command_end_.store(endTime(*installed_), std::memory_order_relaxed);
  command_is_grasp_.store(grasp, std::memory_order_release);
  detached_generation_ = command_generation_.fetch_add(1, std::memory_order_acq_rel) + 1;
  return true;
}

void TactileGraspController::retire(const TrajectoryPtr& trajectory) {
  // Dropped a second after its last use, never in the loop (which may still hold it a cycle).
  const ros::WallTime now = ros::WallTime::now();
  retired_.erase(
      std::remove_if(retired_.begin(), retired_.end(),
                     [&](const auto& old) { return now - old.second > ros::WallDuration(1.0); }),
      retired_.end());
  if (trajectory) retired_.emplace_back(trajectory, now);
}

void TactileGraspController::cancelCB(GoalHandle gh) {
  std::lock_guard<std::mutex> guard(trajectory_mutex_);
  RealtimeGoalHandlePtr active(this->rt_active_goal_);
  const bool ours = active && active->gh_ == gh;
  sent_out_.read(last_sent_seen_);
  JointTrajectoryControllerBase::cancelCB(gh);  // JTC's: ends the goal, holds where it is
  if (!ours || !command_is_grasp_.load(std::memory_order_acquire)) return;
  if (last_sent_seen_.overriding) {
    // The plugin commands something of its own (a contact, force control): "where it is" is
    // the command being sent, the force it has, never more.
    hold_requested_.store(true, std::memory_order_release);
  } else {
    // No contact yet: JTC's hold, as it is, and the grasp ends with the goal, so that a
    // contact felt a moment later cannot start force control without a goal.
    command_is_grasp_.store(false, std::memory_order_release);
    command_generation_.fetch_add(1, std::memory_order_acq_rel);
  }
}

// ---- Real-time -----------------------------------------------------------------------------

void TactileGraspController::tryDetachGoalFromTrajectory() {
  // Never waits: if a callback is changing the trajectory now, try again next cycle.
  if (!trajectory_mutex_.try_lock()) return;
  if (detached_generation_ == seen_generation_ && detached_) {
    TrajectoryPtr current;
    this->curr_trajectory_box_.get(current);
    if (current == installed_) this->curr_trajectory_box_.set(detached_);
  }
  goal_detached_ = true;
  trajectory_mutex_.unlock();
}

}  // namespace tactile_grasp_controller
