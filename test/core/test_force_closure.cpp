#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "tactile_grasp_controller/core/force_closure.h"

namespace core = tactile_grasp_controller::core;
using core::Contact;
using core::ContactModel;
using core::FrictionModel;

namespace {

std::vector<Contact> antipodal(double half_width = 0.025) {
  return {{{0, half_width, 0}, {0, -1, 0}}, {{0, -half_width, 0}, {0, 1, 0}}};
}

// n contacts evenly spaced on the equator of a sphere, normals to its centre.
std::vector<Contact> onSphere(int n, double radius = 0.04) {
  std::vector<Contact> contacts(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    contacts[i].position = radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    contacts[i].normal = -contacts[i].position.normalized();
  }
  return contacts;
}

FrictionModel friction(double mu, ContactModel model = ContactModel::kSoftFinger) {
  FrictionModel f;
  f.mu = mu;
  f.contact_model = model;
  return f;
}

}  // namespace

TEST(ForceClosure, GraspMatrixOfOneContactMapsItsNormalForce) {
  const std::vector<Contact> contacts{{{0.1, 0, 0}, {-1, 0, 0}}};
  const Eigen::MatrixXd g = core::graspMatrix(contacts, ContactModel::kSoftFinger);
  ASSERT_EQ(g.rows(), 6);
  ASSERT_EQ(g.cols(), 4);
  // Column 2 is the normal force: it pushes along the normal, no torque about the centroid.
  EXPECT_TRUE(g.col(2).isApprox((Eigen::VectorXd(6) << -1, 0, 0, 0, 0, 0).finished()));
  EXPECT_EQ(core::graspMatrix(contacts, ContactModel::kPointWithFriction).cols(), 3);
}

TEST(ForceClosure, TwoAntipodalSoftFingersAreForceClosure) {
  const auto result = core::evaluateForceClosure(antipodal(), friction(0.3));
  EXPECT_TRUE(result.surjective);
  EXPECT_EQ(result.rank, 6);
  EXPECT_TRUE(result.force_closure);
  EXPECT_GT(result.margin, 0.0);
}

TEST(ForceClosure, TwoAntipodalPointContactsAreNot) {
  // Without torsion nothing resists a torque about the line through the contacts.
  const auto result =
      core::evaluateForceClosure(antipodal(), friction(0.3, ContactModel::kPointWithFriction));
  EXPECT_FALSE(result.surjective);
  EXPECT_EQ(result.rank, 5);
  EXPECT_FALSE(result.force_closure);
}

TEST(ForceClosure, SoftFingersWithoutTorsionalFrictionAreNot) {
  auto f = friction(0.3);
  f.mu_torsion = 0.0;
  EXPECT_FALSE(core::evaluateForceClosure(antipodal(), f).force_closure);
}

TEST(ForceClosure, ThreeContactsOnASphereAreForceClosure) {
  const auto result = core::evaluateForceClosure(onSphere(3), friction(0.3));
  EXPECT_TRUE(result.force_closure);
  EXPECT_GT(result.margin, 0.0);
}

TEST(ForceClosure, AllNormalsOnOneSideAreNot) {
  const std::vector<Contact> contacts{
      {{0.03, 0, 0}, {0, 1, 0}}, {{-0.03, 0, 0}, {0, 1, 0}}, {{0, 0, 0.03}, {0, 1, 0}}};
  const auto result = core::evaluateForceClosure(contacts, friction(2.0));
  EXPECT_FALSE(result.force_closure);
  EXPECT_DOUBLE_EQ(result.margin, 0.0);
}

TEST(ForceClosure, VanishingFrictionLosesClosure) {
  double previous = std::numeric_limits<double>::infinity();
  for (const double mu : {0.5, 0.2, 0.05, 0.01, 0.001}) {
    const auto result = core::evaluateForceClosure(antipodal(), friction(mu));
    EXPECT_TRUE(result.force_closure) << mu;
    EXPECT_LE(result.margin, previous) << mu;  // shrinks with mu
    previous = result.margin;
  }
  EXPECT_LT(previous, 0.001);
  EXPECT_FALSE(core::evaluateForceClosure(antipodal(), friction(0.0)).force_closure);
  EXPECT_FALSE(core::evaluateForceClosure(onSphere(3), friction(0.0)).force_closure);
}

TEST(ForceClosure, OneContactOrNoneIsNot) {
  EXPECT_FALSE(core::evaluateForceClosure({}, friction(0.3)).force_closure);
  EXPECT_FALSE(core::evaluateForceClosure({antipodal()[0]}, friction(0.3)).force_closure);
}

TEST(ForceClosure, TiltedGripperIsStillClosure) {
  // The same grasp seen from a rotated and shifted frame: closure does not depend on it.
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  auto contacts = antipodal();
  for (auto& c : contacts) {
    c.position = r * c.position + Eigen::Vector3d(0.3, -0.2, 1.0);
    c.normal = r * c.normal;
  }
  const auto rotated = core::evaluateForceClosure(contacts, friction(0.3));
  const auto original = core::evaluateForceClosure(antipodal(), friction(0.3));
  EXPECT_TRUE(rotated.force_closure);
  EXPECT_NEAR(rotated.margin, original.margin, 1e-6);
}
