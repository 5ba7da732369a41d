// MaxMinProgram against known optima and against COIN-OR CLP on random and degenerate
// programmes: the same optimum within 1e-9, at a point checked feasible.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <limits>
#include <random>
#include <vector>

#include "clp_force_closure.h"
#include "tactile_grasp_controller/core/max_min_program.h"

using tactile_grasp_controller::core::MaxMinProgram;
using Status = MaxMinProgram::Status;

namespace {

// max t s.t. t - a_i^T z <= b_i, z and t free, by CLP as the oracle. NaN when CLP proves
// nothing.
double clpMaxMin(const Eigen::MatrixXd& a, const Eigen::VectorXd& b) {
  const int rows = static_cast<int>(a.rows()), vars = static_cast<int>(a.cols());
  const double infinity = std::numeric_limits<double>::infinity();
  tgc_test::ClpProgramme programme;
  programme.a.resize(rows, vars + 1);
  programme.a << -a, Eigen::VectorXd::Ones(rows);
  programme.row_lower = Eigen::VectorXd::Constant(rows, -infinity);
  programme.row_upper = b;
  programme.col_lower = Eigen::VectorXd::Constant(vars + 1, -infinity);
  programme.col_upper = Eigen::VectorXd::Constant(vars + 1, infinity);
  programme.objective = Eigen::VectorXd::Unit(vars + 1, vars);
  const auto answer = tgc_test::clpMaximise(programme, tgc_test::ClpSettings::kOracle);
  return answer.kind == tgc_test::ClpAnswer::Kind::kOptimal
             ? answer.x(vars)
             : std::numeric_limits<double>::quiet_NaN();
}

// A dense programme: the basis is A itself, row i is 1 * a_i.
MaxMinProgram::Solution solve(MaxMinProgram& program, const Eigen::MatrixXd& a,
                              const Eigen::VectorXd& b) {
  const int rows = static_cast<int>(a.rows());
  EXPECT_TRUE(program.resize(rows, static_cast<int>(a.cols()), rows));
  program.basis() = a;
  for (int i = 0; i < rows; ++i) EXPECT_TRUE(program.setRow(i, b(i), {{i, 1.0}}));
  return program.solve();
}

}  // namespace

TEST(MaxMinProgram, FindsTheLargestLowerBoundOfTwoLines) {
  // t <= z, t <= 2 - z, t <= 5: the lines cross at z = 1, t = 1.
  MaxMinProgram program(8, 8);
  Eigen::MatrixXd a(3, 1);
  a << 1, -1, 0;
  Eigen::VectorXd b(3);
  b << 0, 2, 5;
  const auto solution = solve(program, a, b);
  ASSERT_EQ(solution.status, Status::kOptimal);
  EXPECT_NEAR(solution.value, 1.0, 1e-12);
  EXPECT_NEAR(program.argmax()(0), 1.0, 1e-12);
}

TEST(MaxMinProgram, WithoutVariablesTheAnswerIsTheSmallestOffset) {
  MaxMinProgram program(8, 8);
  Eigen::MatrixXd a(3, 0);
  Eigen::VectorXd b(3);
  b << 3, -2, 7;
  const auto solution = solve(program, a, b);
  ASSERT_EQ(solution.status, Status::kOptimal);
  EXPECT_DOUBLE_EQ(solution.value, -2.0);
}

TEST(MaxMinProgram, UnboundedWithoutAConstantRowIsAFailureNotAnAnswer) {
  MaxMinProgram program(8, 8);
  Eigen::MatrixXd a(2, 1);
  a << 1, 2;  // both rows grow with z
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2);
  EXPECT_EQ(solve(program, a, b).status, Status::kNumericalFailure);
}

TEST(MaxMinProgram, RejectsSizesBeyondItsCapacityAndNonFiniteData) {
  MaxMinProgram program(4, 4);
  EXPECT_FALSE(program.resize(5, 2, 4));
  EXPECT_FALSE(program.resize(0, 2, 4));
  EXPECT_FALSE(program.resize(3, MaxMinProgram::kMaxVariables + 1, 4));
  EXPECT_FALSE(program.resize(3, 2, 5));
  ASSERT_TRUE(program.resize(3, 2, 2));
  EXPECT_FALSE(program.setRow(0, 0.0, {{0, 1.0}, {1, 1.0}, {0, 1.0}, {1, 1.0}}));  // 4 terms
  EXPECT_EQ(program.solve().status, Status::kInvalid);
  ASSERT_TRUE(program.resize(3, 2, 2));
  EXPECT_FALSE(program.setRow(0, 0.0, {{2, 1.0}}));  // no basis row 2
  EXPECT_FALSE(program.setRow(3, 0.0, {}));          // no row 3
  EXPECT_EQ(program.solve().status, Status::kInvalid);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(program.resize(2, 1, 1));
  program.basis()(0, 0) = 1.0;
  EXPECT_FALSE(program.setRow(0, nan, {{0, 1.0}}));  // a NaN offset
  EXPECT_TRUE(program.setRow(1, 1.0, {}));
  EXPECT_EQ(program.solve().status, Status::kInvalid);
  ASSERT_TRUE(program.resize(2, 1, 1));
  EXPECT_FALSE(program.setRow(0, 0.0, {{0, nan}}));  // a NaN coefficient
  EXPECT_TRUE(program.setRow(1, 1.0, {}));
  EXPECT_EQ(program.solve().status, Status::kInvalid);
  ASSERT_TRUE(program.resize(2, 1, 1));
  program.basis()(0, 0) = std::numeric_limits<double>::infinity();  // an infinite basis
  EXPECT_TRUE(program.setRow(0, 0.0, {{0, 1.0}}));
  EXPECT_TRUE(program.setRow(1, 1.0, {}));
  EXPECT_EQ(program.solve().status, Status::kInvalid);
}

