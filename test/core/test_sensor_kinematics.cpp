#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <random>

#include "tactile_grasp_controller/core/grasp_controller.h"
#include "tactile_grasp_controller/core/sensor_kinematics.h"
#include "test_support.h"

namespace core = tactile_grasp_controller::core;
using core::KinematicsError;
using core::SensorKinematics;

namespace {

SensorKinematics gripper() {
  const auto p = tgc_test::gripperParameters();
  return SensorKinematics(tgc_test::gripperUrdf(), p.base_link, p.joints, p.sensors);
}

SensorKinematics hand() {
  const auto p = tgc_test::handParameters();
  return SensorKinematics(tgc_test::handUrdf(), p.base_link, p.joints, p.sensors);
}

// Central finite differences of the sensor positions against the stacked Jacobian.
void expectJacobianMatchesFiniteDifferences(SensorKinematics& kinematics, std::uint32_t seed,
                                            double lower, double upper) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(lower, upper);
  const auto nj = static_cast<Eigen::Index>(kinematics.jointCount());
  const auto rows = static_cast<Eigen::Index>(3 * kinematics.sensorCount());
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(nj);
    for (Eigen::Index j = 0; j < nj; ++j) q(j) = uniform(rng);
    kinematics.update(q);
    const Eigen::MatrixXd jacobian = kinematics.jacobian();
    Eigen::MatrixXd numeric(rows, nj);
    const double h = 1e-6;
    for (Eigen::Index j = 0; j < nj; ++j) {
      Eigen::VectorXd plus = q, minus = q;
      plus(j) += h;
      minus(j) -= h;
      Eigen::VectorXd p_plus(rows), p_minus(rows);
      kinematics.update(plus);
      for (std::size_t s = 0; s < kinematics.sensorCount(); ++s) {
        p_plus.segment<3>(3 * s) = kinematics.position(s);
      }
      kinematics.update(minus);
      for (std::size_t s = 0; s < kinematics.sensorCount(); ++s) {
        p_minus.segment<3>(3 * s) = kinematics.position(s);
      }
      numeric.col(j) = (p_plus - p_minus) / (2 * h);
    }
    EXPECT_LT((numeric - jacobian).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
  }
}

// Every pose, normal and Jacobian of `a` and `b` agree over random joint positions.
void expectSameKinematics(SensorKinematics& a, SensorKinematics& b, std::uint32_t seed,
                          double lower, double upper) {
  ASSERT_EQ(a.jointCount(), b.jointCount());
  ASSERT_EQ(a.sensorCount(), b.sensorCount());
  for (std::size_t s = 0; s < a.sensorCount(); ++s) {
    EXPECT_EQ(a.chainJoints(s), b.chainJoints(s)) << "sensor " << s;
  }
  for (std::size_t j = 0; j < a.jointCount(); ++j) {
    EXPECT_EQ(a.limits(j).lower, b.limits(j).lower);
    EXPECT_EQ(a.limits(j).upper, b.limits(j).upper);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(lower, upper);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(static_cast<Eigen::Index>(a.jointCount()));
    for (Eigen::Index j = 0; j < q.size(); ++j) q(j) = uniform(rng);
    a.update(q);
    b.update(q);
    for (std::size_t s = 0; s < a.sensorCount(); ++s) {
      EXPECT_LT((a.position(s) - b.position(s)).norm(), 1e-12) << "trial " << trial;
      EXPECT_LT((a.normal(s) - b.normal(s)).norm(), 1e-12) << "trial " << trial;
    }
    EXPECT_LT((a.jacobian() - b.jacobian()).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
  }
}

// The sensors of `p` given by their parent link and origin instead of their own link.
std::vector<core::SensorParameters> attached(std::vector<core::SensorParameters> sensors,
                                             const std::vector<std::string>& parents,
                                             const std::vector<core::FixedOrigin>& origins) {
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    sensors[s].frame.clear();
    sensors[s].parent = parents[s];
    sensors[s].origin = origins[s];
  }
  return sensors;
}

