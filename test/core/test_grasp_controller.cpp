#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "tactile_grasp_controller/core/grasp_controller.h"
#include "tactile_grasp_controller/core/gripper_plant.h"
#include "test_support.h"

namespace core = tactile_grasp_controller::core;
using core::Phase;

namespace {

// Drives the gripper controller with scripted forces; the measured position is the command
// (an ideal servo), unless a test pins it.
struct Driver {
  core::GraspController controller;
  double t = 0.0;
  int cycle = 0;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.04), traj = q;
  std::vector<core::TactileSample> samples;
  std::uint32_t seen_events = 0;

  explicit Driver(const core::GraspParameters& p, const std::string& urdf = tgc_test::gripperUrdf())
      : controller(p, urdf), samples(p.sensors.size()) {
    q = traj = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(p.joints.size()), 0.04);
    controller.start(0.0, q);
  }
  // One 1 ms cycle; every 10th cycle brings new samples with these forces.
  const Eigen::VectorXd& step(const std::vector<double>& forces) {
    t += 0.001;
    if (cycle++ % 10 == 0) {
      for (std::size_t s = 0; s < samples.size(); ++s) samples[s] = {forces[s], t};
    }
    const Eigen::VectorXd& cmd = controller.update(t, 0.001, q, traj, samples);
    seen_events |= controller.status().events;
    q = cmd;
    return cmd;
  }
  void run(int cycles, const std::vector<double>& forces) {
    for (int i = 0; i < cycles; ++i) step(forces);
  }
  Phase joint(std::size_t j) const { return controller.status().joints[j].phase; }
};

}  // namespace

TEST(GraspController, WithoutContactTheCommandIsTheTrajectory) {
  Driver d(tgc_test::gripperParameters());
  for (int i = 0; i < 500; ++i) {
    d.traj.setConstant(0.04 - 0.00002 * i);
    const Eigen::VectorXd cmd = d.step({0.0, 0.0});
    ASSERT_EQ(cmd, d.traj) << i;  // identical, sample for sample
  }
  EXPECT_EQ(d.joint(0), Phase::kTrajectory);
}

TEST(GraspController, OneFingerTouchesFirstAndStopsWhileTheOtherCloses) {
  auto p = tgc_test::gripperParameters();
  core::GraspController controller(p, tgc_test::gripperUrdf());
  tgc_test::SpringGripperConfig plant;
  plant.object_center = 0.008;  // closer to the left finger
  const auto trace = tgc_test::runGripperLoop(controller, plant, 8.0);

  std::size_t left_contact = 0, right_contact = 0;
  for (std::size_t i = 0; i < trace.time.size(); ++i) {
    if (!left_contact && trace.phase_left[i] != Phase::kTrajectory) left_contact = i;
    if (!right_contact && trace.phase_right[i] != Phase::kTrajectory) right_contact = i;
  }
  ASSERT_GT(left_contact, 0u);
  ASSERT_GT(right_contact, left_contact + 200);  // the right finger arrives much later
  // While the right finger closes, the left one stays where it touched.
  const double left_at_contact = trace.q_left[left_contact];
  for (std::size_t i = left_contact; i < right_contact; ++i) {
    EXPECT_EQ(trace.phase_left[i], Phase::kContact);
    EXPECT_NEAR(trace.q_left[i], left_at_contact, 5e-4);
    EXPECT_LT(trace.force_left[i], 0.6);  // it only keeps touching
  }
  EXPECT_LT(trace.q_right[right_contact - 1], trace.q_right[left_contact] - 0.01);
  EXPECT_EQ(trace.phase_left.back(), Phase::kForceControl);
  EXPECT_EQ(trace.outcome, core::GraspOutcome::kSucceeded);
  EXPECT_NEAR(trace.force_left.back(), 1.0, p.goal_tolerance + 0.02);
}

TEST(GraspController, FinishSucceedsOnlyAfterTheSettleTime) {
  auto p = tgc_test::gripperParameters();
  p.settle_time = 0.2;
  Driver d(p);
  d.run(20, {0.5, 0.5});
  ASSERT_EQ(d.joint(0), Phase::kForceControl);
  d.run(150, {1.0, 1.0});
  EXPECT_EQ(d.controller.status().outcome, core::GraspOutcome::kRunning);
  d.run(100, {1.0, 1.0});
  EXPECT_EQ(d.controller.status().outcome, core::GraspOutcome::kSucceeded);
  EXPECT_TRUE(d.seen_events & core::kEventGoalReached);
  // Finished: the command is frozen where it was.
  const Eigen::VectorXd held = d.controller.command();
  d.run(100, {0.5, 0.5});
  EXPECT_EQ(d.controller.command(), held);
}

TEST(GraspController, HoldNeverFinishesAndFollowsANewGoal) {
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kHold;
  Driver d(p);
  d.run(20, {0.5, 0.5});
  d.run(2000, {1.0, 1.0});
  EXPECT_EQ(d.controller.status().outcome, core::GraspOutcome::kRunning);
  const Eigen::VectorXd before = d.controller.command();
  d.controller.setGoalForce(0, 2.0);
  d.controller.setGoalForce(1, 2.0);
  d.run(200, {1.0, 1.0});
  // A higher goal with the same measured force squeezes further: both fingers close.
  EXPECT_LT(d.controller.command()(0), before(0));
  EXPECT_LT(d.controller.command()(1), before(1));
  EXPECT_DOUBLE_EQ(d.controller.status().sensors[0].goal, 2.0);
}

TEST(GraspController, GoalsAreClampedToTheMaximumForce) {
  Driver d(tgc_test::gripperParameters());
  d.controller.setGoalForce(0, 50.0);
  d.controller.setGoalForce(1, std::numeric_limits<double>::quiet_NaN());
  d.step({0.0, 0.0});
  EXPECT_DOUBLE_EQ(d.controller.status().sensors[0].goal, 8.0);
  EXPECT_DOUBLE_EQ(d.controller.status().sensors[1].goal, 0.0);
}

TEST(GraspController, ContactLostInPhaseTwoResumesTheTrajectoryGradually) {
  auto p = tgc_test::gripperParameters();
  p.reapproach_distance = std::numeric_limits<double>::infinity();  // the paper's: unbounded
  Driver d(p);
  d.traj.setConstant(0.01);  // the trajectory wants to be closed
  d.q.setConstant(0.03);
  d.run(20, {0.5, 0.0});
  ASSERT_EQ(d.joint(0), Phase::kContact);
  const double held = d.controller.command()(0);
  d.run(50, {0.5, 0.0});
  EXPECT_DOUBLE_EQ(d.controller.command()(0), held);
  d.run(10 * (p.release_samples + 1), {0.0, 0.0});  // released after release_samples samples
  ASSERT_EQ(d.joint(0), Phase::kTrajectory);
  EXPECT_TRUE(d.seen_events & core::kEventContactLost);
  // Back towards the trajectory at rejoin_speed.
  double previous = d.controller.command()(0);
  for (int i = 0; i < 100; ++i) {
    const double now = d.step({0.0, 0.0})(0);
    EXPECT_LE(previous - now, p.rejoin_speed * 0.001 + 1e-12);
    previous = now;
  }
  d.run(static_cast<int>(0.03 / p.rejoin_speed * 1000), {0.0, 0.0});
  EXPECT_DOUBLE_EQ(d.controller.command()(0), 0.01);
}

