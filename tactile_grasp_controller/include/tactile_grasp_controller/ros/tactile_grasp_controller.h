// TactileGraspController: a JointTrajectoryController that feels. It keeps every JTC interface
// (follow_joint_trajectory action, command topic, state topic, query_state service, constraints)
// and JTC keeps its goals: goal handles, feedback, results and preemption are JTC's own. The
// plugin changes the command only through JTC's extension point and delegates every decision to
// the core's GraspController.
//
// One seam with JTC, updateTrajectoryCommand (goals and the command topic both pass there):
//   - every trajectory is validated in full first (every number of every point finite);
//   - while the plugin commands something other than JTC's trajectory, JTC's current trajectory
//     is replaced by a hold at the command being sent before JTC builds the new one, so a new
//     trajectory (grasp or release) starts where the fingers are told to be, never from JTC's
//     stale trajectory;
//   - a grasp (re)starts only when JTC accepted the trajectory.
//
// A trajectory is a grasp when what JTC will run (the installed trajectory, sampled from now to
// its end) moves some sensor towards its contact normal; otherwise a release. A grasp goal's
// result:
//   - before the first contact JTC's path tolerances apply; without any contact JTC's goal
//     tolerances and goal_time decide, exactly as for plain JTC;
//   - from the first contact the tactile outcome decides (JTC's tolerance checks no longer see
//     the goal): FINISH succeeds once every sensor settled on its goal force, and aborts
//     `settle_timeout` after entering phase III if it did not, naming the sensor and its error;
//     HOLD stays active until cancelled or preempted; a grasp without force closure
//     `grasp_timeout` after the trajectory's end aborts; stale or non-finite tactile data abort
//     with the sensor's name and what is wrong, every joint holding its command.
// Cancelling a grasp goal after a contact holds every joint at its command (the force it had,
// never more); before a contact it is JTC's cancel and ends the grasp. An empty trajectory
// stops as in JTC; during a grasp it holds at the command being sent. A release is plain JTC.
//
// Tactile input (`tactile_source`): `topic` subscribes to TactileForces on `tactile_topic`;
// `hardware` reads the RobotHW's TactileSensorInterface handles, by sensor name, in the loop.
//
// The implementation is split by concern: tactile_grasp_controller.cpp (set-up and the control
// cycle), trajectory_commands.cpp (the seam with JTC), tactile_input.cpp,
// runtime_configuration.cpp (services, dynamic_reconfigure), grasp_state_publishing.cpp.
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
#include "tactile_grasp_controller/core/grasp_controller.h"
#include "tactile_grasp_controller/core/latest_value.h"
#include "tactile_grasp_controller/ros/tactile_sensor_interface.h"

namespace tactile_grasp_controller {

using JointTrajectoryControllerBase = joint_trajectory_controller::JointTrajectoryController<
    trajectory_interface::QuinticSplineSegment<double>, hardware_interface::PositionJointInterface>;

class TactileGraspController : public JointTrajectoryControllerBase {
 public:
  static constexpr std::size_t kMaxSensors = core::GraspController::kMaxSensors;
  static constexpr std::size_t kMaxJoints = 32;
  using SampleArray = std::array<core::TactileSample, kMaxSensors>;
  using ForceArray = std::array<double, kMaxSensors>;

  // What the loop sends, for the non-real-time side to start new trajectories from.
  struct SentCommand {
    bool overriding = false;  // some joint's command is the plugin's, not JTC's trajectory
    std::array<double, kMaxJoints> position{};
    std::array<bool, kMaxJoints> held{};  // the joint's command is not JTC's trajectory
  };

  // Non-real-time.
  bool init(hardware_interface::PositionJointInterface* hw, ros::NodeHandle& root_nh,
            ros::NodeHandle& controller_nh) override;
  // Real-time.
  void starting(const ros::Time& time) override;

 protected:
  // The seam with JTC (trajectory_commands.cpp), non-real-time.
  bool updateTrajectoryCommand(const JointTrajectoryConstPtr& msg, RealtimeGoalHandlePtr gh,
                               std::string* error_string = nullptr) override;
  void cancelCB(GoalHandle gh) override;
  void tactileCallback(const TactileForces::ConstPtr& msg);  // protected: the tests call it
  // JTC's, with the RobotHW kept for init(): the tactile sensors may live there.
  bool initRequest(hardware_interface::RobotHW* robot_hw, ros::NodeHandle& root_nh,
                   ros::NodeHandle& controller_nh, ClaimedResources& claimed_resources) override;