TEST(MaxMinProgram, AgreesWithClpOnRandomAndDegenerateProgrammes) {
  std::mt19937 rng(20261214);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> variables_of(1, MaxMinProgram::kMaxVariables);
  MaxMinProgram program(200, 200);
  int worst_iterations = 0;
  int degenerate = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int vars = variables_of(rng);
    const int rows = vars + 1 + std::uniform_int_distribution<int>(0, 150 - vars)(rng);
    Eigen::MatrixXd a(rows, vars);
    Eigen::VectorXd b(rows);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < vars; ++j) a(i, j) = normal(rng);
      b(i) = normal(rng);
    }
    switch (trial % 4) {
      case 1:  // every row through one point: all tight at the start (maximal degeneracy)
        b.setConstant(0.3);
        ++degenerate;
        break;
      case 2:  // duplicated rows and a few sparse ones
        for (int i = 1; i < rows; i += 3) {
          a.row(i) = a.row(i - 1);
          b(i) = b(i - 1);
        }
        for (int i = 2; i < rows; i += 5) {
          a.row(i).setZero();
          a(i, i % vars) = 1.0;
        }
        break;
      case 3:  // integer data: many exact ties in the ratio test
        a = a.array().round();
        b = b.array().round();
        break;
      default:
        break;
    }
    a.row(rows - 1).setZero();  // the constant row bounds t
    b(rows - 1) = 2.0;
    const auto solution = solve(program, a, b);
    const double reference = clpMaxMin(a, b);
    ASSERT_EQ(solution.status, Status::kOptimal) << "trial " << trial;
    ASSERT_FALSE(std::isnan(reference)) << "trial " << trial;
    ASSERT_NEAR(solution.value, reference, 1e-9) << "trial " << trial;
    // The maximiser is feasible and attains the value.
    const Eigen::VectorXd slack = (b + a * program.argmax()).array() - solution.value;
    ASSERT_GE(slack.minCoeff(), -1e-9) << "trial " << trial;
    worst_iterations = std::max(worst_iterations, solution.iterations);
  }
  EXPECT_GT(degenerate, 0);
  EXPECT_LT(worst_iterations, MaxMinProgram::kMaxIterations);
  std::printf("worst case: %d pivots\n", worst_iterations);
}

TEST(MaxMinProgram, FactoredRowsAgreeWithClpOnTheDenseProgramme) {
  // Many rows over a few basis rows, each a combination of up to three of them, as force
  // closure builds them; CLP solves the same programme written out densely.
  std::mt19937 rng(57);
  std::normal_distribution<double> normal(0.0, 1.0);
  MaxMinProgram program(120, 32);
  for (int trial = 0; trial < 1000; ++trial) {
    const int vars = std::uniform_int_distribution<int>(1, 25)(rng);
    const int basis_rows = vars + std::uniform_int_distribution<int>(1, 7)(rng);
    const int rows = std::uniform_int_distribution<int>(vars + 2, 120)(rng);
    ASSERT_TRUE(program.resize(rows, vars, basis_rows));
    Eigen::MatrixXd p(basis_rows, vars);
    for (int i = 0; i < basis_rows; ++i) {
      for (int j = 0; j < vars; ++j) p(i, j) = normal(rng);
    }
    program.basis() = p;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, vars);
    Eigen::VectorXd b(rows);
    std::uniform_int_distribution<int> basis_row(0, basis_rows - 1);
    for (int i = 0; i + 1 < rows; ++i) {
      const MaxMinProgram::Term t0{basis_row(rng), normal(rng)}, t1{basis_row(rng), normal(rng)},
          t2{basis_row(rng), normal(rng)};
      b(i) = normal(rng);
      switch (i % 3) {
        case 0:
          ASSERT_TRUE(program.setRow(i, b(i), {t0}));
          a.row(i) = t0.coefficient * p.row(t0.basis_row);
          break;
        case 1:
          ASSERT_TRUE(program.setRow(i, b(i), {t0, t1}));
          a.row(i) = t0.coefficient * p.row(t0.basis_row) + t1.coefficient * p.row(t1.basis_row);
          break;
        default:
          ASSERT_TRUE(program.setRow(i, b(i), {t0, t1, t2}));
          a.row(i) = t0.coefficient * p.row(t0.basis_row) + t1.coefficient * p.row(t1.basis_row) +
                     t2.coefficient * p.row(t2.basis_row);
      }
    }
    b(rows - 1) = 3.0;
    ASSERT_TRUE(program.setRow(rows - 1, b(rows - 1), {}));
    const auto solution = program.solve();
    const double reference = clpMaxMin(a, b);
    ASSERT_EQ(solution.status, Status::kOptimal) << "trial " << trial;
    ASSERT_FALSE(std::isnan(reference)) << "trial " << trial;
    const Eigen::VectorXd slack = (b + a * program.argmax()).array() - solution.value;
    ASSERT_GE(slack.minCoeff(), -1e-9) << "trial " << trial;
    ASSERT_NEAR(solution.value, reference, 1e-9) << "trial " << trial;
  }
}