// A light touch that is lost (the object slid away while the late samples arrived) lets the
// finger close again only reapproach_distance past where it was when the touch's first sample
// was taken, not where it was when the sample arrived; it retreats there at rejoin_speed.
TEST(GraspController, LostTouchReapproachesOnlyToWhereTheTouchBeganPlusTheBound) {
  auto p = tgc_test::gripperParameters();
  ASSERT_EQ(p.contact_detection, core::ContactDetection::kCusum);
  p.reapproach_distance = 0.0005;
  core::GraspController controller(p, tgc_test::gripperUrdf());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.03), traj = q;
  controller.start(0.0, q);
  const double latency = 0.05, speed = 0.01;  // s, m/s closing
  std::vector<core::TactileSample> samples(2, core::TactileSample{0.0, -1.0});
  double touch_q = NAN;  // where the left finger was when the first touching sample was taken
  std::vector<std::pair<double, double>> taken;  // (stamp, force) in flight
  double t = 0.0;
  auto cycle = [&](double force_left) {
    t += 0.001;
    traj.setConstant(std::max(0.0, 0.03 - speed * t));
    if (std::lround(t * 1000) % 10 == 0) taken.emplace_back(t, force_left);
    while (!taken.empty() && taken.front().first <= t - latency) {
      samples[0] = {taken.front().second, taken.front().first};
      samples[1] = {0.0, taken.front().first};
      taken.erase(taken.begin());
    }
    q = controller.update(t, 0.001, q, traj, samples);  // an ideal servo
  };
  // Touch at t = 0.2 s (q = 28 mm): 0.5 N while the finger pushes, felt 50 ms later.
  while (t < 0.2 - 1e-9) cycle(0.0);
  touch_q = q(0);
  while (controller.status().sensors[0].phase == core::Phase::kTrajectory) cycle(0.5);
  const double detected_q = q(0);
  EXPECT_LT(detected_q, touch_q - 0.0004);  // it went on closing while the samples travelled
  // The object slides away: nothing is felt any more. Released, the finger goes back to
  // 0.5 mm past the touch, at rejoin_speed, and stays there while the trajectory closes.
  for (int i = 0; i < 2000; ++i) {
    const double before = q(0);
    cycle(0.0);
    EXPECT_LE(std::abs(q(0) - before), p.rejoin_speed * 0.001 + 1e-12);
  }
  EXPECT_EQ(controller.status().joints[0].phase, core::Phase::kTrajectory);
  EXPECT_NEAR(q(0), touch_q - 0.0005, 1e-4);
  EXPECT_LT(traj(0), q(0) - 0.01);  // the trajectory went on closing
  // The other finger, never in contact, followed its trajectory.
  EXPECT_DOUBLE_EQ(q(1), traj(1));
  // The other finger touches: the object is held from the other side, the cut is lifted, and
  // the finger closes onto it at rejoin_speed, without a step towards the trajectory.
  const double waiting = q(0);
  for (int i = 0; i < 200; ++i) {
    const double before = q(0);
    t += 0.001;
    traj.setConstant(std::max(0.0, 0.03 - speed * t));
    samples[0] = {0.0, t - latency};
    samples[1] = {0.5, t - latency};
    q = controller.update(t, 0.001, q, traj, samples);
    EXPECT_LE(std::abs(q(0) - before), p.rejoin_speed * 0.001 + 1e-12) << i;
  }
  EXPECT_EQ(controller.status().sensors[1].phase, core::Phase::kContact);
  EXPECT_LT(q(0), waiting - 0.0009);  // 200 ms at rejoin_speed 5 mm/s: 1 mm closer
}

TEST(GraspController, ContactLostInPhaseThreeDropsToHoldingWithoutSqueezing) {
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kHold;
  Driver d(p);
  d.traj.setConstant(0.0);
  d.run(20, {0.5, 0.5});
  d.run(500, {0.8, 0.8});
  ASSERT_EQ(d.joint(1), Phase::kForceControl);
  d.run(10 * (p.release_samples + 1), {0.8, 0.0});  // the right finger loses the object
  EXPECT_TRUE(d.seen_events & core::kEventClosureBroken);
  EXPECT_EQ(d.joint(0), Phase::kContact);
  EXPECT_EQ(d.joint(1), Phase::kTrajectory);
  const double left = d.controller.command()(0);
  d.run(200, {0.8, 0.0});
  EXPECT_DOUBLE_EQ(d.controller.command()(0), left);  // holding, not pushing
  EXPECT_LT(d.controller.command()(1), d.controller.status().joints[1].command + 1e-12);
  // The right finger closes again, touches, and force control resumes.
  d.run(20, {0.8, 0.5});
  EXPECT_EQ(d.joint(0), Phase::kForceControl);
  EXPECT_EQ(d.joint(1), Phase::kForceControl);
}

TEST(GraspController, OverloadBacksOff) {
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kHold;
  Driver d(p);
  d.run(20, {0.5, 0.5});
  const Eigen::VectorXd before = d.controller.command();
  d.run(100, {9.0, 1.0});  // above max_force 8 N on the left
  EXPECT_TRUE(d.controller.status().sensors[0].overload);
  EXPECT_TRUE(d.seen_events & core::kEventOverload);
  // Retreat along -n: the left finger opens by at least backoff_speed * time.
  EXPECT_GT(d.controller.command()(0) - before(0), 0.5 * p.backoff_speed * 0.1);
}

TEST(GraspController, AnOverloadedChainNeverClosesWhateverTheIntegralAsks) {
  // A large integral (a loop that waited long below its goal) asks for more while the force
  // is already above max_force: the back-off has the say, the chain only opens.
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kHold;
  p.tuning.kp = 0.05;
  p.tuning.ki = 50.0;
  Driver d(p);
  d.run(20, {0.5, 0.5});
  ASSERT_EQ(d.joint(0), Phase::kForceControl);
  d.run(300, {0.3, 0.3});                          // far below the goal: the integral grows
  d.run(30, {p.sensors[0].max_force + 1.0, 0.3});  // the overload arrives
  ASSERT_TRUE(d.controller.status().sensors[0].overload);
  double previous = d.controller.command()(0);
  for (int i = 0; i < 100; ++i) {
    d.step({p.sensors[0].max_force + 1.0, 0.3});
    EXPECT_GE(d.controller.command()(0), previous) << "cycle " << i;  // q_left grows: opening
    previous = d.controller.command()(0);
  }
}

TEST(GraspController, AnOverloadAnywhereStopsEveryJointFromClosing) {
  // Found by the campaign: the right cell stuck at 0 N, its finger followed its trajectory
  // through the object into the left one, whose force went 1.3 N past max_force.
  auto p = tgc_test::gripperParameters();
  Driver d(p);
  auto closing = [&](int cycles, const std::vector<double>& forces) {
    for (int i = 0; i < cycles; ++i) {
      d.traj.setConstant(std::max(0.0, 0.04 - 0.01 * d.t));  // closing at 10 mm/s
      d.step(forces);
    }
  };
  closing(30, {0.5, 0.0});  // the left finger touches, the right one feels nothing
  ASSERT_EQ(d.joint(0), Phase::kContact);
  ASSERT_EQ(d.joint(1), Phase::kTrajectory);
  closing(30, {p.sensors[0].max_force + 1.0, 0.0});
  ASSERT_TRUE(d.controller.status().sensors[0].overload);
  double previous = d.controller.command()(1);
  for (int i = 0; i < 100; ++i) {
    closing(1, {p.sensors[0].max_force + 1.0, 0.0});
    EXPECT_GE(d.controller.command()(1), previous) << "cycle " << i;  // no closer
    previous = d.controller.command()(1);
  }
  closing(100, {0.5, 0.0});  // the overload over: the right finger closes on again
  EXPECT_LT(d.controller.command()(1), previous);
}

