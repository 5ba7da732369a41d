#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "clp_force_closure.h"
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

TEST(ForceClosure, MoreContactsThanTheSolverTakesAreUnsolvedNotClosure) {
  core::ForceClosureSolver solver(friction(0.3));
  const auto contacts = onSphere(static_cast<int>(core::ForceClosureSolver::kMaxContacts) + 1);
  const auto& result = solver.evaluate(contacts.data(), contacts.size());
  EXPECT_FALSE(result.solved);
  EXPECT_FALSE(result.force_closure);
  EXPECT_EQ(result.margin, 0.0);
}

TEST(ForceClosure, NonFiniteContactsAreUnsolvedNotClosure) {
  core::ForceClosureSolver solver(friction(0.3));
  auto contacts = antipodal();
  contacts[1].position.x() = std::numeric_limits<double>::quiet_NaN();
  const auto& result = solver.evaluate(contacts.data(), contacts.size());
  EXPECT_FALSE(result.solved);
  EXPECT_FALSE(result.force_closure);
}

TEST(ForceClosure, FewerThanThreeConeEdgesAreRejected) {
  auto f = friction(0.3);
  f.cone_edges = 2;
  EXPECT_THROW(core::ForceClosureSolver{f}, std::invalid_argument);
}

namespace {

// The contact-set families of the oracle comparison.
enum class Family {
  kRandom,
  kAroundCentroid,
  kCoplanar,
  kAntipodal,
  kVanishingFriction,
  kDuplicated,
  kRankDeficient,
  kCount
};

struct Case {
  std::vector<Contact> contacts;
  FrictionModel friction;
};

Case randomCase(std::mt19937& rng, Family family) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto unit = [&] {
    Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
    return Eigen::Vector3d(v.normalized());
  };
  Case c;
  c.friction.contact_model = std::uniform_int_distribution<int>(0, 3)(rng) == 0
                                 ? ContactModel::kPointWithFriction
                                 : ContactModel::kSoftFinger;
  c.friction.mu = std::uniform_real_distribution<double>(0.05, 1.2)(rng);
  c.friction.mu_torsion = std::uniform_real_distribution<double>(0.0, 0.02)(rng);
  c.friction.cone_edges = std::uniform_int_distribution<int>(3, 16)(rng);
  const int n = std::uniform_int_distribution<int>(1, 8)(rng);
  const double radius = std::uniform_real_distribution<double>(0.01, 0.1)(rng);
  c.contacts.resize(n);
  for (auto& contact : c.contacts) {
    contact.position = radius * Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
    contact.normal = unit();
  }
  auto towardsCentroid = [&](double jitter) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& contact : c.contacts) centroid += contact.position;
    centroid /= static_cast<double>(c.contacts.size());
    for (auto& contact : c.contacts) {
      const Eigen::Vector3d inward = centroid - contact.position;
      if (inward.norm() > 1e-12)
        contact.normal = (inward.normalized() + jitter * unit()).normalized();
    }
  };
  switch (family) {
    case Family::kRandom:
      break;
    case Family::kAroundCentroid:  // mostly force-closure
      towardsCentroid(0.3);
      break;
    case Family::kCoplanar:  // positions and normals in one plane
      for (auto& contact : c.contacts) {
        contact.position.z() = 0.0;
        contact.normal.z() = 0.0;
        if (contact.normal.norm() < 1e-6) contact.normal = Eigen::Vector3d::UnitX();
        contact.normal.normalize();
      }
      towardsCentroid(std::uniform_int_distribution<int>(0, 1)(rng) ? 0.0 : 0.2);
      for (auto& contact : c.contacts) {
        contact.normal.z() = 0.0;
        if (contact.normal.norm() < 1e-6) contact.normal = Eigen::Vector3d::UnitY();
        contact.normal.normalize();
      }
      break;
    case Family::kAntipodal: {  // pairs facing each other exactly, or nearly
      const double jitter = std::uniform_int_distribution<int>(0, 1)(rng) ? 0.0 : 1e-3;
      for (std::size_t i = 0; i + 1 < c.contacts.size(); i += 2) {
        const Eigen::Vector3d axis = unit();
        const Eigen::Vector3d middle = c.contacts[i].position;
        c.contacts[i].position = middle + radius * axis;
        c.contacts[i].normal = -axis;
        c.contacts[i + 1].position = middle - radius * axis;
        c.contacts[i + 1].normal = (axis + jitter * unit()).normalized();
      }
      break;
    }
    case Family::kVanishingFriction: {
      const double mus[] = {0.0, 1e-7, 1e-5, 1e-3};
      c.friction.mu = mus[std::uniform_int_distribution<int>(0, 3)(rng)];
      if (std::uniform_int_distribution<int>(0, 1)(rng)) c.friction.mu_torsion = 0.0;
      towardsCentroid(0.1);
      break;
    }
    case Family::kDuplicated:  // some contacts repeated exactly
      towardsCentroid(0.2);
      for (std::size_t i = 1; i < c.contacts.size(); i += 2) c.contacts[i] = c.contacts[i - 1];
      break;
    case Family::kRankDeficient:  // every contact on one line, normals across it
      for (auto& contact : c.contacts) {
        contact.position = radius * uniform(rng) * Eigen::Vector3d::UnitX();
        contact.normal = Eigen::Vector3d(0.0, normal(rng), normal(rng)).normalized();
      }
      c.friction.contact_model = ContactModel::kPointWithFriction;
      break;
    case Family::kCount:
      break;
  }
  return c;
}

