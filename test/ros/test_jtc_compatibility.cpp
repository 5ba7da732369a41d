// The plugin as a drop-in JointTrajectoryController. With zero-force tactile data flowing (the
// fake load cells' noise, no object) and so no contact, the plugin and plain JTC go through the
// same cases side by side, in one process, on two identical fake grippers with synthetic time:
// the same goals through real action clients, the same topic messages, the same service calls.
// Plain JTC is the reference: results, error codes, every command sample, the state topic and
// query_state must be the same. Written from JTC's documented behaviour, not from its tests.
#include <actionlib/client/simple_action_client.h>
#include <control_msgs/FollowJointTrajectoryAction.h>
#include <control_msgs/JointTrajectoryControllerState.h>
#include <control_msgs/QueryTrajectoryState.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <thread>

#include "allocation_counter.h"
#include "tactile_grasp_controller/ros/fake_gripper_hw.h"
#include "testable_controllers.h"

namespace tgc = tactile_grasp_controller;
using tgc::ros_glue::FakeGripperHW;
using tgc_ros_test::TestableJtc;
using tgc_ros_test::TestableTactile;

namespace {

using Client = actionlib::SimpleActionClient<control_msgs::FollowJointTrajectoryAction>;
using Goal = control_msgs::FollowJointTrajectoryGoal;
using Result = control_msgs::FollowJointTrajectoryResult;
using State = actionlib::SimpleClientGoalState;

const std::vector<std::string> kJoints = {"gripper_left_finger_joint",
                                          "gripper_right_finger_joint"};

tgc::core::PlantConfig emptyGripper() {
  tgc::core::PlantConfig config;
  config.with_object = false;  // nothing to touch: the load cells read noise only
  return config;
}

trajectory_msgs::JointTrajectory trajectory(const std::vector<double>& end, double duration,
                                            const std::vector<std::string>& names = kJoints) {
  trajectory_msgs::JointTrajectory msg;
  msg.joint_names = names;
  trajectory_msgs::JointTrajectoryPoint point;
  point.positions = end;
  point.time_from_start = ros::Duration(duration);
  msg.points = {point};
  return msg;
}

Goal goalTo(const std::vector<double>& end, double duration) {
  Goal goal;
  goal.trajectory = trajectory(end, duration);
  return goal;
}

void toleranceOf(Goal& goal, double path, double end, double goal_time) {
  for (const auto& joint : kJoints) {
    control_msgs::JointTolerance tolerance;
    tolerance.name = joint;
    tolerance.position = path;
    goal.path_tolerance.push_back(tolerance);
    tolerance.position = end;
    goal.goal_tolerance.push_back(tolerance);
  }
  goal.goal_time_tolerance = ros::Duration(goal_time);
}

// Polls the callback queue in wall time until `done` (goal transitions and results travel
// through actionlib's topics and JTC's action-monitor timer).
bool spinUntil(const std::function<bool()>& done, double timeout = 10.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (std::chrono::steady_clock::now() < deadline) {
    ros::spinOnce();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // polling interval only
  }
  return false;
}

bool terminal(const State& state) { return state.isDone(); }

// One side: a fake gripper, its controller and an action client on the controller's server.
template <typename Controller>
struct Side {
  FakeGripperHW hw;
  Controller controller;
  std::string ns;
  std::unique_ptr<Client> client;
  std::map<double, control_msgs::JointTrajectoryControllerState> states;  // by stamp
  ros::Subscriber state_sub;
  hardware_interface::PositionJointInterface* joints =
      hw.get<hardware_interface::PositionJointInterface>();

  explicit Side(std::string name, const tgc::core::PlantConfig& plant = emptyGripper())
      : hw(plant, 0.044, 1000.0), ns(std::move(name)) {}
  bool init(const ros::Time& time) {
    ros::NodeHandle root, nh(ns);
    controller_interface::ControllerBase::ClaimedResources claimed;
    if (!controller.initRequest(&hw, root, nh, claimed) || !controller.startRequest(time)) {
      return false;
    }
    client = std::make_unique<Client>(root, ns + "/follow_joint_trajectory", false);
    state_sub = root.subscribe<control_msgs::JointTrajectoryControllerState>(
        ns + "/state", 1000,
        [this](const control_msgs::JointTrajectoryControllerState::ConstPtr& msg) {
          states[msg->header.stamp.toSec()] = *msg;
        });
    return spinUntil(
        [this] { return client->isServerConnected() && state_sub.getNumPublishers() > 0; });
  }
  double command(std::size_t j) const { return joints->getHandle(kJoints[j]).getCommand(); }