// The fingers of these tests trail their closing commands by up to `lag` m (a servo pushing
// against the object, or a finite bandwidth while closing), and follow an opening one.
namespace {
struct LaggingDriver {
  core::GraspController controller;
  double t = 0.0;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.04), traj = q, cmd = q, seen = q;
  std::vector<core::TactileSample> samples{{0.0, 0.0}, {0.0, 0.0}};
  LaggingDriver(const core::GraspParameters& p) : controller(p, tgc_test::gripperUrdf()) {
    controller.start(0.0, q);
  }
  // One 1 ms cycle, closing at 30 mm/s; samples every 10 ms, `latency` s old.
  void step(const std::vector<double>& forces, const Eigen::Vector2d& lag, double latency = 0.0,
            bool left_samples = true) {
    t += 0.001;
    traj.setConstant(std::max(0.0, 0.04 - 0.03 * t));
    if (std::lround(t * 1000) % 10 == 0) {
      if (left_samples) samples[0] = {forces[0], t - latency};
      samples[1] = {forces[1], t - latency};
    }
    seen = q;  // what the controller is told
    cmd = controller.update(t, 0.001, q, traj, samples);
    q = static_error ? Eigen::VectorXd(cmd + lag) : cmd.cwiseMax(q.cwiseMin(cmd + lag));
  }
  bool static_error = false;  // squeezing: the finger sits `lag` behind its command
};
}  // namespace

TEST(GraspController, AnOverloadStopsAClosingFingerWhereItIsNotWhereItWasCommanded) {
  // Found by the campaign: the right cell stuck at 0 N, its finger 2-3 mm behind its command;
  // the overload on the left held the command, and the servo went on pushing the finger (and
  // the object into the left one) for those millimetres: 3.9 N against a bound of 2.7 N.
  auto p = tgc_test::gripperParameters();
  LaggingDriver d(p);
  const Eigen::Vector2d lag(0.0, 0.002);
  for (int i = 0; i < 300; ++i) d.step({i < 250 ? 0.0 : 0.5, 0.0}, lag);
  ASSERT_EQ(d.controller.status().joints[1].phase, Phase::kTrajectory);
  for (int i = 0; i < 50; ++i) d.step({p.sensors[0].max_force + 1.0, 0.0}, lag);
  ASSERT_TRUE(d.controller.status().sensors[0].overload);
  EXPECT_GE(d.cmd(1), d.seen(1) - 1e-12);  // not deeper than the finger is
}

TEST(GraspController, AFrozenApproachingFingerStopsWhereItIs) {
  // Found by the campaign: stamps going back froze the right chain while it closed, 2.6 mm
  // behind its command; holding the command took the finger on into the object unseen.
  auto p = tgc_test::gripperParameters();
  LaggingDriver d(p);
  const Eigen::Vector2d lag(0.002, 0.002);
  for (int i = 0; i < 200; ++i) d.step({0.0, 0.0}, lag);
  for (int i = 0; i < 300; ++i) d.step({0.0, 0.0}, lag, 0.0, /*left_samples=*/false);
  ASSERT_TRUE(d.controller.status().sensors[0].stale);
  ASSERT_TRUE(d.controller.status().joints[0].frozen);
  EXPECT_GE(d.cmd(0), d.seen(0) - 1e-12);  // not deeper than the finger is
  EXPECT_LT(d.cmd(1), d.cmd(0) - 0.005);   // the other finger closes on
}

TEST(GraspController, ForceControlOpensAtOnceToWhereALaggingFingerIs) {
  // Found by the campaign: both contacts felt in one cycle, the right finger 4 mm behind its
  // phase-I command; force control started at that command and opened it by max_delta_q per
  // cycle, so the servo pushed on for 80 ms past max_force.
  auto p = tgc_test::gripperParameters();
  LaggingDriver d(p);
  const Eigen::Vector2d lag(0.004, 0.004);
  for (int i = 0; i < 300; ++i) d.step({0.0, 0.0}, lag);
  double finger = 0.0;
  for (int i = 0; i < 20 && d.controller.status().joints[1].phase != Phase::kForceControl; ++i) {
    d.step({0.5, 0.5}, lag);
    finger = d.seen(1);  // where the finger is when the contact is felt
  }
  ASSERT_EQ(d.controller.status().joints[1].phase, Phase::kForceControl);
  // At the finger (the law's delta aside, kp (goal - f) / k = 0.95 mm), not 4 mm inside it.
  EXPECT_GT(d.cmd(1), finger - 0.0015);
}

TEST(GraspController, OneSpikeNeverLetsGoOfTheObject) {
  // Found by review: opening at once to a lagging finger, allowed in every force-control
  // cycle, let one +5 N sample open the grip by the servo's whole lag (1.9 mm on MuJoCo: the
  // lifted bottle slipped 14 mm). The lag is the grip once force control runs.
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kHold;
  LaggingDriver d(p);
  const Eigen::Vector2d lag(0.002, 0.002);
  for (int i = 0; i < 300; ++i) d.step({0.0, 0.0}, lag);
  d.static_error = true;
  for (int i = 0; i < 300; ++i) d.step({1.0, 1.0}, lag);  // holding at the goal
  ASSERT_EQ(d.controller.status().joints[0].phase, Phase::kForceControl);
  ASSERT_GT(d.q(0) - d.cmd(0), 0.001);  // the finger behind its command: the grip
  double largest_opening = 0.0;
  for (int i = 0; i < 100; ++i) {
    const double before = d.cmd(0);
    d.step({i < 10 ? 6.0 : 1.0, 1.0}, lag);  // one sample 5 N too high
    largest_opening = std::max(largest_opening, d.cmd(0) - before);
  }
  EXPECT_LE(largest_opening, p.max_delta_q + 1e-12);
}

