// The Lagrangian Hessian of the collocation transcription (planner/collocation_hessian.cpp) against
// central differences of the analytic first derivatives (jacobianValues, objectiveGradient):
//   H(:, c) ~ (grad L(x + h e_c) - grad L(x - h e_c)) / 2h,  grad L = sigma grad f + J^T lambda,
// dense, including the zeros outside the declared structure, at random points and multipliers, for
// every chain size the suite uses (N = 2, 2 odd, 6, 20, 50), both schemes, both objectives, clearance
// (self pairs and obstacles) and torque rows. Then solves with the exact Hessian against L-BFGS.
#include "planner/collocation.hpp"
#include "planner/ipopt_solver.hpp"
#include "problems/problem.hpp"
#include "collocation_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <utility>

using namespace symdock;
using namespace symdock::testing_fixtures;

namespace {

struct HessCase {
  const char* problem;
  CollocationScheme scheme;
  PlanningSpec::Objective objective;
  bool rest;
  double max_torque = 0.0;  ///< > 0: joints.max_torque (torque rows)
  int nodes = 7;
  bool no_axis = false;     ///< drop the docking axis (the |v_rel|^2 speed row)
  bool clearance_curvature = true;  ///< CollocationOptions::clearance_curvature
};

class CollocationHessian : public ::testing::TestWithParam<HessCase> {};

/// grad L = sigma grad f + J^T lambda at x.
VecX lagrangianGradient(CollocationProblem& nlp, const VecX& x, double sigma, const VecX& lambda, VecX& jac) {
  const int n = nlp.numVariables();
  VecX g(n);
  nlp.objectiveGradient(x.data(), g.data());
  g *= sigma;
  nlp.jacobianValues(x.data(), jac.data());
  const auto& rows = nlp.jacobianRows();
  const auto& cols = nlp.jacobianCols();
  for (std::size_t i = 0; i < rows.size(); ++i) g(cols[i]) += lambda(rows[i]) * jac(static_cast<Eigen::Index>(i));
  return g;
}

}  // namespace