// `text` with its one occurrence of `from` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// The three-finger hand with a_tip_mount turned and shifted: the sensor frame of finger a is
// then not parallel to its last link.
const char* const kHandTipMount =
    "<child link=\"a_tip_sensor\"/>\n    <origin xyz=\"0 0 0.040000\" rpy=\"0 0 0\"/>";
const char* const kTurnedHandTipMount =
    "<child link=\"a_tip_sensor\"/>\n    <origin xyz=\"0.004 -0.003 0.041\" "
    "rpy=\"0.3 -0.5 1.1\"/>";
const core::FixedOrigin kTurnedOrigin{{0.004, -0.003, 0.041}, {0.3, -0.5, 1.1}};

}  // namespace

TEST(SensorKinematics, GripperForwardKinematicsAndNormals) {
  auto k = gripper();
  Eigen::VectorXd q(2);
  q << 0.02, 0.01;
  k.update(q);
  EXPECT_TRUE(k.position(0).isApprox(Eigen::Vector3d(0.08, 0.025, 0.0)));
  EXPECT_TRUE(k.position(1).isApprox(Eigen::Vector3d(0.08, -0.015, 0.0)));
  // Normals point at each other: the fingers oppose.
  EXPECT_TRUE(k.normal(0).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE(k.normal(1).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_EQ(k.chainJoints(0), std::vector<int>{0});
  EXPECT_EQ(k.chainJoints(1), std::vector<int>{1});
  EXPECT_DOUBLE_EQ(k.limits(0).lower, 0.0);
  EXPECT_DOUBLE_EQ(k.limits(0).upper, 0.045);
}

TEST(SensorKinematics, GripperJacobianIsThePapersIdentityUpToAxisSigns) {
  auto k = gripper();
  k.update(Eigen::Vector2d(0.03, 0.03));
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(6, 2);
  expected(1, 0) = 1.0;
  expected(4, 1) = -1.0;
  EXPECT_TRUE(k.jacobian().isApprox(expected));
}

TEST(SensorKinematics, JacobianMatchesFiniteDifferences) {
  auto g = gripper();
  expectJacobianMatchesFiniteDifferences(g, 7, 0.0, 0.045);
  auto h = hand();
  expectJacobianMatchesFiniteDifferences(h, 11, -1.0, 1.0);
}

TEST(SensorKinematics, HandChainsShareThePalmJoint) {
  auto k = hand();
  EXPECT_EQ(k.chainJoints(0), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(k.chainJoints(1), (std::vector<int>{0, 4, 5, 6}));
  EXPECT_EQ(k.chainJoints(2), (std::vector<int>{0, 7, 8}));
  k.update(Eigen::VectorXd::Zero(9));
  // Straight fingers: fingertips at 5 cm from the axis, normals towards it.
  for (std::size_t s = 0; s < 3; ++s) {
    const Eigen::Vector3d p = k.position(s);
    EXPECT_NEAR(p.head<2>().norm(), 0.05, 1e-9);
    EXPECT_TRUE(k.normal(s).isApprox(-Eigen::Vector3d(p.x(), p.y(), 0).normalized(), 1e-9));
  }
}

TEST(SensorKinematics, ClearErrors) {
  const auto p = tgc_test::gripperParameters();
  const std::string urdf = tgc_test::gripperUrdf();
  auto expectError = [](auto build, const std::string& fragment) {
    try {
      build();
      ADD_FAILURE() << "expected KinematicsError containing '" << fragment << "'";
    } catch (const KinematicsError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expectError([&] { SensorKinematics("<robot", p.base_link, p.joints, p.sensors); },
              "not a valid URDF");
  expectError([&] { SensorKinematics(urdf, "wrist_link", p.joints, p.sensors); },
              "base_link 'wrist_link' is not a link");
  auto sensors = p.sensors;
  sensors[1].frame = "gripper_right_fingertip";
  expectError([&] { SensorKinematics(urdf, p.base_link, p.joints, sensors); },
              "sensor 'right': frame 'gripper_right_fingertip' is not a link");
  expectError(
      [&] {
        SensorKinematics(urdf, p.base_link, {"gripper_left_finger_joint", "gripper_thumb_joint"},
                         p.sensors);
      },
      "controlled joint 'gripper_thumb_joint' is not in robot");
  expectError(
      [&] { SensorKinematics(urdf, p.base_link, {"gripper_left_finger_joint"}, p.sensors); },
      "joint 'gripper_right_finger_joint' on the chain from 'gripper_link' is not "
      "controlled");
  expectError(
      [&] {
        SensorKinematics(urdf, p.base_link, {"gripper_left_fingertip_sensor_joint"}, p.sensors);
      },
      "must be revolute, continuous or prismatic");
  // A sensor whose chain is fixed joints only.
  auto hp = tgc_test::handParameters();
  hp.base_link = "palm";
  hp.joints = {"a_joint1"};
  hp.sensors.resize(1);
  hp.sensors[0].frame = "a_root";
  expectError([&] { SensorKinematics(tgc_test::handUrdf(), hp.base_link, hp.joints, hp.sensors); },
              "has no controlled joint");
  // A sensor that is not below the base.
  hp.base_link = "a_link1";
  hp.sensors[0].frame = "b_tip_sensor";
  expectError([&] { SensorKinematics(tgc_test::handUrdf(), hp.base_link, hp.joints, hp.sensors); },
              "is not controlled");
}

TEST(SensorKinematics, ParentAndOriginEqualTheUrdfSensorLinks) {
  // The gripper: the repository's URDF with its fingertip sensor links against the same URDF
  // without them, the sensors given by finger link and the removed joints' origins.
  const auto p = tgc_test::gripperParameters();
  SensorKinematics with_links(tgc_test::gripperUrdf(), p.base_link, p.joints, p.sensors);
  SensorKinematics without_links(
      tgc_test::readFile("test/urdf/tiago_gripper_without_sensor_links.urdf"), p.base_link,
      p.joints,
      attached(p.sensors, {"gripper_left_finger_link", "gripper_right_finger_link"},
               {{{0.08, 0.005, 0.0}, {0, 0, 0}}, {{0.08, -0.005, 0.0}, {0, 0, 0}}}));
  expectSameKinematics(with_links, without_links, 3, 0.0, 0.045);

  // The hand, revolute joints: each sensor by its own link or by its last finger link and
  // the tip mount's origin, in the same URDF.
  const auto hp = tgc_test::handParameters();
  SensorKinematics by_link(tgc_test::handUrdf(), hp.base_link, hp.joints, hp.sensors);
  SensorKinematics by_parent(
      tgc_test::handUrdf(), hp.base_link, hp.joints,
      attached(hp.sensors, {"a_link3", "b_link3", "c_link2"},
               {{{0, 0, 0.04}, {0, 0, 0}}, {{0, 0, 0.04}, {0, 0, 0}}, {{0, 0, 0.06}, {0, 0, 0}}}));
  expectSameKinematics(by_link, by_parent, 5, -1.0, 1.0);
}

TEST(SensorKinematics, OriginRpyFollowsTheUrdfConvention) {
  // A turned and shifted sensor mount, once as a URDF joint and once as parent + origin; the
  // normal axis is not a coordinate axis, so every rotation angle shows in the normal.
  const std::string urdf = replaced(tgc_test::handUrdf(), kHandTipMount, kTurnedHandTipMount);
  auto hp = tgc_test::handParameters();
  hp.sensors[0].normal_axis = Eigen::Vector3d(-1.0, 0.4, 0.7).normalized();
  SensorKinematics by_link(urdf, hp.base_link, hp.joints, hp.sensors);
  auto sensors = hp.sensors;
  sensors[0].frame.clear();
  sensors[0].parent = "a_link3";
  sensors[0].origin = kTurnedOrigin;
  SensorKinematics by_parent(urdf, hp.base_link, hp.joints, sensors);
  expectSameKinematics(by_link, by_parent, 13, -1.0, 1.0);
  // And the turn matters: the unturned mount gives another normal.
  SensorKinematics unturned(tgc_test::handUrdf(), hp.base_link, hp.joints, hp.sensors);
  unturned.update(Eigen::VectorXd::Zero(9));
  by_parent.update(Eigen::VectorXd::Zero(9));
  EXPECT_GT((unturned.normal(0) - by_parent.normal(0)).norm(), 0.1);
  EXPECT_GT((unturned.position(0) - by_parent.position(0)).norm(), 1e-3);
}

TEST(SensorKinematics, ParentAndOriginJacobianMatchesFiniteDifferences) {
  const auto p = tgc_test::gripperParameters();
  SensorKinematics gripper_by_parent(
      tgc_test::readFile("test/urdf/tiago_gripper_without_sensor_links.urdf"), p.base_link,
      p.joints,
      attached(p.sensors, {"gripper_left_finger_link", "gripper_right_finger_link"},
               {{{0.08, 0.005, 0.0}, {0.2, 0.1, -0.3}}, {{0.08, -0.005, 0.0}, {0, 0, 0}}}));
  expectJacobianMatchesFiniteDifferences(gripper_by_parent, 17, 0.0, 0.045);
  const auto hp = tgc_test::handParameters();
  SensorKinematics hand_by_parent(
      tgc_test::handUrdf(), hp.base_link, hp.joints,
      attached(hp.sensors, {"a_link3", "b_link2", "c_link2"},
               {kTurnedOrigin, {{0.01, 0.0, 0.05}, {0, 0.4, 0}}, {{0, 0.005, 0.06}, {0.1, 0, 0}}}));
  expectJacobianMatchesFiniteDifferences(hand_by_parent, 19, -1.0, 1.0);
}

TEST(SensorKinematics, ParentAndOriginErrorsNameTheSensorAndTheLink) {
  const auto p = tgc_test::gripperParameters();
  const std::string bare = tgc_test::readFile("test/urdf/tiago_gripper_without_sensor_links.urdf");
  auto expectError = [](auto build, const std::string& fragment) {
    try {
      build();
      ADD_FAILURE() << "expected KinematicsError containing '" << fragment << "'";
    } catch (const KinematicsError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  // What a stock robot description does to a configuration that names sensor links: the
  // error says which sensor, which link, and what to do instead.
  expectError([&] { SensorKinematics(bare, p.base_link, p.joints, p.sensors); },
              "sensor 'left': frame 'gripper_left_fingertip_sensor_link' is not a link of robot "
              "'tiago_tactile_gripper' (without a link at the sensor, give parent and origin)");
  const auto good = attached(p.sensors, {"gripper_left_finger_link", "gripper_right_finger_link"},
                             {{{0.08, 0.005, 0.0}, {0, 0, 0}}, {{0.08, -0.005, 0.0}, {0, 0, 0}}});
  auto sensors = good;
  sensors[1].parent = "gripper_right_finger";
  expectError([&] { SensorKinematics(bare, p.base_link, p.joints, sensors); },
              "sensor 'right': parent 'gripper_right_finger' is not a link of robot "
              "'tiago_tactile_gripper'");
  sensors = good;
  sensors[0].origin.reset();
  expectError([&] { SensorKinematics(bare, p.base_link, p.joints, sensors); },
              "sensor 'left': parent 'gripper_left_finger_link' needs an origin");
  sensors = good;
  sensors[0].frame = "gripper_left_finger_link";
  expectError([&] { SensorKinematics(bare, p.base_link, p.joints, sensors); },
              "sensor 'left': give either frame or parent with origin");
  sensors = good;
  sensors[1].parent = "gripper_link";  // the base itself: nothing moves the sensor
  expectError([&] { SensorKinematics(bare, p.base_link, p.joints, sensors); },
              "sensor 'right': the chain from 'gripper_link' to parent 'gripper_link' has no "
              "controlled joint");
  sensors = good;
  sensors[1].parent = "gripper_left_finger_link";  // on the left finger: not this controller's
  expectError(
      [&] { SensorKinematics(bare, p.base_link, {"gripper_right_finger_joint"}, sensors); },
      "sensor 'left': joint 'gripper_left_finger_joint' on the chain from 'gripper_link' is not "
      "controlled");
}

TEST(SensorKinematics, StockTiagoConfigurationOnTheStockGripper) {
  // config/tiago_gripper_stock_urdf.yaml over config/tiago_gripper.yaml (as the TIAGo launch
  // loads them) on the stock gripper's kinematics: the fingers oppose along gripper_link's x.
  const auto p = tgc_test::gripperParametersWith("config/tiago_gripper_stock_urdf.yaml");
  const std::string urdf = tgc_test::readFile("test/urdf/tiago_stock_gripper.urdf");
  SensorKinematics k(urdf, p.base_link, p.joints, p.sensors);
  const double q_left = 0.03, q_right = 0.01;
  k.update(Eigen::Vector2d(q_left, q_right));
  EXPECT_TRUE(k.position(0).isApprox(Eigen::Vector3d(-q_left, 0.0, -0.165)));
  EXPECT_TRUE(k.position(1).isApprox(Eigen::Vector3d(q_right, 0.0, -0.165)));
  EXPECT_TRUE(k.normal(0).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(k.normal(1).isApprox(-Eigen::Vector3d::UnitX()));
  // Each normal points at the other contact, and closing a finger (q down) pushes along it.
  EXPECT_GT(k.normal(0).dot(k.position(1) - k.position(0)), 0.0);
  EXPECT_GT(k.normal(1).dot(k.position(0) - k.position(1)), 0.0);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(6, 2);
  expected(0, 0) = -1.0;
  expected(3, 1) = 1.0;
  EXPECT_TRUE(k.jacobian().isApprox(expected));
  EXPECT_DOUBLE_EQ(k.limits(0).upper, 0.045);
  EXPECT_DOUBLE_EQ(k.limits(1).upper, 0.045);
  expectJacobianMatchesFiniteDifferences(k, 23, 0.0, 0.045);
  // The whole core accepts it (force closure of the two contacts included).
  EXPECT_NO_THROW(core::GraspController(p, urdf));
}

namespace {

// A chain to stress the reduced form: turned joint origins, axes that are neither unit nor
// along a coordinate, fixed links between moving joints, a prismatic joint between revolute
// ones, a continuous joint, and a turned sensor mount.
const char* const kAwkwardUrdf = R"(<robot name="awkward">
  <link name="base"/><link name="l1"/><link name="l1_fixed"/><link name="l2"/><link name="l3"/>
  <link name="l3_fixed"/><link name="l4"/><link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0.01 -0.02 0.03" rpy="0.2 -0.4 0.9"/>
    <axis xyz="0.3 0.5 0.8"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="f1" type="fixed">
    <parent link="l1"/><child link="l1_fixed"/><origin xyz="0.05 0.01 -0.02" rpy="-0.7 0.1 0.3"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1_fixed"/><child link="l2"/><origin xyz="0.0 0.04 0.01" rpy="0.5 0.5 -0.2"/>
    <axis xyz="1 1 0"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="l2"/><child link="l3"/><origin xyz="0.03 0 0.02" rpy="0 1.2 0"/>
    <axis xyz="0 0 -2"/>
  </joint>
  <joint name="f2" type="fixed">
    <parent link="l3"/><child link="l3_fixed"/><origin xyz="0.02 0.02 0.0" rpy="0.3 0 0"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l3_fixed"/><child link="l4"/><origin xyz="0 0.06 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="mount" type="fixed">
    <parent link="l4"/><child link="tip"/><origin xyz="0.004 -0.003 0.041" rpy="0.3 -0.5 1.1"/>
  </joint>
</robot>)";

// KDL's own solvers on the chain from `base` to `frame`, against SensorKinematics, over random
// joint positions: position, normal and Jacobian rows.
void expectMatchesKdlSolvers(const std::string& urdf, const core::GraspParameters& p,
                             std::uint32_t seed, double lower, double upper) {
  SensorKinematics k(urdf, p.base_link, p.joints, p.sensors);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromString(urdf, tree));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(lower, upper);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(static_cast<Eigen::Index>(p.joints.size()));
    for (Eigen::Index j = 0; j < q.size(); ++j) q(j) = uniform(rng);
    k.update(q);
    for (std::size_t s = 0; s < p.sensors.size(); ++s) {
      KDL::Chain chain;
      ASSERT_TRUE(tree.getChain(p.base_link, p.sensors[s].frame, chain));
      const auto& joints = k.chainJoints(s);
      ASSERT_EQ(joints.size(), chain.getNrOfJoints());
      KDL::JntArray q_chain(chain.getNrOfJoints());
      for (std::size_t m = 0; m < joints.size(); ++m) q_chain(m) = q(joints[m]);
      KDL::Frame pose;
      ASSERT_GE(KDL::ChainFkSolverPos_recursive(chain).JntToCart(q_chain, pose), 0);
      KDL::Jacobian jacobian(chain.getNrOfJoints());
      ASSERT_GE(KDL::ChainJntToJacSolver(chain).JntToJac(q_chain, jacobian), 0);
      const Eigen::Vector3d n = p.sensors[s].normal_axis.normalized();
      const KDL::Vector kdl_normal = pose.M * KDL::Vector(n.x(), n.y(), n.z());
      EXPECT_LT((k.position(s) - Eigen::Vector3d(pose.p.x(), pose.p.y(), pose.p.z())).norm(), 1e-12)
          << "sensor " << s << " trial " << trial;
      EXPECT_LT(
          (k.normal(s) - Eigen::Vector3d(kdl_normal.x(), kdl_normal.y(), kdl_normal.z())).norm(),
          1e-12)
          << "sensor " << s << " trial " << trial;
      Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(3, q.size());
      for (std::size_t m = 0; m < joints.size(); ++m) {
        expected.col(joints[m]) = jacobian.data.block<3, 1>(0, static_cast<Eigen::Index>(m));
      }
      EXPECT_LT((k.jacobian().middleRows<3>(3 * static_cast<Eigen::Index>(s)) - expected)
                    .cwiseAbs()
                    .maxCoeff(),
                1e-12)
          << "sensor " << s << " trial " << trial;
    }
  }
}

}  // namespace

TEST(SensorKinematics, MatchesKdlsSolvers) {
  expectMatchesKdlSolvers(tgc_test::gripperUrdf(), tgc_test::gripperParameters(), 23, 0.0, 0.045);
  expectMatchesKdlSolvers(tgc_test::handUrdf(), tgc_test::handParameters(), 29, -1.5, 1.5);
  auto hp = tgc_test::handParameters();
  hp.sensors[0].normal_axis = Eigen::Vector3d(-1.0, 0.4, 0.7);
  expectMatchesKdlSolvers(replaced(tgc_test::handUrdf(), kHandTipMount, kTurnedHandTipMount), hp,
                          31, -1.5, 1.5);
  core::GraspParameters awkward;
  awkward.base_link = "base";
  awkward.joints = {"j4", "j1", "j3", "j2"};  // not in chain order
  awkward.sensors.resize(2);
  awkward.sensors[0].name = "tip";
  awkward.sensors[0].frame = "tip";
  awkward.sensors[0].normal_axis = Eigen::Vector3d(0.2, -0.9, 0.4);
  awkward.sensors[1].name = "middle";
  awkward.sensors[1].frame = "l2";  // ends on the prismatic joint
  awkward.sensors[1].normal_axis = Eigen::Vector3d(1, 0, 0);
  // Only j1 and j2 move "middle": the chain holds them, the others' columns are zero.
  expectMatchesKdlSolvers(kAwkwardUrdf, awkward, 37, -1.5, 1.5);
}