TEST(GraspController, APredictedOverloadStopsClosingBeforeAnySampleShowsIt) {
  // The samples are 80 ms late and a goal near max_force asks for a squeeze: the commands
  // since the newest sample, were the object overload_stiffness_ratio x stiffer than k, may
  // never be able to pass max_force (the samples here go on saying 0.5 N).
  auto largest_unseen_squeeze = [](double ratio) {
    auto p = tgc_test::gripperParameters();
    p.tuning.mode = core::ForceControlMode::kHold;
    p.overload_stiffness_ratio = ratio;
    p.delay_compensation = false;  // the law alone asks to close, the samples never change
    LaggingDriver d(p);
    const Eigen::Vector2d lag = Eigen::Vector2d::Zero();
    std::vector<std::pair<double, double>> sent;  // (t, left command)
    for (int i = 0; i < 300; ++i) d.step({0.0, 0.0}, lag);
    for (int i = 0; i < 100; ++i) {
      d.step({0.5, 0.5}, lag, 0.08);
      sent.emplace_back(d.t, d.cmd(0));
    }
    EXPECT_EQ(d.controller.status().joints[0].phase, Phase::kForceControl);
    d.controller.setGoalForce(0, 7.5);
    d.controller.setGoalForce(1, 7.5);
    double largest = 0.0;
    const double asked = d.t;
    for (int i = 0; i < 300; ++i) {
      d.step({0.5, 0.5}, lag, 0.08);
      sent.emplace_back(d.t, d.cmd(0));
      if (d.samples[0].stamp <= asked) continue;  // samples taken since the goal was asked
      double at_stamp = sent.front().second;      // the command sent when the sample was taken
      for (const auto& [t, c] : sent) {
        if (t <= d.samples[0].stamp + 1e-9) at_stamp = c;
      }
      largest = std::max(largest, at_stamp - d.cmd(0));  // closing is q falling
    }
    return largest;
  };
  const auto p = tgc_test::gripperParameters();
  const double allowed = (p.sensors[0].max_force - 0.5) / (5.0 * p.tuning.stiffness);
  EXPECT_LE(largest_unseen_squeeze(5.0), allowed + 2 * p.max_delta_q);
  EXPECT_GT(largest_unseen_squeeze(0.0), 1.5 * allowed);  // what it prevents
}

TEST(GraspController, AFrozenPhaseOneJointRejoinsItsTrajectoryAtRejoinSpeed) {
  // Found by the campaign: a dropout while closing froze the chain, and when it ended the
  // finger jumped to where the trajectory had gone (34 mm in one cycle).
  auto p = tgc_test::gripperParameters();
  core::GraspController controller(p, tgc_test::gripperUrdf());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.04), traj = q;
  std::vector<core::TactileSample> samples{{0.0, 0.0}, {0.0, 0.0}};
  controller.start(0.0, q);
  double t = 0.0, left_stamp = 0.0;
  double largest_step = 0.0;
  Eigen::VectorXd previous = q;
  for (int i = 1; i <= 1500; ++i) {
    t = i * 0.001;
    traj.setConstant(std::max(0.01, 0.04 - 0.03 * t));  // closing at 30 mm/s to 10 mm
    const bool dropout = t > 0.1 && t < 0.6;            // no left sample for 0.5 s
    if (i % 10 == 0) {
      if (!dropout) left_stamp = t;
      samples = {{0.0, left_stamp}, {0.0, t}};
    }
    const Eigen::VectorXd& cmd = controller.update(t, 0.001, q, traj, samples);
    if (t > 0.25 && t < 0.6) EXPECT_TRUE(controller.status().joints[0].frozen);
    largest_step = std::max(largest_step, previous(0) - cmd(0));
    previous = cmd;
    q = cmd;
  }
  EXPECT_LE(largest_step, p.max_delta_q + 1e-12);
  EXPECT_DOUBLE_EQ(previous(0), 0.01);  // caught up with the trajectory
}

TEST(GraspController, ADropoutDuringAJointStateFaultIsReported) {
  Driver d(tgc_test::gripperParameters());
  d.run(10, {0.0, 0.0});
  d.q(1) = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 200; ++i) {  // the samples stop too
    d.t += 0.001;
    d.controller.update(d.t, 0.001, d.q, d.traj, d.samples);
  }
  EXPECT_TRUE(d.controller.status().joint_state_invalid);
  EXPECT_TRUE(d.controller.status().sensors[0].stale);
  EXPECT_TRUE(d.controller.status().sensors[1].stale);
}

TEST(GraspController, APreemptingGoalContinuesFromTheCommandLastSent) {
  auto p = tgc_test::gripperParameters();
  core::GraspController controller(p, tgc_test::gripperUrdf());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.03);
  controller.start(0.0, q);
  // The finger lags its command (it was opening): measured 0.1 mm closer than commanded.
  const Eigen::VectorXd sent = Eigen::VectorXd::Constant(2, 0.0301);
  controller.start(0.01, q, sent);
  EXPECT_EQ(controller.command(), sent);
  // Where the command is not a number, from the measurement; where neither is, from the last
  // command; always within the joint limits.
  Eigen::VectorXd nan = sent;
  nan(0) = std::numeric_limits<double>::quiet_NaN();
  controller.start(0.02, q, nan);
  EXPECT_DOUBLE_EQ(controller.command()(0), 0.03);
  EXPECT_DOUBLE_EQ(controller.command()(1), 0.0301);
  Eigen::VectorXd none = Eigen::VectorXd::Constant(2, std::numeric_limits<double>::quiet_NaN());
  controller.start(0.03, none, none);
  EXPECT_DOUBLE_EQ(controller.command()(0), 0.03);
  controller.start(0.04, q, Eigen::VectorXd::Constant(2, 1.0e6));
  EXPECT_DOUBLE_EQ(controller.command()(0), 0.045);  // the URDF's upper limit
}

TEST(GraspController, StaleSensorFreezesItsChain) {
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kHold;
  Driver d(p);
  d.run(20, {0.5, 0.5});
  d.run(200, {0.6, 0.6});
  // The left sensor stops publishing; the right one goes on.
  double frozen_at = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 400; ++i) {
    d.t += 0.001;
    if (i % 10 == 0) d.samples[1] = {0.6, d.t};
    d.controller.update(d.t, 0.001, d.q, d.traj, d.samples);
    if (std::isnan(frozen_at) && d.controller.status().sensors[0].stale) {
      frozen_at = d.controller.command()(0);
      EXPECT_NEAR(i, 100, 11);  // after sensor_timeout
    }
  }
  const auto& status = d.controller.status();
  EXPECT_TRUE(status.sensors[0].stale);
  EXPECT_FALSE(status.sensors[1].stale);
  EXPECT_TRUE(status.joints[0].frozen);
  EXPECT_FALSE(status.joints[1].frozen);
  EXPECT_DOUBLE_EQ(d.controller.command()(0), frozen_at);
}

TEST(GraspController, NanForceIsInvalidNotStaleAndNeverAContact) {
  Driver d(tgc_test::gripperParameters());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  d.traj.setConstant(0.02);
  d.run(30, {nan, 0.0});
  EXPECT_TRUE(d.controller.status().sensors[0].invalid);
  EXPECT_FALSE(d.controller.status().sensors[0].stale);  // it arrives, it is just not a number
  EXPECT_NE(d.seen_events & core::kEventSensorInvalid, 0u);
  EXPECT_FALSE(d.controller.status().sensors[0].contact);
  EXPECT_TRUE(d.controller.status().joints[0].frozen);
  EXPECT_DOUBLE_EQ(d.controller.command()(0), 0.04);  // it did not follow the trajectory
  EXPECT_DOUBLE_EQ(d.controller.command()(1), 0.02);
}

TEST(GraspController, NonFiniteJointStateFreezesEverything) {
  Driver d(tgc_test::gripperParameters());
  d.run(10, {0.0, 0.0});
  const Eigen::VectorXd held = d.controller.command();
  d.q(1) = std::numeric_limits<double>::quiet_NaN();
  d.traj.setConstant(0.0);
  d.t += 0.001;
  const Eigen::VectorXd cmd = d.controller.update(d.t, 0.001, d.q, d.traj, d.samples);
  EXPECT_TRUE(d.controller.status().joint_state_invalid);
  EXPECT_EQ(cmd, held);
}