TEST_P(CollocationHessian, MatchesDifferencesOfTheFirstDerivatives) {
  const HessCase c = GetParam();
  DockingProblem p = loadProblem(problemPath(c.problem));
  p.planning.objective = c.objective;
  p.target.velocity = Vec2(0.004, -0.002);
  if (c.max_torque > 0.0) p.joints.max_torque = c.max_torque;
  if (c.no_axis) p.target.docking_axis.reset();
  CollocationOptions opt;
  opt.nodes = c.nodes;
  opt.scheme = c.scheme;
  opt.terminal_rest = c.rest;
  opt.clearance_curvature = c.clearance_curvature;
  CollocationProblem nlp(p, opt, straightWarmStart(p, opt.nodes));
  const int n = nlp.numVariables(), m = nlp.numConstraints();
  const int clear_begin = nlp.clearanceRowBegin();
  const int clear_end = nlp.rateRowBegin() >= 0 ? nlp.rateRowBegin() : nlp.torqueRowBegin() >= 0 ? nlp.torqueRowBegin() : m;
  const int nnz = nlp.numHessianNonzeros();
  // Lower triangle, each entry once, inside the matrix.
  std::set<std::pair<int, int>> seen;
  for (int i = 0; i < nnz; ++i) {
    const int r = nlp.hessianRows()[static_cast<std::size_t>(i)], col = nlp.hessianCols()[static_cast<std::size_t>(i)];
    ASSERT_TRUE(r >= col && col >= 0 && r < n) << r << "," << col;
    ASSERT_TRUE(seen.insert({r, col}).second) << "duplicate entry " << r << "," << col;
  }
  std::mt19937_64 rng(777);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.5, 2.0);
  VecX jac(nlp.numJacobianNonzeros());
  for (int trial = 0; trial < 2; ++trial) {
    const VecX x = randomPoint(nlp, rng);
    VecX lambda(m);
    for (int r = 0; r < m; ++r) lambda(r) = gauss(rng);
    // Without the clearance curvature the Hessian is that of the Lagrangian with the clearance
    // rows' multipliers at zero: compare against exactly that.
    if (!c.clearance_curvature) {
      for (int r = clear_begin; r < clear_end; ++r) lambda(r) = 0.0;
    }
    const double sigma = U(rng);
    VecX values(nnz);
    nlp.hessianValues(x.data(), sigma, lambda.data(), values.data());
    MatX H = MatX::Zero(n, n);
    Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> pattern =
        Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(n, n, false);
    for (int i = 0; i < nnz; ++i) {
      const int r = nlp.hessianRows()[static_cast<std::size_t>(i)], col = nlp.hessianCols()[static_cast<std::size_t>(i)];
      H(r, col) = H(col, r) = values(i);
      pattern(r, col) = pattern(col, r) = true;
    }
    // Outer differences of exact first derivatives, step 1e-5 max(1, |x|): truncation ~1e-10 and
    // rounding ~eps |grad L| / step (the chain_41_link impact case's gradient is large enough that
    // a 1e-6 step left ~2e-5 of rounding noise; at 1e-5 every case is below 3e-6); the Hessian's
    // own differenced parts (clearance, torque, impact) are ~1e-10. Tolerance 2e-5.
    const double tol = 2e-5;
    double worst = 0.0, worst_outside = 0.0;
    for (int col = 0; col < n; ++col) {
      const double h = 1e-5 * std::max(1.0, std::abs(x(col)));
      VecX xp = x, xm = x;
      xp(col) += h;
      xm(col) -= h;
      const VecX fd = (lagrangianGradient(nlp, xp, sigma, lambda, jac) - lagrangianGradient(nlp, xm, sigma, lambda, jac)) /
                      (2.0 * h);
      for (int r = 0; r < n; ++r) {
        const double err = std::abs(fd(r) - H(r, col)) / (1.0 + std::abs(H(r, col)));
        worst = std::max(worst, err);
        if (!pattern(r, col)) worst_outside = std::max(worst_outside, std::abs(fd(r)));
        EXPECT_LE(err, tol) << c.problem << " H(" << r << "," << col << ") analytic " << H(r, col) << " fd " << fd(r);
      }
    }
    EXPECT_LE(worst_outside, tol) << "nonzero second derivative outside the declared structure";
    std::printf("[ hessian  ] %s %s %s%s%s%s N=%d K=%d: n=%d nnz(H)=%d max rel err %.2e, outside %.2e\n", c.problem,
                toString(c.scheme), toString(c.objective), c.max_torque > 0 ? " torque" : "", c.no_axis ? " no-axis" : "",
                c.clearance_curvature ? "" : " (no clearance curvature)", nlp.dimension(), c.nodes, n, nnz, worst, worst_outside);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Problems, CollocationHessian,
    ::testing::Values(
        HessCase{"matunaga_four_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false},
        HessCase{"matunaga_four_link", CollocationScheme::Trapezoidal, PlanningSpec::Objective::Impact, false},
        HessCase{"matunaga_four_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false, 0.0, 7, true},
        HessCase{"five_link_odd", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false},
        HessCase{"fold_four_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false, 0.0, 7, true},
        HessCase{"homogeneous_12_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false},
        HessCase{"homogeneous_12_link", CollocationScheme::Trapezoidal, PlanningSpec::Objective::Time, true},
        HessCase{"obstacles_12_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false},
        HessCase{"obstacles_12_link", CollocationScheme::Trapezoidal, PlanningSpec::Objective::Time, false},
        HessCase{"matunaga_four_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false, 0.3},
        HessCase{"homogeneous_12_link", CollocationScheme::Trapezoidal, PlanningSpec::Objective::Impact, false, 0.5},
        HessCase{"obstacles_12_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, true, 0.5},
        HessCase{"chain_41_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false, 0.0, 4},
        HessCase{"chain_41_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false, 0.0, 4, true},
        // The default: no clearance curvature (obstacle and self pairs present).
        HessCase{"obstacles_12_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false, 0.5, 7, false, false},
        HessCase{"chain_41_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false, 0.0, 4, true, false},
        HessCase{"chain_101_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false, 0.0, 3, false, false},
        HessCase{"fold_four_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false, 0.0, 7, true, true}));

// The exact Hessian and L-BFGS solve the same NLP from the same warm start. It is nonconvex: the
// exact Hessian may find a different local optimum, and on these problems it is never a worse one
// (measured: matunaga_four_link impact 0.000137 vs L-BFGS 0.000301, every other case equal).
TEST(CollocationHessianSolve, ExactAndLimitedMemoryAgree) {
  for (const char* name : {"matunaga_four_link", "five_link_odd", "obstacles_12_link"}) {
    for (auto objective : {PlanningSpec::Objective::Time, PlanningSpec::Objective::Impact}) {
      DockingProblem p = loadProblem(problemPath(name));
      p.planning.objective = objective;
      CollocationOptions opt;
      double f[2] = {0.0, 0.0};
      int it[2] = {0, 0};
      for (int exact = 0; exact < 2; ++exact) {
        IpoptOptions io;
        io.exact_hessian = exact == 1;
        IpoptSolver solver(io);
        CollocationProblem nlp(p, opt, straightWarmStart(p, opt.nodes));
        const OptimizationResult r = solver.solve(nlp);
        ASSERT_EQ(r.status, OptimizationStatus::Converged) << name << " exact=" << exact << ": " << r.message;
        f[exact] = r.objective;
        it[exact] = r.iterations;
      }
      std::printf("[ hessian  ] %s %s: objective L-BFGS %.6f (%d it), exact %.6f (%d it)\n", name, toString(objective),
                  f[0], it[0], f[1], it[1]);
      EXPECT_LE(f[1], f[0] + 5e-3 * std::abs(f[0]) + 1e-9) << name;
    }
  }
}
