// TactileGraspController: a JointTrajectoryController that feels. It keeps every JTC interface
// (follow_joint_trajectory action, command topic, state topic, query_state service, constraints)
// and changes the command only through JTC's extension point, delegating every decision to the
// core's GraspController. The plugin moves data between ROS and the core and owns nothing else.
//
// Goals. A closing goal (one that moves some sensor towards its contact normal) is a grasp: the
// plugin takes it from JTC's tolerance bookkeeping and ends it itself:
//   - FINISH: SUCCESSFUL once every sensor has settled on its goal force;
//   - HOLD: active until cancelled or preempted; cancelling keeps the fingers where they are;
//   - a trajectory that ends without any contact: SUCCESSFUL, error_string "no contact";
//   - a grasp without force closure `grasp_timeout` after the trajectory's end: aborted;
//   - stale or NaN tactile data: aborted with the sensor's name, every joint holding.
// An opening goal (release) is plain JTC: the tactile loop stays out of it.
//
// Tactile input (`tactile_source`): `topic` subscribes to TactileForces on `tactile_topic`;
// `hardware` reads the RobotHW's TactileSensorInterface handles, by sensor name, in the loop.
#pragma once

#include <control_msgs/FollowJointTrajectoryAction.h>
#include <dynamic_reconfigure/server.h>
#include <hardware_interface/joint_command_interface.h>
#include <joint_trajectory_controller/joint_trajectory_controller.h>
#include <realtime_tools/realtime_publisher.h>
#include <ros/ros.h>
#include <trajectory_interface/quintic_spline_segment.h>

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tactile_grasp_controller/GraspState.h"
#include "tactile_grasp_controller/SetGains.h"
#include "tactile_grasp_controller/SetMode.h"
#include "tactile_grasp_controller/SetNoiseThreshold.h"
#include "tactile_grasp_controller/SetStiffness.h"
#include "tactile_grasp_controller/SetTargetForce.h"
#include "tactile_grasp_controller/TactileForces.h"
#include "tactile_grasp_controller/TactileGraspConfig.h"
#include "tactile_grasp_controller/core/async_force_closure.h"
#include "tactile_grasp_controller/core/grasp_controller.h"
#include "tactile_grasp_controller/core/latest_value.h"
#include "tactile_grasp_controller/ros/tactile_sensor_interface.h"

namespace tactile_grasp_controller {

using JointTrajectoryControllerBase = joint_trajectory_controller::JointTrajectoryController<
    trajectory_interface::QuinticSplineSegment<double>, hardware_interface::PositionJointInterface>;

class TactileGraspController : public JointTrajectoryControllerBase {
 public:
  static constexpr std::size_t kMaxSensors = core::AsyncForceClosure::kMaxContacts;
  using SampleArray = std::array<core::TactileSample, kMaxSensors>;
  using ForceArray = std::array<double, kMaxSensors>;

  // Non-real-time.
  bool init(hardware_interface::PositionJointInterface* hw, ros::NodeHandle& root_nh,
            ros::NodeHandle& controller_nh) override;
  // Real-time.
  void starting(const ros::Time& time) override;

 protected:
  void goalCB(GoalHandle gh) override;
  void cancelCB(GoalHandle gh) override;
  void preemptActiveGoal() override;
  void trajectoryCommandCB(const JointTrajectoryConstPtr& msg) override;
  void tactileCallback(const TactileForces::ConstPtr& msg);  // protected: the tests call it
  // JTC's, with the RobotHW kept for init(): the tactile sensors may live there.
  bool initRequest(hardware_interface::RobotHW* robot_hw, ros::NodeHandle& root_nh,
                   ros::NodeHandle& controller_nh, ClaimedResources& claimed_resources) override;

 private:
  void updateFuncExtensionPoint(const Trajectory& curr_traj, const TimeData& time_data) override;

  // Non-real-time helpers.
  bool connectTactileInput(ros::NodeHandle& root_nh, ros::NodeHandle& controller_nh);
  bool isOpening(const trajectory_msgs::JointTrajectory& trajectory);
  void beginGrasp(bool tactile);
  bool setTargetForce(SetTargetForce::Request& req, SetTargetForce::Response& res);
  bool setGains(SetGains::Request& req, SetGains::Response& res);
  bool setStiffness(SetStiffness::Request& req, SetStiffness::Response& res);
  bool setNoiseThreshold(SetNoiseThreshold::Request& req, SetNoiseThreshold::Response& res);
  bool setMode(SetMode::Request& req, SetMode::Response& res);
  bool applyTuning(const core::ForceControlTuning& tuning, std::string& message);
  void reconfigure(TactileGraspConfig& config, std::uint32_t level);
  TactileGraspConfig configInForce() const;
  void showInReconfigure();  // the current values, after a service changed them
  bool applyAndShow(const core::ForceControlTuning& tuning, std::string& message);

  // Real-time helpers.
  void finishGoal(RealtimeGoalHandle* goal, bool succeeded, const std::string& text);
  void publishGraspState(const ros::Time& now);

  std::unique_ptr<core::GraspController> core_;
  std::unique_ptr<core::SensorKinematics> planning_kinematics_;  // non-real-time copy
  core::GraspParameters parameters_;

  // Non-real-time to real-time hand-over.
  core::LatestValue<SampleArray> samples_in_;
  core::LatestValue<core::ForceControlTuning> tuning_in_;
  core::LatestValue<ForceArray> goals_in_;
  std::atomic<std::uint32_t> grasp_generation_{0};
  std::atomic<bool> tactile_goal_{false};    // the current goal or command is a grasp
  std::atomic<bool> hold_requested_{false};  // cancel: freeze where we are
  std::atomic<RealtimeGoalHandle*> grasp_goal_{nullptr};
  RealtimeGoalHandlePtr grasp_goal_owner_;  // non-real-time ownership
  std::mutex samples_mutex_;                // tactile callbacks among themselves
  // Service and dynamic_reconfigure callbacks among themselves (recursive: the server takes it
  // around its callback, and the services update the server).
  boost::recursive_mutex services_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<TactileGraspConfig>> reconfigure_server_;
  double reconfigure_target_ = 0.0;
  SampleArray latest_samples_{};  // non-real-time: the last sample per sensor

  // Real-time state, sized in init().
  std::uint32_t seen_generation_ = 0;
  bool grasp_running_ = false;
  bool frozen_ = false;
  bool ever_contact_ = false;
  double trajectory_end_ = 0.0;
  double grasp_timeout_ = 2.0;                      // s after the trajectory's end
  Eigen::VectorXd q_, q_trajectory_, held_, sent_;  // sent_: last command written
  std::vector<core::TactileSample> samples_;
  ForceArray goals_{};
  std::uint32_t events_since_publish_ = 0;
  ros::Time last_publish_;
  ros::Duration publish_period_;
  std::vector<std::string> stale_messages_;  // prebuilt, so that aborting allocates nothing
  std::string no_contact_message_, no_closure_message_, succeeded_message_;

  std::unique_ptr<realtime_tools::RealtimePublisher<GraspState>> grasp_state_publisher_;
  hardware_interface::RobotHW* robot_hw_ = nullptr;   // during initRequest only
  std::vector<TactileSensorHandle> tactile_handles_;  // tactile_source: hardware
  std::string tactile_description_;                   // where the samples come from, for logs
  ros::Subscriber tactile_sub_;                       // tactile_source: topic
  std::vector<ros::ServiceServer> services_;
};

}  // namespace tactile_grasp_controller