  // What the fake node publishes, stamped at acquisition (the topic tactile source).
  double last_stamp[2] = {-1.0, -1.0};
  void forwardTactileSamples() {
    if (!(hw.tactileStamp(0) > last_stamp[0]) && !(hw.tactileStamp(1) > last_stamp[1])) return;
    auto msg = boost::make_shared<tgc::TactileForces>();
    msg->header.stamp = ros::Time(std::max(hw.tactileStamp(0), hw.tactileStamp(1)));
    msg->names = {"left", "right"};
    msg->forces = {hw.tactileForce(0), hw.tactileForce(1)};
    last_stamp[0] = hw.tactileStamp(0);
    last_stamp[1] = hw.tactileStamp(1);
    if constexpr (std::is_same_v<Controller, TestableTactile>) controller.tactileCallback(msg);
  }
  // One control cycle of this side alone (the tactile goal tests).
  void cycle(ros::Time& time, const ros::Duration& period) {
    hw.read();
    forwardTactileSamples();
    controller.update(time, period);
    hw.write(period.toSec());
    time += period;
  }
  double maxForce() const {
    return std::max(hw.plant().contactForce(0), hw.plant().contactForce(1));
  }
};

class JtcCompatibility : public ::testing::Test {
 protected:
  Side<TestableTactile> tactile{"tactile_controller"};
  Side<TestableJtc> jtc{"plain_jtc"};
  ros::Time time{1000.0};
  const ros::Duration period{0.001};
  int cycles = 0;
  double max_difference = 0.0;

  void SetUp() override {
    ASSERT_TRUE(tactile.init(time));
    ASSERT_TRUE(jtc.init(time));
  }

  // `n` control cycles of both, the commands compared sample for sample.
  void run(int n) {
    for (int i = 0; i < n; ++i) {
      tactile.hw.read();
      jtc.hw.read();
      tactile.forwardTactileSamples();
      tactile.controller.update(time, period);
      jtc.controller.update(time, period);
      for (std::size_t j = 0; j < kJoints.size(); ++j) {
        max_difference = std::max(max_difference, std::abs(tactile.command(j) - jtc.command(j)));
      }
      tactile.hw.write(period.toSec());
      jtc.hw.write(period.toSec());
      time += period;
      ++cycles;
      if (i % 10 == 0) ros::spinOnce();  // goal callbacks, as the controller manager's spinner
    }
  }