 private:
  void updateFuncExtensionPoint(const Trajectory& curr_traj, const TimeData& time_data) override;

  // Non-real-time helpers.
  bool connectTactileInput(ros::NodeHandle& root_nh, ros::NodeHandle& controller_nh);
  void advertiseServices(ros::NodeHandle& controller_nh);
  bool closesAnySensor(const Trajectory& trajectory, const SentCommand& sent, double from);
  void retire(const TrajectoryPtr& trajectory);
  TrajectoryPtr holdAtSentCommand(const Trajectory& current, const SentCommand& sent);
  void prepareDetachedCopy(RealtimeGoalHandlePtr gh);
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
  void readSamples();
  void beginCommand(double now);
  void judgeGoal(const TimeData& time_data);
  void freeze();  // every joint holds the command sent last, from now on
  void endGoal(bool succeeded, std::int32_t error_code, const char* text);
  void tryDetachGoalFromTrajectory();
  void writeCommand();
  void publishGraspState(const ros::Time& now);

  std::unique_ptr<core::GraspController> core_;
  std::unique_ptr<core::SensorKinematics> planning_kinematics_;  // non-real-time copy
  core::GraspParameters parameters_;
  std::atomic<bool> ready_{false};  // init() finished: goals may be classified

  // Non-real-time to real-time hand-over.
  core::LatestValue<SampleArray> samples_in_;
  core::LatestValue<core::ForceControlTuning> tuning_in_;
  core::LatestValue<ForceArray> goals_in_;
  std::atomic<std::uint32_t> command_generation_{0};  // bumped for every accepted trajectory
  std::atomic<bool> command_is_grasp_{false};         // ... with whether it is a grasp
  std::atomic<double> command_end_{0.0};              // ... and its end (uptime, s)
  std::atomic<bool> hold_requested_{false};           // cancel: hold at the sent command
  // Real-time to non-real-time: the command being sent (one writer, the loop).
  core::LatestValue<SentCommand> sent_out_;
  SentCommand last_sent_seen_;  // non-real-time, under trajectory_mutex_

  // The trajectories the seam installed, kept alive here so that the loop never frees one.
  // The loop try-locks the mutex to swap in `detached_`; the callbacks hold it while they
  // change JTC's trajectory.
  std::mutex trajectory_mutex_;
  TrajectoryPtr installed_;  // what updateTrajectoryCommand installed last
  TrajectoryPtr detached_;   // the same without its goal handle: JTC stops judging the goal
  std::vector<std::pair<TrajectoryPtr, ros::WallTime>> retired_;  // replaced ones, kept 1 s
  std::uint32_t detached_generation_ = 0;
  RealtimeGoalHandlePtr previous_goal_;  // whose result the loop may have set

  std::mutex samples_mutex_;  // tactile callbacks among themselves
  // Service and dynamic_reconfigure callbacks among themselves (recursive: the server takes it
  // around its callback, and the services update the server).
  boost::recursive_mutex services_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<TactileGraspConfig>> reconfigure_server_;
  double reconfigure_target_ = 0.0;
  SampleArray latest_samples_{};  // non-real-time: the last sample per sensor

  // Real-time state, sized in init().
  std::uint32_t seen_generation_ = 0;
  bool grasp_running_ = false;
  bool frozen_ = false;          // every joint holds held_
  bool fault_reported_ = false;  // the goal was aborted for this fault already
  bool ever_contact_ = false;
  bool goal_detached_ = false;
  double trajectory_end_ = 0.0;
  double grasp_timeout_ = 2.0;                      // s after the trajectory's end
  Eigen::VectorXd q_, q_trajectory_, held_, sent_;  // sent_: last command written
  std::vector<core::TactileSample> samples_;
  ForceArray goals_{};
  SentCommand sent_command_{};
  std::uint32_t events_since_publish_ = 0;
  ros::Time last_publish_;
  ros::Duration publish_period_;
  std::array<char, 256> message_{};  // result texts, formatted without allocating

  std::unique_ptr<realtime_tools::RealtimePublisher<GraspState>> grasp_state_publisher_;
  hardware_interface::RobotHW* robot_hw_ = nullptr;   // during initRequest only
  std::vector<TactileSensorHandle> tactile_handles_;  // tactile_source: hardware
  std::string tactile_description_;                   // where the samples come from, for logs
  ros::Subscriber tactile_sub_;                       // tactile_source: topic
  std::vector<ros::ServiceServer> services_;
};

}  // namespace tactile_grasp_controller
