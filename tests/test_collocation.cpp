// Tests of the collocation transcription (planner/collocation.hpp), its Ipopt adapter
// (planner/ipopt_solver.hpp) and the trajectory types (planner/trajectory.hpp).
#include "kinematics/chain.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/collision.hpp"
#include "planner/collocation.hpp"
#include "planner/ipopt_solver.hpp"
#include "planner/bound/time_bound.hpp"
#include "planner/trajectory.hpp"
#include "problems/problem.hpp"
#include "collocation_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

using namespace symdock;
using namespace symdock::testing_fixtures;

namespace {

void printResult(const char* what, const OptimizationResult& r) {
  std::printf("[ result   ] %s: %s (%s) it=%d time=%.3f s T=%.4f s obj=%.6g viol=%.2e vn=%.4f vt=%.4f p=%.5f "
              "clear=%.4f tau=%.4f %s\n",
              what, toString(r.status), r.ipopt_status.c_str(), r.iterations, r.time, r.duration, r.objective,
              r.max_constraint_violation, r.contact.normal_speed, r.contact.tangential_speed,
              r.contact.impulse, r.min_clearance, r.peak_torque, r.message.c_str());
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Trajectory types

TEST(Trajectory, MinimumJointTimeClosedForms) {
  const double v = 0.5, a = 0.2;
  EXPECT_NEAR(minimumJointTime(1.0, v, a, 0.0), 2.0 * std::sqrt(1.0 / a), 1e-12);  // sqrt(Da) = 0.447 < v
  EXPECT_NEAR(minimumJointTime(2.0, v, a, 0.0), 2.0 / v + v / a, 1e-12);
  EXPECT_NEAR(minimumJointTime(0.1, v, a, v), std::sqrt(2.0 * 0.1 / a), 1e-12);  // free end: accelerate
  EXPECT_NEAR(minimumJointTime(3.0, v, a, v), 3.0 / v + v / (2.0 * a), 1e-12);
  EXPECT_DOUBLE_EQ(minimumJointTime(0.0, v, a, 0.0), 0.0);
  // Monotone in the allowed final speed and continuous at the regime switches.
  for (double D : {0.05, 0.3, 0.625, 1.0, 1.25, 2.0}) {
    double prev = 1e9;
    for (double vf = 0.0; vf <= v; vf += 0.05) {
      const double t = minimumJointTime(D, v, a, vf);
      EXPECT_LE(t, prev + 1e-12);
      prev = t;
    }
  }
  EXPECT_NEAR(minimumJointTime(1.25 - 1e-12, v, a, 0.0), minimumJointTime(1.25 + 1e-12, v, a, 0.0), 1e-9);
  EXPECT_THROW(minimumJointTime(-1.0, v, a, 0.0), std::invalid_argument);
}

TEST(Trajectory, CubicHermiteReproducesCubics) {
  // q(t) = 1 + 2t - 0.5 t^2 + 0.1 t^3 (one joint), knots at 0, 0.7, 2.
  auto q = [](double t) { return 1 + 2 * t - 0.5 * t * t + 0.1 * t * t * t; };
  auto v = [](double t) { return 2 - t + 0.3 * t * t; };
  auto a = [](double t) { return -1 + 0.6 * t; };
  VecX times(3);
  times << 0.0, 0.7, 2.0;
  MatX Q(1, 3), V(1, 3), A(1, 3);
  for (int k = 0; k < 3; ++k) {
    Q(0, k) = q(times(k));
    V(0, k) = v(times(k));
    A(0, k) = a(times(k));
  }
  const Trajectory traj(times, Q, V, A, Interpolation::CubicHermite);
  for (double t = 0.0; t <= 2.0; t += 0.05) {
    EXPECT_NEAR(traj.position(t)(0), q(t), 1e-12);
    EXPECT_NEAR(traj.velocity(t)(0), v(t), 1e-12);
    EXPECT_NEAR(traj.acceleration(t)(0), a(t), 1e-11);
  }
  EXPECT_DOUBLE_EQ(traj.duration(), 2.0);
  EXPECT_THROW(Trajectory(times, Q, V.leftCols(2), A, Interpolation::CubicHermite), std::invalid_argument);
}

TEST(Trajectory, PathProfileWithinLimits) {
  const VecX vmax = (VecX(3) << 0.5, 0.3, 0.4).finished();
  const VecX amax = (VecX(3) << 0.2, 0.1, 0.3).finished();
  std::vector<VecX> path = {VecX::Zero(3), (VecX(3) << 1.0, 0.2, -0.5).finished(),
                            (VecX(3) << 1.0, 0.2, -0.5).finished(),  // duplicate: skipped
                            (VecX(3) << 0.3, 1.5, 0.0).finished()};
  const PathProfile prof(path, vmax, amax);
  ASSERT_GT(prof.duration(), 0.0);
  VecX q(3), qd(3), qdd(3);
  for (double t = 0.0; t <= prof.duration(); t += prof.duration() / 500) {
    prof.evaluate(t, q, qd, qdd);
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE(std::abs(qd(j)), vmax(j) * (1 + 1e-12));
      EXPECT_LE(std::abs(qdd(j)), amax(j) * (1 + 1e-12));
    }
  }
  prof.evaluate(0.0, q, qd, qdd);
  EXPECT_LT((q - path.front()).norm(), 1e-14);
  EXPECT_LT(qd.norm(), 1e-14);
  prof.evaluate(prof.duration(), q, qd, qdd);
  EXPECT_LT((q - path.back()).norm(), 1e-12);
  EXPECT_LT(qd.norm(), 1e-12);
  const Trajectory traj = prof.sample(21);
  EXPECT_EQ(traj.numKnots(), 21);
  EXPECT_NEAR(traj.duration(), prof.duration(), 1e-12);
}

// ------------------------------------------------------------------------------------------------
// Analytic pieces

TEST(Collocation, StructureInertiaMatchesFullChain) {
  for (const char* name : {"matunaga_four_link", "five_link_odd", "homogeneous_12_link"}) {
    const DockingProblem p = loadProblem(problemPath(name));
    const SymmetricModel model = makeSymmetricModel(p.chain);
    const ChainModel sym = model.symmetricChain();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(-2.5, 2.5);
    SymmetricData data(model);
    for (int trial = 0; trial < 5; ++trial) {
      VecX q(model.N);
      for (int j = 0; j < model.N; ++j) q(j) = U(rng);
      computeJacobian(model, data, q);
      VecX grad(model.N);
      const double I = structureInertia(model, data, grad.data());
      // Independent: full-chain joint positions (CoM at the origin), link centres, sum I + m r^2.
      VecX psi(model.n_links);
      postureAngles(model, q, psi);
      Points2 pts, ctr;
      jointPositions(sym, psi, pts);
      linkCentres(sym, pts, ctr);
      double ref = 0.0;
      for (int i = 0; i < model.n_links; ++i) {
        const Link& L = sym.links[static_cast<std::size_t>(i)];
        ref += L.inertia + L.mass * ctr.col(i).squaredNorm();
      }
      EXPECT_NEAR(I, ref, 1e-12 * std::max(1.0, ref)) << name;
      // Gradient vs central differences, step 1e-6, tolerance 1e-7 relative.
      for (int k = 0; k < model.N; ++k) {
        VecX qp = q, qm = q;
        qp(k) += 1e-6;
        qm(k) -= 1e-6;
        computeJacobian(model, data, qp);
        const double Ip = structureInertia(model, data, nullptr);
        computeJacobian(model, data, qm);
        const double Im = structureInertia(model, data, nullptr);
        EXPECT_NEAR(grad(k), (Ip - Im) / 2e-6, 1e-7 * std::max(1.0, std::abs(grad(k)))) << name << " k=" << k;
      }
    }
  }
}

// ------------------------------------------------------------------------------------------------
// Whole-NLP derivatives vs central finite differences, dense, including zeros outside the pattern.

struct DerivCase {
  const char* problem;
  CollocationScheme scheme;
  PlanningSpec::Objective objective;
  bool rest;
  double max_torque = 0.0;  ///< > 0: set joints.max_torque (torque rows)
};

class CollocationDerivatives : public ::testing::TestWithParam<DerivCase> {};

TEST_P(CollocationDerivatives, JacobianAndGradientMatchFiniteDifferences) {
  const DerivCase c = GetParam();
  DockingProblem p = loadProblem(problemPath(c.problem));
  p.planning.objective = c.objective;
  p.target.velocity = Vec2(0.004, -0.002);  // moving target: exercises the T column of the position rows
  if (c.max_torque > 0.0) p.joints.max_torque = c.max_torque;
  CollocationOptions opt;
  opt.nodes = 7;
  opt.scheme = c.scheme;
  opt.terminal_rest = c.rest;
  CollocationProblem nlp(p, opt, straightWarmStart(p, opt.nodes));
  const int n = nlp.numVariables(), m = nlp.numConstraints(), nnz = nlp.numJacobianNonzeros();
  ASSERT_EQ(n, 1 + 3 * nlp.dimension() * opt.nodes);
  // The rows of the rates between the knots: one per interval and joint, Hermite-Simpson only.
  if (c.scheme == CollocationScheme::HermiteSimpson) {
    ASSERT_EQ(nlp.numRateRows(), nlp.dimension() * (opt.nodes - 1));
    ASSERT_GT(nlp.rateRowBegin(), 0);
  } else {
    ASSERT_EQ(nlp.numRateRows(), 0);
  }
  if (std::string(c.problem) == "obstacles_12_link") {
    ASSERT_GT(nlp.numActivePairs(), 0);
    ASSERT_GT(m, nlp.clearanceRowBegin());
  }
  if (p.joints.max_torque) {  // nodes and midpoints, N rows each, the last rows
    ASSERT_EQ(nlp.numTorqueRows(), (2 * opt.nodes - 1) * nlp.dimension());
    ASSERT_EQ(nlp.torqueRowBegin() + nlp.numTorqueRows(), m);
  } else {
    ASSERT_EQ(nlp.torqueRowBegin(), -1);
  }
  // The pattern has no duplicates and stays inside the matrix.
  std::set<std::pair<int, int>> seen;
  for (int i = 0; i < nnz; ++i) {
    const int r = nlp.jacobianRows()[static_cast<std::size_t>(i)], col = nlp.jacobianCols()[static_cast<std::size_t>(i)];
    ASSERT_TRUE(r >= 0 && r < m && col >= 0 && col < n);
    ASSERT_TRUE(seen.insert({r, col}).second) << "duplicate entry " << r << "," << col;
  }
  std::mt19937_64 rng(12345);
  // Central differences with step h_i = 1e-6 max(1, |x_i|). Truncation O(h^2 f''') ~ 1e-11 and
  // round-off ~ 1e-16 |g| / h ~ 1e-9 for |g| <= 10: tolerance 1e-6 (1 + |J|).
  const double rel = 1e-6, tol = 1e-6;
  for (int trial = 0; trial < 3; ++trial) {
    const VecX x = randomPoint(nlp, rng);
    VecX values(nnz);
    nlp.jacobianValues(x.data(), values.data());
    MatX J = MatX::Zero(m, n);
    Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> pattern =
        Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(m, n, false);
    for (int i = 0; i < nnz; ++i) {
      const int r = nlp.jacobianRows()[static_cast<std::size_t>(i)], col = nlp.jacobianCols()[static_cast<std::size_t>(i)];
      J(r, col) += values(i);
      pattern(r, col) = true;
    }
    VecX grad(n);
    nlp.objectiveGradient(x.data(), grad.data());
    VecX gp(m), gm(m);
    double worst = 0.0, worst_outside = 0.0, worst_grad = 0.0;
    for (int col = 0; col < n; ++col) {
      const double h = rel * std::max(1.0, std::abs(x(col)));
      VecX xp = x, xm = x;
      xp(col) += h;
      xm(col) -= h;
      nlp.constraints(xp.data(), gp.data());
      nlp.constraints(xm.data(), gm.data());
      const VecX fd = (gp - gm) / (2.0 * h);
      for (int r = 0; r < m; ++r) {
        const double err = std::abs(fd(r) - J(r, col)) / (1.0 + std::abs(J(r, col)));
        worst = std::max(worst, err);
        if (!pattern(r, col)) worst_outside = std::max(worst_outside, std::abs(fd(r)));
        EXPECT_LE(err, tol) << c.problem << " row " << r << " col " << col << " analytic " << J(r, col) << " fd " << fd(r);
      }
      const double fgd = (nlp.objective(xp.data()) - nlp.objective(xm.data())) / (2.0 * h);
      const double gerr = std::abs(fgd - grad(col)) / (1.0 + std::abs(grad(col)));
      worst_grad = std::max(worst_grad, gerr);
      EXPECT_LE(gerr, tol) << c.problem << " gradient col " << col;
    }
    EXPECT_LE(worst_outside, tol) << "nonzero derivative outside the declared sparsity";
    std::printf("[ fd       ] %s %s %s: n=%d m=%d nnz=%d max rel err J %.2e, outside pattern %.2e, grad %.2e\n",
                c.problem, toString(c.scheme), toString(c.objective), n, m, nnz, worst, worst_outside, worst_grad);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Problems, CollocationDerivatives,
    ::testing::Values(DerivCase{"matunaga_four_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false},
                      DerivCase{"matunaga_four_link", CollocationScheme::Trapezoidal, PlanningSpec::Objective::Impact, false},
                      DerivCase{"five_link_odd", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false},
                      DerivCase{"homogeneous_12_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false},
                      DerivCase{"homogeneous_12_link", CollocationScheme::Trapezoidal, PlanningSpec::Objective::Time, true},
                      DerivCase{"obstacles_12_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Impact, false},
                      DerivCase{"obstacles_12_link", CollocationScheme::Trapezoidal, PlanningSpec::Objective::Time, false},
                      DerivCase{"matunaga_four_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false, 0.3},
                      DerivCase{"homogeneous_12_link", CollocationScheme::Trapezoidal, PlanningSpec::Objective::Impact, false, 0.5},
                      DerivCase{"obstacles_12_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, true, 0.5},
                      DerivCase{"fold_four_link", CollocationScheme::HermiteSimpson, PlanningSpec::Objective::Time, false}));

// ------------------------------------------------------------------------------------------------
// Solves

namespace {
OptimizationResult solveProblem(const DockingProblem& p, IpoptSolver& solver, CollocationOptions opt = {}) {
  CollocationProblem nlp(p, opt, straightWarmStart(p, opt.nodes));
  return solver.solve(nlp);
}

void expectValidPlan(const DockingProblem& p, const OptimizationResult& r) {
  ASSERT_EQ(r.status, OptimizationStatus::Converged) << r.message;
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_LE(r.max_constraint_violation, 1e-6);
  EXPECT_LT(r.contact.position_error.norm(), 1e-6);
  EXPECT_NEAR(r.trajectory.duration(), r.duration, 1e-12);
  const TargetSpec& t = p.target;
  const double tol = 1e-6;
  if (t.docking_axis) {
    EXPECT_GE(r.contact.normal_speed, t.capture_speed_min - tol);
    EXPECT_LE(r.contact.normal_speed, t.capture_speed_max + tol);
    EXPECT_LE(r.contact.tangential_speed, t.max_tangential_speed + tol);
    EXPECT_LE(std::abs(r.contact.axis_error), t.axis_tolerance + tol);
  } else {
    // The row is |v_rel|^2 (constr_viol_tol 1e-7 on the square).
    const double v2 = r.contact.relative_speed * r.contact.relative_speed;
    EXPECT_GE(v2, t.capture_speed_min * t.capture_speed_min - 1e-7);
    EXPECT_LE(v2, t.capture_speed_max * t.capture_speed_max + 1e-7);
  }
  // Limits along the interpolated trajectory: q and qddot exactly (up to the solver tolerance);
  // qdot can exceed its node values between nodes by up to max_accel h / 4 (u from +a to -a,
  // collocation.hpp; plan() retimes); these solutions stay within a h / 16, which is asserted.
  const SymmetricModel model = makeSymmetricModel(p.chain);
  const double h = r.duration / (r.trajectory.numKnots() - 1);
  VecX q(model.N), qd(model.N), qdd(model.N);
  for (int s = 0; s <= 2000; ++s) {
    r.trajectory.evaluate(r.duration * s / 2000.0, q, qd, qdd);
    EXPECT_LE(q.maxCoeff(), p.joints.limit_max + tol);
    EXPECT_GE(q.minCoeff(), p.joints.limit_min - tol);
    EXPECT_LE(qd.cwiseAbs().maxCoeff(), p.joints.max_rate + p.joints.max_accel * h / 16.0 + tol);
    EXPECT_LE(qdd.cwiseAbs().maxCoeff(), p.joints.max_accel + 1e-5);
  }
  if (p.joints.max_torque) {
    EXPECT_LE(r.peak_torque, (1.0 - CollocationOptions{}.torque_headroom) * *p.joints.max_torque * 1.02);
  }
  // Starts at the initial posture at rest.
  r.trajectory.evaluate(0.0, q, qd, qdd);
  EXPECT_LT((q - startPosture(p)).norm(), 1e-12);
  EXPECT_LT(qd.norm(), 1e-12);
}
}  // namespace

// Closed form: with the joint-space terminal condition (rest-to-rest) only joint 1 must move by D,
// every other joint may stay: T* = 2 sqrt(D/a) (sqrt(D a) <= v) or D/v + v/a. That is the true
// optimum and equals the certified lower bound (same bang-bang argument), so both are asserted.
TEST(CollocationSolve, ClosedFormRestToRest) {
  const DockingProblem p = loadProblem(problemPath("matunaga_four_link"));
  const double v = p.joints.max_rate, a = p.joints.max_accel;
  IpoptSolver solver;
  for (const double D : {1.0, 2.0}) {  // sqrt(D a) = 0.447 < v: triangular; 2 > v^2/a = 1.25: trapezoidal
    const double T_star = std::sqrt(D * a) <= v ? 2.0 * std::sqrt(D / a) : D / v + v / a;
    CollocationOptions opt;
    opt.nodes = 41;
    VecX goal = startPosture(p);
    goal(0) += D;
    opt.terminal_posture = goal;
    opt.terminal_rest = true;
    CollocationProblem nlp(p, opt, warmStart(p, {startPosture(p), goal}, opt.nodes));
    const OptimizationResult r = solver.solve(nlp);
    printResult(("closed form D=" + std::to_string(D)).c_str(), r);
    ASSERT_EQ(r.status, OptimizationStatus::Converged) << r.message;
    DockingTimeBoundOptions bo;
    bo.terminal_posture = goal;
    bo.terminal_rest = true;
    const DockingTimeBound lb = dockingTimeBound(p, startPosture(p), bo);
    EXPECT_EQ(lb.status, DockingTimeBound::Status::Certified);
    EXPECT_NEAR(lb.value, T_star, 1e-12);
    EXPECT_NEAR(r.duration, T_star, 0.01 * T_star);
    EXPECT_GE(r.duration, lb.value * (1.0 - 1e-6));  // triangular: the rate bound is inactive
    EXPECT_LE(r.duration, 1.02 * lb.value);
    EXPECT_LT((r.trajectory.position(r.duration) - goal).norm(), 1e-8);
    EXPECT_LT(r.trajectory.velocity(r.duration).norm(), 1e-8);
  }
}

// The shipped problems with their own objectives (matunaga, homogeneous, five-link: time;
// obstacles: impact with a docking axis).
class ShippedProblem : public ::testing::TestWithParam<const char*> {};


TEST_P(ShippedProblem, ConvergesToAValidPlan) {
  const DockingProblem p = loadProblem(problemPath(GetParam()));
  IpoptSolver solver;
  CollocationOptions opt;
  // Obstacle problems: keep the pairs that come within 0.25 m along the warm start (fixed per
  // solve); the fine-resolution check of the result uses every pair.
  if (!p.obstacles.empty()) opt.pair_activation_distance = 0.25;
  const OptimizationResult r = solveProblem(p, solver, opt);
  printResult(GetParam(), r);
  expectValidPlan(p, r);
  if (p.planning.objective == PlanningSpec::Objective::Time) {
    EXPECT_NEAR(r.objective, r.duration, 1e-12);
    // The bound covers the whole goal set (every IK branch for N = 2, the branch-and-bound proof
    // over the goal manifold for N > 2): a true bound on this NLP's optimum (up to the between-node
    // rate overshoot, up to a h / 4 / v relative), certified within its box budget.
    const DockingTimeBound lb = dockingTimeBound(p, startPosture(p));
    EXPECT_EQ(lb.status, DockingTimeBound::Status::Certified) << lb.scope;
    EXPECT_GE(r.duration, lb.value * (1.0 - 2e-3));
  }
  EXPECT_GE(r.min_clearance, p.planning.clearance - 2e-3);
}

INSTANTIATE_TEST_SUITE_P(Problems, ShippedProblem,
                         ::testing::Values("matunaga_four_link", "five_link_odd", "homogeneous_12_link",
                                           "obstacles_12_link"));

// Torque limits (docs/physics.md §9): a limit of half the peak torque of the unconstrained time-optimal plan
// binds: the plan gets slower, the symmetric chain's true-dynamics torques (all joints) stay within
// the bound tau_max = (1 - headroom) limit at every node and midpoint to the solver tolerance, and
// within torque_tolerance between.
TEST(CollocationSolve, TorqueLimitBindsAndHolds) {
  DockingProblem p = loadProblem(problemPath("matunaga_four_link"));
  ASSERT_FALSE(p.joints.max_torque.has_value());
  IpoptSolver solver;
  const OptimizationResult unlimited = solveProblem(p, solver);
  printResult("matunaga_four_link no torque limit", unlimited);
  ASSERT_EQ(unlimited.status, OptimizationStatus::Converged) << unlimited.message;
  ASSERT_GT(unlimited.peak_torque, 0.0);
  const double limit = 0.5 * unlimited.peak_torque;
  p.joints.max_torque = limit;
  const OptimizationResult r = solveProblem(p, solver);
  printResult("matunaga_four_link half the torque", r);
  expectValidPlan(p, r);
  EXPECT_GT(r.duration, 1.01 * unlimited.duration);
  EXPECT_GE(r.duration, dockingTimeBound(p, startPosture(p)).value);  // the bound ignores torque: still a bound
  const double bound = (1.0 - CollocationOptions{}.torque_headroom) * limit;
  EXPECT_LE(r.peak_torque, 1.02 * bound);
  EXPECT_GT(r.peak_torque, 0.9 * bound);  // the bound is active
  const SymmetricDynamics dyn(makeSymmetricModel(p.chain));
  SymmetricDynamicsData data(dyn);
  const int N = dyn.N, K = r.trajectory.numKnots();
  VecX q(N), qd(N), qdd(N), tau(N);
  for (int k = 0; k < K; ++k) {
    r.trajectory.evaluate(r.trajectory.times()(k), q, qd, qdd);
    symmetricTorques(dyn, data, q, qd, qdd, tau);
    EXPECT_LE(data.tau_full.cwiseAbs().maxCoeff(), bound * (1.0 + 1e-6)) << "node " << k;
  }
}

TEST(CollocationSolve, ImpactObjectiveLowersTheImpulse) {
  // five_link_odd: capture window [0.005, 0.03] m/s on |v_rel| (no docking axis).
  DockingProblem p = loadProblem(problemPath("five_link_odd"));
  IpoptSolver solver;
  p.planning.objective = PlanningSpec::Objective::Time;
  const OptimizationResult rt = solveProblem(p, solver);
  p.planning.objective = PlanningSpec::Objective::Impact;
  const OptimizationResult ri = solveProblem(p, solver);
  printResult("five_link_odd time", rt);
  printResult("five_link_odd impact", ri);
  expectValidPlan(p, rt);
  expectValidPlan(p, ri);
  EXPECT_NEAR(ri.objective, ri.contact.impulse, 1e-15);
  EXPECT_LT(ri.contact.impulse, 0.9 * rt.contact.impulse);
  EXPECT_GE(ri.duration, rt.duration - 1e-6);  // the time-minimal plan is not slower
  // Impulse model check at the contact posture: p = v_n / (1/M + d^2/I_c) (infinite target mass).
  const SymmetricModel model = makeSymmetricModel(p.chain);
  EXPECT_NEAR(ri.contact.effective_inverse_mass,
              1.0 / model.total_mass + ri.contact.lever_arm * ri.contact.lever_arm / ri.contact.inertia, 1e-12);
  EXPECT_NEAR(ri.contact.impulse, ri.contact.normal_speed / ri.contact.effective_inverse_mass, 1e-12);
  // The collocation's differentiable contact is the one contact model (dynamics/contact.hpp) on the
  // symmetric chain at the terminal posture and end A velocity (the returned trajectory's terminal
  // knot agrees with the solver's point to ~1e-8 relative).
  const double T = ri.trajectory.duration();
  VecX q(model.N), qd(model.N), qdd(model.N);
  ri.trajectory.evaluate(T, q, qd, qdd);
  SymmetricData sd(model);
  computeJacobian(model, sd, q);
  Points2 P(2, model.n_links + 1);
  fullChainPoints(model, q, P);
  const ContactState c = contactState(model.symmetricChain(), p.target, P, sd.J_v * qd);
  EXPECT_NEAR(c.normal_speed, ri.contact.normal_speed, 1e-6 * ri.contact.normal_speed);
  EXPECT_NEAR(c.inertia, ri.contact.inertia, 1e-6 * ri.contact.inertia);
  EXPECT_NEAR(c.lever_arm, ri.contact.lever_arm, 1e-6 * ri.contact.lever_arm);
  EXPECT_NEAR(c.impulse, ri.contact.impulse, 1e-6 * ri.contact.impulse);
}

TEST(CollocationSolve, CollisionFreeAtFineResolution) {
  const DockingProblem p = loadProblem(problemPath("obstacles_12_link"));
  IpoptSolver solver;
  CollocationOptions opt;
  opt.pair_activation_distance = 0.25;
  CollocationProblem nlp(p, opt, straightWarmStart(p, opt.nodes));
  const CollisionModel cm(p);
  EXPECT_GT(nlp.numActivePairs(), 0);
  EXPECT_LT(nlp.numActivePairs(), cm.numPairs());
  const OptimizationResult r = solver.solve(nlp);
  printResult("obstacles_12_link selected pairs", r);
  expectValidPlan(p, r);
  // Independent fine check on a uniform grid of 3000 samples, every pair.
  CollisionData data(cm);
  double lowest = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= 3000; ++s) lowest = std::min(lowest, postureClearance(cm, data, r.trajectory.position(r.duration * s / 3000.0)));
  std::printf("[ clear    ] obstacles_12_link: min clearance %.5f m (required %.3f), reported %.5f\n", lowest,
              p.planning.clearance, r.min_clearance);
  EXPECT_GT(lowest, 0.0);
  EXPECT_GE(lowest, p.planning.clearance - 2e-3);
  EXPECT_NEAR(lowest, r.min_clearance, 2e-3);
}

TEST(CollocationSolve, Deterministic) {
  const DockingProblem p = loadProblem(problemPath("matunaga_four_link"));
  IpoptSolver a, b;
  const OptimizationResult r1 = solveProblem(p, a);
  const OptimizationResult r2 = solveProblem(p, a);  // the same (reused) application
  const OptimizationResult r3 = solveProblem(p, b);  // a fresh one
  ASSERT_EQ(r1.status, OptimizationStatus::Converged);
  EXPECT_EQ(a.solves(), 2);
  for (const OptimizationResult* r : {&r2, &r3}) {
    EXPECT_EQ(r->status, r1.status);
    EXPECT_EQ(r->iterations, r1.iterations);
    EXPECT_EQ(r->duration, r1.duration);
    EXPECT_EQ(r->objective, r1.objective);
    EXPECT_TRUE(r->trajectory.knotPositions() == r1.trajectory.knotPositions());
    EXPECT_TRUE(r->trajectory.knotVelocities() == r1.trajectory.knotVelocities());
    EXPECT_TRUE(r->trajectory.knotAccelerations() == r1.trajectory.knotAccelerations());
  }
}

// The fill-reducing ordering of the KKT factorization changes only the rounding of each step: the
// same iterations and T to 1e-9 with SCOTCH (the default), PORD and AMD, on a time and an impact
// problem (docs/physics.md §10 "Solver"). The first solver has set SCOTCH to one thread.
TEST(CollocationSolve, KktOrderingsAgree) {
  for (const char* name : {"matunaga_four_link", "five_link_odd"}) {
    DockingProblem p = loadProblem(problemPath(name));
    if (std::string(name) == "five_link_odd") p.planning.objective = PlanningSpec::Objective::Impact;
    IpoptSolver scotch;
    ASSERT_EQ(scotch.options().mumps_pivot_order, 3);
    ASSERT_NE(std::getenv("SCOTCH_PTHREAD_NUMBER"), nullptr);
    const OptimizationResult ref = solveProblem(p, scotch);
    ASSERT_EQ(ref.status, OptimizationStatus::Converged) << name;
    for (const int order : {4, 0}) {
      IpoptOptions io;
      io.mumps_pivot_order = order;
      IpoptSolver other(io);
      const OptimizationResult r = solveProblem(p, other);
      ASSERT_EQ(r.status, OptimizationStatus::Converged) << name << " order " << order;
      EXPECT_EQ(r.iterations, ref.iterations) << name << " order " << order;
      EXPECT_NEAR(r.duration, ref.duration, 1e-9 * ref.duration) << name << " order " << order;
    }
  }
}

TEST(CollocationSolve, InfeasibleCaptureWindowIsNotAPlan) {
  DockingProblem p = loadProblem(problemPath("matunaga_four_link"));
  p.target.capture_speed_min = 5.0;  // far beyond |J_v| max_rate
  p.target.capture_speed_max = 6.0;
  IpoptOptions io;
  io.max_iter = 300;
  IpoptSolver solver(io);
  const OptimizationResult r = solveProblem(p, solver);
  printResult("infeasible window", r);
  EXPECT_NE(r.status, OptimizationStatus::Converged);
  EXPECT_TRUE(r.trajectory.empty());
  EXPECT_FALSE(r.ipopt_status.empty());
  EXPECT_GT(r.max_constraint_violation, 1e-3);
  // The solver object stays usable after a failure.
  const OptimizationResult ok = solveProblem(loadProblem(problemPath("matunaga_four_link")), solver);
  EXPECT_EQ(ok.status, OptimizationStatus::Converged);
}

TEST(CollocationSolve, IterationLimitIsReported) {
  const DockingProblem p = loadProblem(problemPath("matunaga_four_link"));
  IpoptOptions io;
  io.max_iter = 2;
  IpoptSolver solver(io);
  const OptimizationResult r = solveProblem(p, solver);
  EXPECT_EQ(r.status, OptimizationStatus::IterationLimit);
  EXPECT_EQ(r.ipopt_status, "Maximum_Iterations_Exceeded");
  EXPECT_TRUE(r.trajectory.empty());
}

// The L-BFGS option: its memory length does not change the answer; iteration counts printed.
TEST(CollocationSolve, HessianMemory) {
  for (const char* name : {"matunaga_four_link", "obstacles_12_link"}) {
    DockingProblem p = loadProblem(problemPath(name));
    p.planning.objective = PlanningSpec::Objective::Time;
    double T6 = 0.0;
    for (int hist : {6, 20}) {
      IpoptOptions io;
      io.exact_hessian = false;
      io.lbfgs_history = hist;
      IpoptSolver solver(io);
      const OptimizationResult r = solveProblem(p, solver);
      printResult((std::string(name) + " L-BFGS history " + std::to_string(hist)).c_str(), r);
      ASSERT_EQ(r.status, OptimizationStatus::Converged);
      if (hist == 6) T6 = r.duration;
      else EXPECT_NEAR(r.duration, T6, 1e-5 * T6);
    }
  }
}

TEST(CollocationSolve, SchemesAgree) {
  const DockingProblem p = loadProblem(problemPath("matunaga_four_link"));
  IpoptSolver solver;
  CollocationOptions hs, tr;
  tr.scheme = CollocationScheme::Trapezoidal;
  const OptimizationResult a = solveProblem(p, solver, hs), b = solveProblem(p, solver, tr);
  printResult("hermite-simpson", a);
  printResult("trapezoidal", b);
  expectValidPlan(p, a);
  ASSERT_EQ(b.status, OptimizationStatus::Converged);
  EXPECT_NEAR(a.duration, b.duration, 0.02 * a.duration);
  // Independent re-integration of the double integrator with the Hermite-Simpson controls
  // (piecewise-linear u): the knots must be reproduced (the scheme is exact for this dynamics).
  const Trajectory& t = a.trajectory;
  const int K = t.numKnots();
  VecX q = t.knotPositions().col(0), v = t.knotVelocities().col(0);
  for (int k = 0; k + 1 < K; ++k) {
    const double h = t.times()(k + 1) - t.times()(k);
    const VecX u0 = t.knotAccelerations().col(k), u1 = t.knotAccelerations().col(k + 1);
    q += h * v + h * h / 6.0 * (2.0 * u0 + u1);
    v += 0.5 * h * (u0 + u1);
  }
  EXPECT_LT((q - t.knotPositions().col(K - 1)).norm(), 1e-6);
  EXPECT_LT((v - t.knotVelocities().col(K - 1)).norm(), 1e-6);
}

TEST(Collocation, RejectsInvalidOptions) {
  const DockingProblem p = loadProblem(problemPath("matunaga_four_link"));
  CollocationOptions opt;
  opt.nodes = 2;
  EXPECT_THROW(CollocationProblem(p, opt, straightWarmStart(p, 5)), std::invalid_argument);
  opt.nodes = 11;
  opt.terminal_posture = VecX::Zero(3);
  EXPECT_THROW(CollocationProblem(p, opt, straightWarmStart(p, 5)), std::invalid_argument);
}