  // The same goal to both; waits (in wall time, no cycles) until both answered it.
  void send(const Goal& goal) {
    tactile.client->sendGoal(goal);
    jtc.client->sendGoal(goal);
    ASSERT_TRUE(spinUntil([&] {
      return tactile.client->getState() != State::PENDING &&
             jtc.client->getState() != State::PENDING;
    })) << "the goal was never accepted or rejected";
  }
  void command(const trajectory_msgs::JointTrajectory& msg) {
    auto shared = boost::make_shared<trajectory_msgs::JointTrajectory>(msg);
    tactile.controller.trajectoryCommandCB(shared);
    jtc.controller.trajectoryCommandCB(shared);
  }
  void waitForResults() {
    ASSERT_TRUE(spinUntil([&] {
      return terminal(tactile.client->getState()) && terminal(jtc.client->getState());
    })) << "plugin "
        << tactile.client->getState().toString() << ", JTC " << jtc.client->getState().toString();
  }
  // Both clients ended their goal the same way, with this error code.
  void expectSameResult(const State::StateEnum state, std::int32_t code) {
    EXPECT_EQ(jtc.client->getState(), state)
        << "the reference itself: " << jtc.client->getState().toString();
    EXPECT_EQ(tactile.client->getState(), jtc.client->getState());
    const auto a = tactile.client->getResult();
    const auto b = jtc.client->getResult();
    ASSERT_TRUE(a && b);
    EXPECT_EQ(b->error_code, code);
    EXPECT_EQ(a->error_code, b->error_code);
    EXPECT_EQ(a->error_string, b->error_string);
  }
  void expectSameCommands() {
    EXPECT_EQ(max_difference, 0.0) << "over " << cycles << " cycles";
    EXPECT_GT(cycles, 0);
  }
};

TEST_F(JtcCompatibility, AGoalInsideItsTolerancesSucceeds) {
  Goal goal = goalTo({0.01, 0.015}, 1.0);
  toleranceOf(goal, 0.02, 0.001, 1.0);
  send(goal);
  run(2500);
  waitForResults();
  expectSameResult(State::SUCCEEDED, Result::SUCCESSFUL);
  expectSameCommands();
  EXPECT_LT(jtc.hw.plant().position(0), 0.012);  // it moved
}

TEST_F(JtcCompatibility, GoalToleranceViolatedAfterGoalTime) {
  // Below the lower joint limit: the fingers stop at 0 and miss the goal by 5 mm.
  Goal goal = goalTo({-0.005, -0.005}, 1.0);
  toleranceOf(goal, 0.0, 0.001, 0.3);
  send(goal);
  run(2500);
  waitForResults();
  expectSameResult(State::ABORTED, Result::GOAL_TOLERANCE_VIOLATED);
  expectSameCommands();
}

TEST_F(JtcCompatibility, PathToleranceViolatedByATrajectoryTooFastForTheServo) {
  // 44 mm in 0.3 s needs 0.15 m/s; the servo's limit is 0.05 m/s.
  Goal goal = goalTo({0.0, 0.0}, 0.3);
  toleranceOf(goal, 0.002, 0.0, 0.0);
  send(goal);
  run(1000);
  waitForResults();
  expectSameResult(State::ABORTED, Result::PATH_TOLERANCE_VIOLATED);
  expectSameCommands();
}

TEST_F(JtcCompatibility, GoalTimeLetsALaggingServoArrive) {
  for (const double goal_time : {0.0, 1.0}) {
    Goal goal = goalTo({0.02, 0.02}, 0.3);  // 24 mm in 0.3 s: the servo lags behind
    toleranceOf(goal, 0.0, 0.0005, goal_time);
    send(goal);
    run(2000);
    waitForResults();
    if (goal_time == 0.0) {
      expectSameResult(State::ABORTED, Result::GOAL_TOLERANCE_VIOLATED);
    } else {
      expectSameResult(State::SUCCEEDED, Result::SUCCESSFUL);
    }
    // Back to the start for the next round.
    send(goalTo({0.044, 0.044}, 1.0));
    run(2000);
    waitForResults();
  }
  expectSameCommands();
}

TEST_F(JtcCompatibility, AnEmptyGoalStops) {
  send(goalTo({0.0, 0.0}, 2.0));
  run(700);
  Goal empty;
  empty.trajectory.joint_names = kJoints;
  send(empty);
  run(500);
  waitForResults();
  expectSameResult(State::SUCCEEDED, Result::SUCCESSFUL);
  expectSameCommands();
  EXPECT_GT(jtc.hw.plant().position(0), 0.015);  // it stopped on the way
}

TEST_F(JtcCompatibility, ANewGoalPreemptsTheActiveOne) {
  ros::NodeHandle root;
  Client first_t(root, "tactile_controller/follow_joint_trajectory", false);
  Client first_j(root, "plain_jtc/follow_joint_trajectory", false);
  ASSERT_TRUE(
      spinUntil([&] { return first_t.isServerConnected() && first_j.isServerConnected(); }));
  first_t.sendGoal(goalTo({0.0, 0.0}, 2.0));
  first_j.sendGoal(goalTo({0.0, 0.0}, 2.0));
  ASSERT_TRUE(spinUntil(
      [&] { return first_t.getState() == State::ACTIVE && first_j.getState() == State::ACTIVE; }));
  run(500);
  send(goalTo({0.03, 0.03}, 1.0));
  ASSERT_TRUE(
      spinUntil([&] { return terminal(first_t.getState()) && terminal(first_j.getState()); }));
  EXPECT_EQ(first_j.getState(), State::PREEMPTED);
  EXPECT_EQ(first_t.getState(), first_j.getState());
  run(1500);
  waitForResults();
  expectSameResult(State::SUCCEEDED, Result::SUCCESSFUL);
  expectSameCommands();
}

TEST_F(JtcCompatibility, ATopicCommandPreemptsTheActiveGoal) {
  send(goalTo({0.0, 0.0}, 2.0));
  run(500);
  command(trajectory({0.03, 0.03}, 1.0));
  run(10);
  waitForResults();
  EXPECT_EQ(jtc.client->getState(), State::PREEMPTED);
  EXPECT_EQ(tactile.client->getState(), jtc.client->getState());
  run(1500);
  expectSameCommands();
}

TEST_F(JtcCompatibility, CancelHoldsWhereTheJointsAre) {
  send(goalTo({0.0, 0.0}, 2.0));
  run(800);
  tactile.client->cancelGoal();
  jtc.client->cancelGoal();
  ASSERT_TRUE(spinUntil(
      [&] { return terminal(tactile.client->getState()) && terminal(jtc.client->getState()); }));
  EXPECT_EQ(jtc.client->getState(), State::PREEMPTED);
  EXPECT_EQ(tactile.client->getState(), jtc.client->getState());
  run(1000);
  expectSameCommands();
  EXPECT_GT(jtc.hw.plant().position(0), 0.01);  // stopped on the way
}

TEST_F(JtcCompatibility, PartialJointGoalsMoveOnlyTheirJoints) {
  Goal goal;
  goal.trajectory = trajectory({0.02}, 1.0, {"gripper_left_finger_joint"});
  send(goal);
  run(2000);
  waitForResults();
  expectSameResult(State::SUCCEEDED, Result::SUCCESSFUL);
  expectSameCommands();
  EXPECT_NEAR(jtc.hw.plant().position(1), 0.044, 1e-3);  // the right finger stayed
  EXPECT_LT(jtc.hw.plant().position(0), 0.025);
}

TEST_F(JtcCompatibility, InvalidGoalsAreRejectedWithTheSameCodes) {
  Goal unknown = goalTo({0.0, 0.0}, 1.0);
  unknown.trajectory.joint_names[1] = "thumb";
  Goal nameless;
  for (const Goal& goal : {unknown, nameless}) {
    send(goal);
    waitForResults();
    expectSameResult(State::REJECTED, Result::INVALID_JOINTS);
  }
}

TEST_F(JtcCompatibility, TopicCommandsReplaceEachOther) {
  command(trajectory({0.0, 0.0}, 2.0));
  run(600);
  command(trajectory({0.03, 0.035}, 0.5));  // replaces the rest of the first one
  run(400);
  auto later = trajectory({0.01, 0.01}, 1.0);
  later.header.stamp = time + ros::Duration(0.3);  // starts in the future
  command(later);
  run(2000);
  expectSameCommands();
  EXPECT_LT(jtc.hw.plant().position(0), 0.015);
}

TEST_F(JtcCompatibility, QueryStateAndTheStateTopicAgree) {
  command(trajectory({0.0, 0.0}, 2.0));
  run(700);
  for (const double ahead : {0.0, 0.3, 1.0, 5.0}) {
    control_msgs::QueryTrajectoryState::Request request;
    control_msgs::QueryTrajectoryState::Response a, b;
    request.time = time + ros::Duration(ahead);
    ASSERT_TRUE(tactile.controller.queryStateService(request, a));
    ASSERT_TRUE(jtc.controller.queryStateService(request, b));
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.position, b.position) << ahead;
    EXPECT_EQ(a.velocity, b.velocity) << ahead;
  }
  // The state topic: the same messages on both sides, matched by stamp. One state period
  // (20 ms at 50 Hz) at a time, waiting for both messages: the publishers' threads run in wall
  // time and skip a message while the previous one is still being sent.
  for (int k = 0; k < 50; ++k) {
    const std::size_t a = tactile.states.size(), b = jtc.states.size();
    run(20);
    spinUntil([&] { return tactile.states.size() > a && jtc.states.size() > b; }, 1.0);
  }
  int compared = 0;
  for (const auto& [stamp, b] : jtc.states) {
    const auto it = tactile.states.find(stamp);
    if (it == tactile.states.end()) continue;
    const auto& a = it->second;
    EXPECT_EQ(a.desired.positions, b.desired.positions) << stamp;
    EXPECT_EQ(a.actual.positions, b.actual.positions) << stamp;
    EXPECT_EQ(a.error.positions, b.error.positions) << stamp;
    ++compared;
  }
  EXPECT_GT(compared, 40);
  expectSameCommands();
}