TEST(GraspController, AClockOrPeriodThatIsNotUsableHoldsEveryJoint) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (auto [now, dt] : {std::pair{nan, 0.001},
                         {inf, 0.001},
                         {0.02, nan},
                         {0.02, inf},
                         {0.02, -0.001},
                         {0.02, 0.0}}) {
    Driver d(tgc_test::gripperParameters());
    d.run(10, {0.0, 0.0});
    const Eigen::VectorXd held = d.controller.command();
    d.traj.setConstant(0.0);
    const Eigen::VectorXd cmd = d.controller.update(now, dt, d.q, d.traj, d.samples);
    EXPECT_TRUE(d.controller.status().time_invalid) << now << " " << dt;
    EXPECT_EQ(cmd, held) << now << " " << dt;
    d.t += 0.001;  // a usable cycle follows the trajectory again
    d.controller.update(d.t, 0.001, d.q, d.traj, d.samples);
    EXPECT_FALSE(d.controller.status().time_invalid);
    EXPECT_NE(d.controller.command(), held);
  }
}

TEST(GraspController, InForceHasTheTuningAndGoalsSetSince) {
  core::GraspController controller(tgc_test::gripperParameters(), tgc_test::gripperUrdf());
  auto tuning = controller.tuning();
  tuning.noise_threshold = 0.4;
  controller.setTuning(tuning);
  controller.setGoalForce(1, 3.0);
  const auto in_force = controller.inForce();
  EXPECT_DOUBLE_EQ(in_force.tuning.noise_threshold, 0.4);
  EXPECT_DOUBLE_EQ(in_force.sensors[1].goal_force, 3.0);
  EXPECT_DOUBLE_EQ(in_force.sensors[0].goal_force, controller.parameters().sensors[0].goal_force);
  tuning.noise_threshold = 3.5;  // above the new goal of the right sensor only
  const auto errors = core::validateTuningChange(in_force, tuning);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.back().field, "sensors[right].goal_force");
}

TEST(GraspController, ChainsEnterPhaseThreeInTheCycleTheContactsBecomeForceClosure) {
  core::GraspController controller(tgc_test::gripperParameters(), tgc_test::gripperUrdf());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.02);
  std::vector<core::TactileSample> samples{{0.5, 0.001}, {0.0, 0.001}};
  controller.start(0.0, q);
  controller.update(0.001, 0.001, q, q, samples);
  // One contact is not force-closure: its chain waits in II, the other follows the trajectory.
  EXPECT_TRUE(controller.status().events & core::kEventContact);
  EXPECT_FALSE(controller.status().closure.force_closure);
  EXPECT_EQ(controller.status().joints[0].phase, Phase::kContact);
  EXPECT_EQ(controller.status().joints[1].phase, Phase::kTrajectory);
  samples = {{0.5, 0.002}, {0.5, 0.002}};
  controller.update(0.002, 0.001, q, q, samples);
  // The second contact closes the grasp: evaluated and entered in this same cycle.
  const auto& status = controller.status();
  EXPECT_TRUE(status.events & core::kEventContact);
  EXPECT_TRUE(status.events & core::kEventForceClosure);
  EXPECT_TRUE(status.closure.force_closure);
  EXPECT_TRUE(status.closure.solved);
  EXPECT_GT(status.closure.margin, 0.0);
  EXPECT_EQ(status.joints[0].phase, Phase::kForceControl);
  EXPECT_EQ(status.joints[1].phase, Phase::kForceControl);
}

TEST(GraspController, GeometricPredicateTakesAtMostEightSensors) {
  auto p = tgc_test::handParameters();
  while (p.sensors.size() <= core::ForceClosureSolver::kMaxContacts) {
    p.sensors.push_back(p.sensors.back());
    p.sensors.back().name += "_copy" + std::to_string(p.sensors.size());
  }
  p.closure_predicate = core::ClosurePredicate::kGeometric;
  try {
    core::GraspController controller(p, tgc_test::handUrdf());
    FAIL() << "nine sensors with the geometric predicate were accepted";
  } catch (const core::InvalidParameters& e) {
    EXPECT_NE(std::string(e.what()).find("at most 8"), std::string::npos) << e.what();
  }
  p.closure_predicate = core::ClosurePredicate::kAllSensors;
  EXPECT_NO_THROW(core::GraspController(p, tgc_test::handUrdf()));
}

TEST(GraspController, SubsetPredicateNeedsAWholeSubset) {
  auto p = tgc_test::handParameters();
  p.closure_predicate = core::ClosurePredicate::kSubsets;
  p.closure_subsets = {{"a", "b"}};
  Driver d(p, tgc_test::handUrdf());
  d.run(20, {0.0, 0.0, 0.5});
  EXPECT_EQ(d.joint(7), Phase::kContact);
  d.run(20, {0.5, 0.0, 0.5});
  EXPECT_EQ(d.joint(1), Phase::kContact);
  d.run(20, {0.5, 0.5, 0.5});
  EXPECT_EQ(d.joint(1), Phase::kForceControl);
  EXPECT_EQ(d.joint(7), Phase::kForceControl);  // the whole contact set enters phase III
}

TEST(GraspController, ThreeFingerHandStopsPerChainAndClosesOnThreeContacts) {
  auto p = tgc_test::handParameters();
  Driver d(p, tgc_test::handUrdf());
  // Straight fingers: the fingertips lie on a circle with their normals towards its centre.
  d.q.setZero();
  d.traj.setZero();
  d.controller.start(0.0, d.q);
  d.run(20, {0.5, 0.0, 0.0});
  // Finger a and the shared palm joint stop; b and c keep following the trajectory.
  for (int j : {0, 1, 2, 3}) EXPECT_EQ(d.joint(j), Phase::kContact) << j;
  for (int j : {4, 5, 6, 7, 8}) EXPECT_EQ(d.joint(j), Phase::kTrajectory) << j;
  d.run(20, {0.5, 0.5, 0.0});
  for (int j : {4, 5, 6}) EXPECT_EQ(d.joint(j), Phase::kContact) << j;
  EXPECT_EQ(d.joint(7), Phase::kTrajectory);
  // Two fingertips 120 degrees apart are not force closure; the third one completes it.
  EXPECT_FALSE(d.controller.status().closure.force_closure);
  d.run(20, {0.5, 0.5, 0.5});
  EXPECT_TRUE(d.controller.status().closure.force_closure);
  for (int j = 0; j < 9; ++j) EXPECT_EQ(d.joint(j), Phase::kForceControl) << j;
}

TEST(GraspController, AllSensorsPredicateWaitsForEverySensor) {
  auto p = tgc_test::handParameters();
  p.closure_predicate = core::ClosurePredicate::kAllSensors;
  Driver d(p, tgc_test::handUrdf());
  d.run(20, {0.5, 0.5, 0.0});
  EXPECT_EQ(d.joint(1), Phase::kContact);
  EXPECT_FALSE(d.controller.status().closure.force_closure);
  d.run(20, {0.5, 0.5, 0.5});
  EXPECT_TRUE(d.controller.status().closure.force_closure);
  EXPECT_EQ(d.joint(1), Phase::kForceControl);
}

TEST(GraspController, WrongNumberOfSamplesHoldsEveryJoint) {
  Driver d(tgc_test::gripperParameters());
  d.run(10, {0.0, 0.0});
  const Eigen::VectorXd held = d.controller.command();
  d.traj.setConstant(0.0);
  std::vector<core::TactileSample> one{{0.0, d.t}};
  const Eigen::VectorXd cmd = d.controller.update(d.t + 0.001, 0.001, d.q, d.traj, one);
  EXPECT_EQ(cmd, held);
  EXPECT_TRUE(d.controller.status().joints[0].frozen);
}