// Independently of both solvers: the force is internal (G f = 0), has mean normal force 1 and
// keeps every linearised cone face, torsion bound and normal force at least `margin` inside.
template <typename Force>
void checkInternalForce(const Case& c, const Force& f, double margin) {
  const int k = c.friction.contact_model == ContactModel::kSoftFinger ? 4 : 3;
  const int n = static_cast<int>(c.contacts.size());
  ASSERT_EQ(f.size(), k * n);
  const Eigen::MatrixXd g = core::graspMatrix(c.contacts, c.friction.contact_model);
  ASSERT_LT((g * f).norm(), 1e-9);
  const double size = core::graspSize(c.contacts);
  const int m = c.friction.cone_edges;
  const double mu = c.friction.mu * std::cos(M_PI / m), mu_torsion = c.friction.mu_torsion / size;
  double sum_z = 0.0, least = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double fx = f(k * i), fy = f(k * i + 1), fz = f(k * i + 2);
    sum_z += fz;
    for (int j = 0; j < m; ++j) {
      const double t = 2.0 * M_PI * j / m;
      least = std::min(least, mu * fz - std::cos(t) * fx - std::sin(t) * fy);
    }
    if (k == 4)
      least = std::min({least, mu_torsion * fz - f(k * i + 3), mu_torsion * fz + f(k * i + 3)});
    least = std::min(least, fz);
  }
  EXPECT_NEAR(sum_z, n, 1e-9);
  EXPECT_GE(least, margin - 1e-9);
}

}  // namespace