// Beyond JTC: a grasp goal that touches, is taken over by the tactile outcome (its goal
// detached from JTC's tolerance checks), reaches its force and succeeds, without one heap
// allocation in the control thread's update() calls.
TEST(TactileGoal, AGraspGoalEndsByTheTactileOutcomeWithoutAllocating) {
  tgc::core::PlantConfig plant;
  plant.with_object = true;
  plant.object.offset = 0.012;
  Side<TestableTactile> side("tactile_controller", plant);
  ros::Time time(1000.0);
  const ros::Duration period(0.001);
  ASSERT_TRUE(side.init(time));
  Goal goal = goalTo({0.0, 0.0}, 2.0);
  // Tolerances that the held fingers violate: only the tactile outcome may end this goal.
  toleranceOf(goal, 0.002, 0.001, 0.1);
  side.client->sendGoal(goal);
  ASSERT_TRUE(spinUntil([&] { return side.client->getState() == State::ACTIVE; }));
  long allocations = 0;
  for (int i = 0; i < 8000 && !side.client->getState().isDone(); ++i) {
    side.hw.read();
    side.forwardTactileSamples();
    tgc_test::startCountingAllocations();
    side.controller.update(time, period);
    allocations += tgc_test::stopCountingAllocations();
    side.hw.write(period.toSec());
    time += period;
    if (i % 10 == 0) ros::spinOnce();
  }
  ASSERT_TRUE(spinUntil([&] { return side.client->getState().isDone(); }));
  EXPECT_EQ(side.client->getState(), State::SUCCEEDED) << side.client->getResult()->error_string;
  EXPECT_EQ(side.client->getResult()->error_string, "every sensor settled on its goal force");
  EXPECT_EQ(allocations, 0);
  for (int f = 0; f < 2; ++f) EXPECT_NEAR(side.hw.plant().contactForce(f), 1.0, 0.15);
}