TEST(GraspController, InvalidParametersAndUrdfAreRejectedAtConstruction) {
  auto p = tgc_test::gripperParameters();
  p.tuning.ki = -1.0;
  EXPECT_THROW(core::GraspController(p, tgc_test::gripperUrdf()), core::InvalidParameters);
  p = tgc_test::gripperParameters();
  p.sensors[0].frame = "no_such_link";
  EXPECT_THROW(core::GraspController(p, tgc_test::gripperUrdf()), core::KinematicsError);
}

TEST(GraspController, JointLimitStopsTheIntegralFromWindingUp) {
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kHold;
  Driver d(p);
  d.q.setConstant(0.001);  // nearly closed: the lower limit is 1 mm away
  d.traj.setConstant(0.0);
  d.controller.start(0.0, d.q);
  d.run(20, {0.5, 0.5});
  ASSERT_EQ(d.joint(0), Phase::kForceControl);
  d.run(5000, {0.5, 0.5});  // the goal (1 N) cannot be reached: the command sits on the limit
  EXPECT_DOUBLE_EQ(d.controller.command()(0), 0.0);
  // Too much force now: without anti-windup the five seconds of integral would keep the finger
  // on the limit for seconds; with it the finger opens at once.
  d.run(50, {1.5, 1.5});
  EXPECT_GT(d.controller.command()(0), 0.0);
  EXPECT_GT(d.controller.command()(1), 0.0);
}

TEST(GraspController, AFutureStampNeverFreezesASensorAtZero) {
  // One sample stamped +inf or 100 s ahead, then normal ones: the bad one is rejected and
  // counted, the later ones are taken, contact is still felt and the finger stops.
  for (const double bad : {std::numeric_limits<double>::infinity(), 100.0}) {
    Driver d(tgc_test::gripperParameters());
    d.traj.setConstant(0.02);
    d.run(5, {0.0, 0.0});
    d.samples[0] = {0.0, d.t + bad};
    d.step({0.0, 0.0});
    d.run(30, {0.5, 0.0});
    const auto& sensor = d.controller.status().sensors[0];
    EXPECT_EQ(sensor.rejected, 1u) << bad;
    EXPECT_FALSE(sensor.stale);
    EXPECT_TRUE(sensor.contact) << bad;
    EXPECT_DOUBLE_EQ(sensor.force, 0.5);
    EXPECT_EQ(d.joint(0), Phase::kContact);
  }
}

TEST(GraspController, FinishThatNeverSettlesEndsNotSettledAndHolds) {
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kFinish;
  p.settle_timeout = 1.0;
  Driver d(p);
  d.traj.setConstant(0.0);
  // Both fingers feel a force that never reaches the goal (the sensor reads a constant 0.3 N).
  double t_closure = -1.0;
  for (int i = 0; i < 3000 && d.controller.status().outcome == core::GraspOutcome::kRunning; ++i) {
    d.step({0.3, 0.3});
    if (t_closure < 0.0 && d.joint(0) == Phase::kForceControl) t_closure = d.t;
  }
  const auto& status = d.controller.status();
  ASSERT_GT(t_closure, 0.0);
  ASSERT_EQ(status.outcome, core::GraspOutcome::kNotSettled);
  EXPECT_NEAR(d.t - t_closure, 1.0, 0.01);
  EXPECT_GE(status.unsettled_sensor, 0);
  EXPECT_NE(d.seen_events & core::kEventSettleTimeout, 0u);
  const Eigen::VectorXd held = d.controller.command();
  d.run(100, {0.3, 0.3});
  EXPECT_TRUE(d.controller.status().joints[0].frozen);
  EXPECT_EQ(d.controller.command(), held);  // it holds, never pushes further
}

TEST(GraspController, ObserveKeepsFreshnessBetweenGrasps) {
  Driver d(tgc_test::gripperParameters());
  std::vector<core::TactileSample> samples = {{0.0, 0.0}, {0.0, 0.0}};
  // A sensor that died long before the grasp is stale from the grasp's first cycle.
  for (int i = 1; i <= 500; ++i) {
    samples[1] = {0.0, 0.001 * i};
    d.controller.observe(0.001 * i, samples);
  }
  d.controller.start(0.5, d.q);
  d.controller.update(0.501, 0.001, d.q, d.traj, samples);
  EXPECT_TRUE(d.controller.status().sensors[0].stale);
  EXPECT_FALSE(d.controller.status().sensors[1].stale);
}

namespace {

core::GraspParameters lateSensorParameters(bool beyond_paper, double goal) {
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kFinish;
  if (!beyond_paper) {  // the paper's configuration (simulation/grasp.py PAPER_CONFIGURATION)
    p.delay_compensation = false;
    p.settle_criterion = core::SettleCriterion::kEachCycle;
    p.max_sensor_latency = 0.1;
    p.stiffness_estimation = false;
    p.proportional_cutoff = std::numeric_limits<double>::infinity();
    p.tuning.ki = 3.2;
  }
  for (auto& sensor : p.sensors) sensor.goal_force = goal;
  return p;
}

// The core's 1-D gripper plant with the fitted servo and sensor (80 ms unless changed) and
// `object`, and a controller closing on it along the simulation's trajectory (cosine from 44 mm
// to 0 in 2 s), one 1 kHz cycle per step().
core::PlantConfig fittedPlant(const core::ObjectConfig& object, std::uint32_t seed) {
  core::PlantConfig config;
  config.object = object;
  config.servo.continuous_effort = 12.5;
  config.load_cell.latency = 0.08;
  config.seed = seed;
  return config;
}

struct LinePlantLoop {
  LinePlantLoop(const core::GraspParameters& p, const core::PlantConfig& config)
      : plant(config, 0.044, 0.044), controller(p, tgc_test::gripperUrdf()) {
    q << plant.position(0), plant.position(1);
    controller.start(0.0, q);
  }
  // One cycle at time t (then t advances).
  void step() {
    q << plant.position(0), plant.position(1);
    traj.setConstant(0.022 * (1.0 + std::cos(M_PI * std::min(t / 2.0, 1.0))));
    const std::vector<core::TactileSample> samples{plant.sample(0), plant.sample(1)};
    const Eigen::VectorXd& cmd = controller.update(t, 0.001, q, traj, samples);
    plant.step(0.001, cmd(0), cmd(1));
    t += 0.001;
  }
  core::GripperPlant plant;
  core::GraspController controller;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2), traj = Eigen::VectorXd::Zero(2);
  double t = 0.0;
};

// The paper's glass bottle on the core's 1-D plant (yields only past 20 mm of squeeze).
core::ObjectConfig glassBottle() {
  core::ObjectConfig bottle;
  bottle.mass = 0.265;
  bottle.diameter = 0.058;
  bottle.stiffness = 2500.0;
  bottle.damping = 5.0;
  bottle.elastic_limit = 0.02;
  bottle.hardening = 0.9;
  return bottle;
}

// The shipped configuration with the learnt k and the proportional low-pass (options).
core::GraspParameters learnt(core::GraspParameters p) {
  p.stiffness_estimation = true;
  p.proportional_cutoff = 2.0;
  return p;
}