TEST(ForceClosure, AgreesWithClpOnTenThousandRandomAndDegenerateContactSets) {
  std::mt19937 rng(5702);
  const int families = static_cast<int>(Family::kCount);
  std::vector<int> closures(families, 0), cases(families, 0);
  int worst_iterations = 0, former_wrong_closure = 0, former_low_margin = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const auto family = static_cast<Family>(trial % families);
    const Case c = randomCase(rng, family);
    core::ForceClosureSolver solver(c.friction);
    const core::ForceClosureResult ours = solver.evaluate(c.contacts.data(), c.contacts.size());
    const core::ForceClosureResult clp = tgc_test::clpForceClosure(c.contacts, c.friction);
    ASSERT_TRUE(ours.solved) << "trial " << trial;
    ASSERT_TRUE(clp.solved) << "trial " << trial << ": the oracle proved nothing";
    if (ours.surjective && ours.margin > 0.0) {
      checkInternalForce(c, solver.internalForce(), ours.margin);
      if (HasFatalFailure()) FAIL() << "trial " << trial;
    }
    ASSERT_EQ(ours.rank, clp.rank) << "trial " << trial;
    ASSERT_EQ(ours.force_closure, clp.force_closure)
        << "trial " << trial << ": margins " << ours.margin << " and " << clp.margin;
    ASSERT_NEAR(ours.margin, clp.margin, 1e-9) << "trial " << trial;
    // For the record, how the former production settings (CLP's primal simplex, defaults) fare.
    const auto former =
        tgc_test::clpForceClosure(c.contacts, c.friction, tgc_test::ClpSettings::kAsTheWorkerRanIt);
    former_wrong_closure += former.force_closure != ours.force_closure ? 1 : 0;
    former_low_margin += former.margin < ours.margin - 1e-6 ? 1 : 0;
    ++cases[trial % families];
    closures[trial % families] += ours.force_closure ? 1 : 0;
    worst_iterations = std::max(worst_iterations, ours.iterations);
  }
  // Every family contributes both answers where it can, so neither side is trivially right.
  int all_closures = 0;
  for (int f = 0; f < families; ++f) {
    std::printf("family %d: %d of %d force-closure\n", f, closures[f], cases[f]);
    all_closures += closures[f];
  }
  EXPECT_GT(all_closures, 2000);
  EXPECT_LT(all_closures, 8000);
  EXPECT_EQ(closures[static_cast<int>(Family::kRankDeficient)], 0);
  EXPECT_LT(worst_iterations, core::MaxMinProgram::kMaxIterations);
  std::printf("worst case: %d pivots\n", worst_iterations);
  std::printf(
      "CLP's primal simplex with its defaults: closure wrong in %d sets, margin low by "
      "more than 1e-6 in %d\n",
      former_wrong_closure, former_low_margin);
}

TEST(ForceClosure, NearlyDuplicatedAntipodalContactsAreSolvedWithThePairsMargin) {
  // Two fingertips 10 cm apart, each touched by several sensors within 3e-11 to 1e-8 m of each
  // other: nearly parallel columns of G, which once broke the simplex down (no answer, so no
  // closure). Duplicates share the force of one contact, so the margin is the pair's; and the
  // internal force returned attains it.
  core::FrictionModel f;
  f.mu = 0.5;
  f.mu_torsion = 0.01;
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const int edges : {8, 16}) {
    f.cone_edges = edges;
    const std::vector<Contact> pair{{{0.05, 0, 0}, {-1, 0, 0}}, {{-0.05, 0, 0}, {1, 0, 0}}};
    const double pair_margin = core::evaluateForceClosure(pair, f).margin;
    ASSERT_GT(pair_margin, 0.1);
    core::ForceClosureSolver solver(f);
    for (const double jitter : {3e-11, 1e-10, 1e-9, 1e-8}) {
      for (const int n : {4, 6, 8}) {
        for (int trial = 0; trial < 50; ++trial) {
          Case c;
          c.friction = f;
          for (int i = 0; i < n; ++i) {
            Contact contact = pair[i % 2];
            contact.position += jitter * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
            c.contacts.push_back(contact);
          }
          const auto& result = solver.evaluate(c.contacts.data(), c.contacts.size());
          ASSERT_TRUE(result.solved) << edges << " edges, jitter " << jitter << ", " << n;
          ASSERT_TRUE(result.force_closure) << edges << " edges, jitter " << jitter << ", " << n;
          // The jitter moves the geometry by jitter / size: so much may the margin move too.
          ASSERT_NEAR(result.margin, pair_margin, 1e-8 + 20.0 * jitter) << jitter << ", " << n;
          checkInternalForce(c, solver.internalForce(), result.margin);
          if (HasFatalFailure()) return;
        }
      }
    }
  }
}