// A cancel that arrives while the fingers touch but before the sensors said so: the grasp ends
// with the goal (JTC's hold), and a contact felt a moment later starts no force control.
TEST(TactileGoal, ACancelJustBeforeTheContactIsFeltSqueezesNoMore) {
  tgc::core::PlantConfig plant;
  plant.with_object = true;
  plant.object.offset = 0.0;  // both fingers touch together
  Side<TestableTactile> side("tactile_controller", plant);
  ros::Time time(1000.0);
  const ros::Duration period(0.001);
  ASSERT_TRUE(side.init(time));
  side.client->sendGoal(goalTo({0.0, 0.0}, 0.5));
  ASSERT_TRUE(spinUntil([&] { return side.client->getState() == State::ACTIVE; }));
  auto cycle = [&] { side.cycle(time, period); };
  int i = 0;
  for (; i < 2000 && !(side.maxForce() > 0.3 && side.hw.tactileForce(0) < 0.21 &&
                       side.hw.tactileForce(1) < 0.21);
       ++i)
    cycle();
  ASSERT_LT(i, 2000);
  const double at_cancel = side.maxForce();
  const double cmd_at_cancel[2] = {side.command(0), side.command(1)};
  side.client->cancelGoal();
  ASSERT_TRUE(spinUntil([&] { return side.client->getState().isDone(); }));
  double peak = 0.0;
  for (int k = 0; k < 4000; ++k) {
    cycle();
    peak = std::max(peak, side.maxForce());
    if (k % 10 == 0) ros::spinOnce();
  }
  EXPECT_LE(peak, at_cancel + 0.1) << "the cancelled grasp squeezed on";
}