// s from force closure to FINISH's success on the core's 1-D gripper plant (an object standing
// on the table, free to slide between the fingers), the world of the simulation; -1: never.
double finishAfterClosure(const core::GraspParameters& p, const core::ObjectConfig& object,
                          double latency, double noise, std::uint32_t seed) {
  auto config = fittedPlant(object, seed);
  config.load_cell.latency = latency;
  config.load_cell.noise_std = {noise, noise};
  LinePlantLoop loop(p, config);
  double closure = -1.0;
  for (int i = 0; i < 8000; ++i) {
    const double t = loop.t;
    loop.step();
    const auto events = loop.controller.status().events;
    if ((events & core::kEventForceClosure) && closure < 0) closure = t;
    if (events & core::kEventGoalReached) return closure < 0 ? -1.0 : t - closure;
  }
  return -1.0;
}

}  // namespace

// Late, noisy sensors (80 and 150 ms, 1.5x the calibrated noise): with delay_compensation and
// the window settle criterion FINISH succeeds within 4 s of force closure on every seed, for
// the tape roll and the bottle; the paper's configuration (no prediction, every cycle within
// tolerance, Ki 3.2) on none: at 150 ms its samples are rejected as too old, and the noise alone
// breaks any run of settled cycles. (Within 3 s before the predicted overload: at 150 ms it
// paces the squeeze to what a 5x stiffer object would allow, and one roll of ten took 3.6 s
// instead of 2.5 s; the other nine 1.6-2.0 s either way.)
TEST(GraspController, FinishSucceedsWithLateNoisySensorsWhenTheForceIsPredicted) {
  core::ObjectConfig roll;  // the plant's default object is the paper's tape roll
  for (const auto& object : {roll, glassBottle()}) {
    for (double latency : {0.08, 0.15}) {
      int predicted = 0, paper = 0;
      for (std::uint32_t seed = 1; seed <= 10; ++seed) {
        for (bool beyond : {true, false}) {
          auto p = lateSensorParameters(beyond, 2.0);
          p.tuning.stiffness = object.stiffness;
          const double after = finishAfterClosure(p, object, latency, 1.5 * 0.045, seed);
          (beyond ? predicted : paper) += (after >= 0.0 && after <= 4.0) ? 1 : 0;
        }
      }
      EXPECT_EQ(predicted, 10) << object.stiffness << " N/m, " << latency << " s";
      EXPECT_EQ(paper, 0) << object.stiffness << " N/m, " << latency << " s";
    }
  }
}

// The prediction assumes a grasped object moves with the fingers (the squeeze, not one
// finger's motion, indents it). An object that cannot move at all (the spring plant's, fixed
// in the world) makes the fingers' difference ring for a while, but FINISH still succeeds on
// every seed, later (within 8.3 s of the start with the learnt k, 2.4-5.8 s on 9 seeds of 10).
TEST(GraspController, FinishStillSucceedsOnAnObjectFixedInTheWorld) {
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    tgc_test::SpringGripperConfig plant;
    plant.sensor_latency = 0.15;
    plant.noise_std = 1.5 * 0.045;
    plant.seed = seed;
    core::GraspController controller(lateSensorParameters(true, 2.0), tgc_test::gripperUrdf());
    const auto trace = tgc_test::runGripperLoop(controller, plant, 12.0);
    EXPECT_EQ(trace.outcome, core::GraspOutcome::kSucceeded) << seed;
  }
}

namespace {

struct HoldResult {
  double jitter = 0.0;   // N, sd of the true mean force over the last 3 s
  double plastic = 0.0;  // m, permanent deformation of the diameter
};

// HOLD for 8 s on the core's 1-D plant with the fitted sensor (100 Hz, 80 ms, 0.045 N) and
// servo, the object centred, the controller's k = `ratio` times the object's.
HoldResult holdWithMisjudgedStiffness(core::GraspParameters p, const core::ObjectConfig& object,
                                      double goal, double ratio, std::uint32_t seed) {
  p.tuning.mode = core::ForceControlMode::kHold;
  p.tuning.stiffness = ratio * object.stiffness;
  for (auto& sensor : p.sensors) sensor.goal_force = goal;
  LinePlantLoop loop(p, fittedPlant(object, seed));
  double sum = 0.0, sum2 = 0.0;
  int count = 0;
  for (int i = 0; i < 8000; ++i) {
    const double t = loop.t;
    loop.step();
    if (t >= 5.0) {
      const double f = 0.5 * (loop.plant.contactForce(0) + loop.plant.contactForce(1));
      sum += f;
      sum2 += f * f;
      ++count;
    }
  }
  const double mean = sum / count;
  return {std::sqrt(std::max(0.0, sum2 / count - mean * mean)), loop.plant.plasticDeformation()};
}

}  // namespace

// stiffness_estimation and proportional_cutoff 2 Hz: for a k misjudged from x0.2 to x5 the
// force in HOLD jitters at most 1.5 times as much as with the right k (which is the noise's
// doing alone) and the roll keeps no more permanent deformation, at a goal below its elastic
// limit. The paper's fixed-k loop at x0.2 rings (and flattens the roll): the test can fail.
TEST(GraspController, LearntStiffnessKeepsTheLoopStableForAMisjudgedK) {
  core::ObjectConfig roll;  // the plant's default object: the tape roll, yield at 2 N
  const std::vector<std::pair<core::ObjectConfig, double>> cases{{roll, 1.5}, {glassBottle(), 2.0}};
  for (const auto& [object, goal] : cases) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      const auto shipped = learnt(tgc_test::gripperParameters());
      const HoldResult right = holdWithMisjudgedStiffness(shipped, object, goal, 1.0, seed);
      for (double ratio : {0.2, 0.5, 2.0, 5.0}) {
        const HoldResult r = holdWithMisjudgedStiffness(shipped, object, goal, ratio, seed);
        EXPECT_LE(r.jitter, 1.5 * right.jitter) << object.stiffness << " x" << ratio << " " << seed;
        EXPECT_LE(r.plastic, right.plastic + 1e-5) << object.stiffness << " x" << ratio;
      }
      const HoldResult paper =
          holdWithMisjudgedStiffness(lateSensorParameters(false, goal), object, goal, 0.2, seed);
      EXPECT_GT(paper.jitter, 10.0 * right.jitter) << object.stiffness << " " << seed;
    }
  }
}

// FINISH at 1.5x the calibrated noise and 80 ms within 3 s of force closure, for a k
// misjudged x0.2 and x5, on every seed.
TEST(GraspController, FinishSucceedsWithAMisjudgedKOnceItIsLearnt) {
  core::ObjectConfig roll;
  for (const auto& object : {roll, glassBottle()}) {
    for (double ratio : {0.2, 5.0}) {
      for (std::uint32_t seed = 1; seed <= 10; ++seed) {
        auto p = learnt(lateSensorParameters(true, 2.0));
        p.tuning.stiffness = ratio * object.stiffness;
        const double after = finishAfterClosure(p, object, 0.08, 1.5 * 0.045, seed);
        EXPECT_GE(after, 0.0) << object.stiffness << " x" << ratio << " " << seed;
        EXPECT_LE(after, 3.0) << object.stiffness << " x" << ratio << " " << seed;
      }
    }
  }
}

