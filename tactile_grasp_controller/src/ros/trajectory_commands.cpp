// The seam with JTC: every new trajectory, from a goal or the command topic, passes through
// updateTrajectoryCommand (JTC's goalCB and trajectoryCommandCB both call it).
#include <algorithm>
#include <cmath>

#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"
#include "tactile_grasp_controller/ros/trajectory_validation.h"

namespace tactile_grasp_controller {

// ---- Non-real-time -------------------------------------------------------------------------

bool TactileGraspController::isOpening(const trajectory_msgs::JointTrajectory& trajectory,
                                       const SentCommand& sent) {
  const auto& last = trajectory.points.back().positions;
  const auto nj = static_cast<Eigen::Index>(this->joint_names_.size());
  Eigen::VectorXd q(nj);
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(nj);
  // From where the new trajectory starts: the command being sent.
  for (Eigen::Index j = 0; j < nj; ++j) q(j) = sent.position[static_cast<std::size_t>(j)];
  for (std::size_t k = 0; k < trajectory.joint_names.size() && k < last.size(); ++k) {
    const auto it =
        std::find(this->joint_names_.begin(), this->joint_names_.end(), trajectory.joint_names[k]);
    if (it != this->joint_names_.end())
      delta(it - this->joint_names_.begin()) = last[k] - q(it - this->joint_names_.begin());
  }
  if (!q.allFinite() || !delta.allFinite()) return false;  // unknown: feel, do not trust
  planning_kinematics_->update(q);
  // Opening: no sensor moves towards its contact normal.
  for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) {
    const Eigen::Vector3d motion =
        planning_kinematics_->jacobian().middleRows<3>(3 * static_cast<Eigen::Index>(s)) * delta;
    const double along = motion.dot(planning_kinematics_->normal(s));
    if (!(along <= 1e-9)) return false;
  }
  return true;
}

// JTC's current trajectory with every joint the loop holds replaced by a hold at its command.
auto TactileGraspController::holdAtSentCommand(const Trajectory& current,
                                               const SentCommand& sent) const -> TrajectoryPtr {
  auto hold = std::make_shared<Trajectory>(current);
  for (std::size_t j = 0; j < hold->size() && j < this->joint_names_.size(); ++j) {
    if (!sent.held[j]) continue;
    typename Segment::State state(1);
    state.position[0] = sent.position[j];
    state.velocity[0] = 0.0;
    state.acceleration[0] = 0.0;
    (*hold)[j].assign(1, Segment(0.0, state, 0.0, state));
  }
  return hold;
}

// A copy of the trajectory just installed whose segments carry no goal: swapped in by the loop
// at the first contact, it keeps the motion and ends JTC's tolerance checks of the goal.
void TactileGraspController::prepareDetachedCopy(RealtimeGoalHandlePtr gh) {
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
  sent_out_.read(last_sent_seen_);
  const SentCommand& sent = last_sent_seen_;
  const bool empty = msg->points.empty();
  const bool grasp = !empty && !isOpening(*msg, sent);

  TrajectoryPtr before;
  this->curr_trajectory_box_.get(before);
  bool accepted = false;
  if (sent.overriding && empty) {
    // Stop during a grasp: hold at the command being sent, the goal carried by the hold as
    // JTC's own stop does.
    const double t0 = this->time_data_.readFromRT()->uptime.toSec();
    auto hold = std::make_shared<Trajectory>(this->joint_names_.size());
    for (std::size_t j = 0; j < hold->size(); ++j) {
      typename Segment::State state(1);
      state.position[0] = sent.position[j];
      (*hold)[j].assign(1, Segment(t0, state, t0, state));
      (*hold)[j].front().setGoalHandle(gh);
    }
    this->curr_trajectory_box_.set(hold);
    accepted = true;
  } else {
    if (sent.overriding) this->curr_trajectory_box_.set(holdAtSentCommand(*before, sent));
    accepted = JointTrajectoryControllerBase::updateTrajectoryCommand(msg, gh, error_string);
    if (!accepted && sent.overriding) this->curr_trajectory_box_.set(before);  // unchanged
  }
  if (!accepted) return false;

  // JTC installed it: keep it (and the one before) alive here, and hand the loop what it is.
  previous_ = installed_;
  this->curr_trajectory_box_.get(installed_);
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
  }
  prepareDetachedCopy(grasp ? gh : RealtimeGoalHandlePtr());
  command_is_grasp_.store(grasp, std::memory_order_release);
  detached_generation_ = command_generation_.fetch_add(1, std::memory_order_acq_rel) + 1;
  return true;
}

void TactileGraspController::cancelCB(GoalHandle gh) {
  std::lock_guard<std::mutex> guard(trajectory_mutex_);
  RealtimeGoalHandlePtr active(this->rt_active_goal_);
  const bool ours = active && active->gh_ == gh;
  sent_out_.read(last_sent_seen_);
  JointTrajectoryControllerBase::cancelCB(gh);  // JTC's: ends the goal, holds where it is
  // Once the plugin commands something of its own (a contact, force control), "where it is" is
  // the command being sent: the force it has, never more. Before that, JTC's hold as it is.
  if (ours && last_sent_seen_.overriding) {
    hold_requested_.store(true, std::memory_order_release);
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