// A cancel while one finger holds its touch and the other still approaches: the plugin holds
// the touching one at its command (the force it has) and the approaching one where it is, as
// JTC's own hold does with stop_trajectory_duration 0, not at a command its servo has not
// reached yet.
TEST(TactileGoal, ACancelHoldsAnApproachingFingerWhereItIs) {
  tgc::core::PlantConfig plant;
  plant.with_object = true;
  plant.object.offset = 0.012;  // one finger touches long before the other
  Side<TestableTactile> side("tactile_controller", plant);
  ros::Time time(1000.0);
  const ros::Duration period(0.001);
  ASSERT_TRUE(side.init(time));
  side.client->sendGoal(goalTo({0.0, 0.0}, 2.0));
  ASSERT_TRUE(spinUntil([&] { return side.client->getState() == State::ACTIVE; }));
  auto cycle = [&] { side.cycle(time, period); };
  int touched = -1;
  for (int i = 0; i < 4000 && touched < 0; ++i) {
    cycle();
    for (int f = 0; f < 2; ++f) {
      if (side.hw.plant().contactForce(f) > 0.25) touched = f;  // above f_theta: felt soon
    }
  }
  ASSERT_GE(touched, 0);
  const int approaching = 1 - touched;
  for (int i = 0; i < 20; ++i) cycle();
  ASSERT_LT(side.hw.plant().contactForce(approaching), 0.01);
  const double lag = side.hw.plant().position(approaching) - side.command(approaching);
  ASSERT_GT(lag, 1e-5) << "the approaching finger trails its command";
  side.client->cancelGoal();
  ASSERT_TRUE(spinUntil([&] { return side.client->getState().isDone(); }));
  cycle();
  const double at_cancel = side.hw.plant().position(approaching);
  for (int k = 0; k < 1000; ++k) cycle();
  // Held where it was (the servo settles it within a fraction of its lag), not `lag` further.
  EXPECT_GT(side.hw.plant().position(approaching), at_cancel - 0.2 * lag) << "lag " << lag << " m";
}

// A partial-joint grasp goal without the first joint, after a grasp: the grasp timeout counts
// from the end of the whole trajectory JTC installed, not from the first joint's.
TEST(TactileGoal, APartialGraspGoalIsTimedByTheWholeTrajectory) {
  tgc::core::PlantConfig plant;
  plant.with_object = true;
  plant.object.offset = 0.0;
  Side<TestableTactile> side("tactile_controller", plant);
  ros::Time time(1000.0);
  const ros::Duration period(0.001);
  ASSERT_TRUE(side.init(time));
  auto cycle = [&] { side.cycle(time, period); };
  side.client->sendGoal(goalTo({0.0, 0.0}, 1.0));
  ASSERT_TRUE(spinUntil([&] { return side.client->getState() == State::ACTIVE; }));
  for (int k = 0; k < 8000 && !side.client->getState().isDone(); ++k) {
    cycle();
    if (k % 10 == 0) ros::spinOnce();
  }
  ASSERT_TRUE(spinUntil([&] { return side.client->getState().isDone(); }));
  ASSERT_EQ(side.client->getState(), State::SUCCEEDED);
  Goal partial;
  partial.trajectory = trajectory({0.0}, 3.0, {"gripper_right_finger_joint"});
  side.client->sendGoal(partial);
  ASSERT_TRUE(spinUntil([&] { return side.client->getState() == State::ACTIVE; }));
  int k = 0;
  for (; k < 6000 && !side.client->getState().isDone(); ++k) {
    cycle();
    if (k % 10 == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));  // JTC's action monitor
      ros::spinOnce();
    }
  }
  spinUntil([&] { return side.client->getState().isDone(); }, 2.0);
  EXPECT_NE(side.client->getResult()->error_string.substr(0, 22), "no force closure withi")
      << side.client->getResult()->error_string << " after " << k << " ms of a 3 s trajectory";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_jtc_compatibility");
  ros::NodeHandle nh;  // keeps the node alive for the controllers' handles
  return RUN_ALL_TESTS();
}