// A k set at run time is the estimator's new prior: what was learnt is dropped, and the
// status reports the k in use.
TEST(GraspController, ATuningsStiffnessResetsTheEstimate) {
  auto p = learnt(lateSensorParameters(true, 2.0));
  p.tuning.stiffness = 200.0;
  LinePlantLoop loop(p, fittedPlant(core::ObjectConfig{}, 1));
  auto& controller = loop.controller;
  EXPECT_EQ(controller.status().stiffness, 200.0);
  for (int i = 0; i < 3000; ++i) loop.step();
  EXPECT_NEAR(controller.status().stiffness, 1000.0, 150.0);  // the roll's
  auto tuning = controller.tuning();
  tuning.stiffness = 3000.0;
  controller.setTuning(tuning);
  EXPECT_EQ(controller.status().stiffness, 3000.0);
  tuning.kp = 1.0;  // the same k: the estimate stays
  controller.setTuning(tuning);
  EXPECT_EQ(controller.status().stiffness, 3000.0);
}

namespace {

struct DriftRun {
  double moved = -1.0;        // m, object at the end against where it was at force closure
  double peak_after = 0.0;    // N, the largest true force after `fault_at` (0: no fault)
  double before_fault = 0.0;  // N, the largest true force in the 0.2 s before it
  double end_force = 0.0;     // N, the fingers' mean at the end
};

// HOLD on the core's 1-D plant with the fitted sensor and servo: the tape roll `offset` m
// towards the left finger (0: centred), pushes (t0, t1, N) on it, and optionally the left
// load cell stale from `fault_at`.
DriftRun holdUnderPushes(core::GraspParameters p, double offset, double goal,
                         const std::vector<std::array<double, 3>>& pushes, double duration,
                         std::uint32_t seed, double fault_at = -1.0) {
  p.tuning.mode = core::ForceControlMode::kHold;
  for (auto& sensor : p.sensors) sensor.goal_force = goal;
  auto config = fittedPlant(core::ObjectConfig{}, seed);
  config.object.offset = offset;
  config.object.static_friction = 0.25;  // the fitted world's table
  config.object.kinetic_friction = 0.2;
  LinePlantLoop loop(p, config);
  auto& plant = loop.plant;
  DriftRun run;
  double at_closure = 0.0;
  bool closed = false;
  const int steps = static_cast<int>(duration / 0.001);
  for (int i = 0; i < steps; ++i) {
    const double t = loop.t;
    double push = 0.0;
    for (const auto& [t0, t1, force] : pushes) push += (t >= t0 && t < t1) ? force : 0.0;
    plant.setExternalForce(push);
    if (fault_at >= 0.0 && t >= fault_at) plant.setSensorFault(0, core::LoadCellFault::kStale);
    loop.step();
    if (!closed && (loop.controller.status().events & core::kEventForceClosure)) {
      closed = true;
      at_closure = plant.objectPosition();
    }
    const double f = std::max(plant.contactForce(0), plant.contactForce(1));
    if (fault_at >= 0.0 && t >= fault_at) run.peak_after = std::max(run.peak_after, f);
    if (fault_at >= 0.0 && t < fault_at && t >= fault_at - 0.2) {
      run.before_fault = std::max(run.before_fault, f);
    }
  }
  if (closed) run.moved = std::abs(plant.objectPosition() - at_closure);
  run.end_force = 0.5 * (plant.contactForce(0) + plant.contactForce(1));
  return run;
}

// The learnt configuration with the object frame held in HOLD.
core::GraspParameters heldFrameParameters() {
  auto p = learnt(tgc_test::gripperParameters());
  p.drift_compensation = core::DriftCompensation::kHold;
  return p;
}

}  // namespace

// drift_compensation hold: experiment 3's kind of pushes (1.5-1.8 N for 0.5 s,
// one way) leave the tape roll within 0.5 mm of where force closure found it, with the goal
// force held (the simulation's drift experiment compares it with the paper's on both plants).
TEST(GraspController, HeldFrameKeepsAPushedObjectWhereItWasGrasped) {
  const std::vector<std::array<double, 3>> pushes{
      {5.0, 6.0, -2.0}, {7.0, 8.0, -2.0}, {9.0, 10.0, -2.0}};
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const auto held = holdUnderPushes(heldFrameParameters(), 0.0, 2.0, {pushes}, 12.0, seed);
    EXPECT_GE(held.moved, 0.0);
    EXPECT_LE(held.moved, 0.5e-3) << seed;
    EXPECT_NEAR(held.end_force, 2.0, 0.1) << seed;
  }
}

// A 4 N goal with the roll off-centre (the far finger reaches its joint limit before the
// squeeze is done): the held frame stops the squeeze there instead of letting the near finger
// push the roll; it stays within 1 mm, where without the frame it is pushed further.
TEST(GraspController, HeldFrameNeverPushesAnOffCentreObjectToReachItsGoal) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const auto held = holdUnderPushes(heldFrameParameters(), 0.011, 4.0, {}, 8.0, seed);
    EXPECT_GE(held.moved, 0.0);
    EXPECT_LE(held.moved, 1e-3) << seed;
    EXPECT_LT(held.end_force, 4.0) << seed;  // short of the goal, as far as the limit allows
    const auto free = learnt(tgc_test::gripperParameters());  // drift_compensation none
    EXPECT_GT(holdUnderPushes(free, 0.011, 4.0, {}, 8.0, seed).moved, 1e-3) << seed;
  }
}

// A load cell going stale while the frame is held: its chain freezes, the other finger's
// command takes no step (the frozen sensor keeps its terms in the frame's mean), and no force
// rises above what it was before the fault (plus the noise's share of the loop: over seeds
// 1-30 the rise reached 0.09 N before the predicted overload and 0.10 N with it, by the path
// the noise takes, not a trend: 0.15 N).
TEST(GraspController, HeldFrameSensorFaultNeverSqueezesHarder) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const auto run = holdUnderPushes(heldFrameParameters(), 0.0, 2.0, {}, 8.0, seed, 5.0);
    EXPECT_GT(run.before_fault, 1.5);
    EXPECT_LE(run.peak_after, run.before_fault + 0.15) << seed;
  }
}

// settle_criterion window with a sensor faster than sensor_rate (178 Hz against 100): the ring
// of 256 samples spans less than settle_time, and a full ring counts as the window.
TEST(GraspController, WindowSettlesWithASensorFasterThanItsConfiguredRate) {
  auto p = tgc_test::gripperParameters();
  p.tuning.mode = core::ForceControlMode::kFinish;
  p.settle_time = 2.0;  // 200 samples at the configured 100 Hz, 356 at 178 Hz
  for (auto& sensor : p.sensors) sensor.goal_force = 1.0;
  core::GraspController controller(p, tgc_test::gripperUrdf());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.02);
  controller.start(0.0, q);
  std::vector<core::TactileSample> samples(2);
  double t = 0.0, next_sample = 0.0;
  for (int i = 0; i < 6000 && controller.status().outcome == core::GraspOutcome::kRunning; ++i) {
    t += 0.001;
    if (t >= next_sample) {
      for (auto& sample : samples) sample = {1.0, t};  // on the goal
      next_sample += 1.0 / 178.0;
    }
    q = controller.update(t, 0.001, q, q, samples);
  }
  EXPECT_EQ(controller.status().outcome, core::GraspOutcome::kSucceeded);
  EXPECT_LT(t, 3.0);
}
