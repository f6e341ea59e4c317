// The impact objective without a docking axis (planner/collocation.hpp, docs/physics.md §10): the
// squared impulse of a plastic capture |P|^2 = |K^-1 v_rel|^2 against a dense 2 x 2 inverse of the
// contact's inverse-mass matrix K, |P| >= p with equality along K's eigenvector, its gradient and
// Hessian against central differences at v_rel = 0 (the minimiser, where p's direction is
// undefined) and near it, the optimum on the window's lower speed, and Ipopt iteration budgets.
#include "planner/collocation.hpp"
#include "planner/ipopt_solver.hpp"
#include "planner/plan.hpp"
#include "problems/problem.hpp"
#include "collocation_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

using namespace symdock;
using namespace symdock::testing_fixtures;

namespace {

/// p_ref^2 (f / s_f - w T / time_limit) = |P|^2 at x.
double impulseSquare(CollocationProblem& nlp, const VecX& x) {
  const DockingProblem& p = nlp.problem();
  const CollocationOptions& o = nlp.options();
  const double p_ref = p.target.capture_speed_max * nlp.model().total_mass;
  const double f = nlp.objective(x.data()) / o.impact_objective_scale - o.impact_time_weight * x(0) / p.planning.time_limit;
  return f * p_ref * p_ref;
}

struct Terminal {
  VecX q, qd;
  Vec2 pA, v_rel;
  PlanarJacobian J;
  double Ic = 0.0;
};

Terminal terminal(const CollocationProblem& nlp, const VecX& x) {
  const SymmetricModel& model = nlp.model();
  const int N = model.N, K = nlp.numNodes();
  Terminal t;
  t.q = x.segment(nlp.qIndex(K - 1, 0), N);
  t.qd = x.segment(nlp.qdIndex(K - 1, 0), N);
  SymmetricData d(model);
  computeJacobian(model, d, t.q);
  t.pA = d.p_A;
  t.J = d.J_v;
  t.v_rel = d.J_v * t.qd - nlp.problem().target.velocity;
  t.Ic = structureInertia(model, d, nullptr);
  return t;
}

/// K = a 1 + r_perp r_perp^T / I_c at the terminal posture (dense).
Eigen::Matrix2d inverseMassMatrix(const CollocationProblem& nlp, const Terminal& t) {
  const double mT = nlp.problem().target.mass;
  const double a = 1.0 / nlp.model().total_mass + (std::isfinite(mT) ? 1.0 / mT : 0.0);
  const Vec2 rp(-t.pA.y(), t.pA.x());
  return a * Eigen::Matrix2d::Identity() + rp * rp.transpose() / t.Ic;
}

/// x with the terminal rates set so that v_rel = v (least-norm qd: J^T (J J^T)^-1 (v + v_T)).
VecX withRelativeVelocity(const CollocationProblem& nlp, VecX x, const Vec2& v) {
  const Terminal t = terminal(nlp, x);
  const Vec2 vA = v + nlp.problem().target.velocity;
  const Eigen::Matrix2d JJt = t.J * t.J.transpose();
  const VecX qd = t.J.transpose() * JJt.ldlt().solve(vA);
  x.segment(nlp.qdIndex(nlp.numNodes() - 1, 0), nlp.dimension()) = qd;
  return x;
}

DockingProblem impactProblem(const std::string& name) {
  DockingProblem p = loadProblem(problemPath(name));
  p.planning.objective = PlanningSpec::Objective::Impact;
  p.target.docking_axis.reset();
  return p;
}

}  // namespace

TEST(ImpactObjective, PlasticImpulseMatchesTheDenseInverse) {
  for (const char* name : {"matunaga_four_link", "five_link_odd", "homogeneous_12_link", "chain_41_link"}) {
    for (double mass : {std::numeric_limits<double>::infinity(), 40.0}) {
      DockingProblem p = impactProblem(name);
      p.target.velocity = Vec2(0.004, -0.002);
      p.target.mass = mass;
      CollocationOptions opt;
      opt.nodes = 5;
      CollocationProblem nlp(p, opt, straightWarmStart(p, opt.nodes));
      std::mt19937_64 rng(99);
      for (int trial = 0; trial < 5; ++trial) {
        VecX x = randomPoint(nlp, rng);
        const Terminal t = terminal(nlp, x);
        const double P2 = inverseMassMatrix(nlp, t).ldlt().solve(t.v_rel).squaredNorm();
        EXPECT_NEAR(impulseSquare(nlp, x), P2, 1e-9 * P2) << name;
        // |P| >= p = v_n / w (dynamics/contact.hpp's impulse along v_rel).
        EXPECT_GE(std::sqrt(P2), nlp.contact(x.data()).impulse * (1.0 - 1e-9)) << name;
      }
      // Along the eigenvector r_perp of K (the largest lever arm) |P| = p = s / lambda_1.
      VecX x = randomPoint(nlp, rng);
      const Terminal t0 = terminal(nlp, x);
      const Vec2 e1 = Vec2(-t0.pA.y(), t0.pA.x()).normalized();
      const double s = 0.01;
      x = withRelativeVelocity(nlp, x, s * e1);
      const Terminal t = terminal(nlp, x);
      ASSERT_NEAR((t.v_rel - s * e1).norm(), 0.0, 1e-12);
      const Eigen::Matrix2d Km = inverseMassMatrix(nlp, t);
      const double lambda1 = e1.dot(Km * e1);
      const double P = std::sqrt(impulseSquare(nlp, x));
      EXPECT_NEAR(P, s / lambda1, 1e-9 * P) << name;
      EXPECT_NEAR(nlp.contact(x.data()).impulse, P, 1e-7 * P) << name;  // v_n smoothed at 1e-6 m/s
      // Off the eigenvectors strictly larger: 45 deg between r and r_perp.
      const Vec2 e2(t0.pA.normalized());
      x = withRelativeVelocity(nlp, x, s * (e1 + e2).normalized());
      EXPECT_GT(std::sqrt(impulseSquare(nlp, x)), nlp.contact(x.data()).impulse * (1.0 + 1e-6)) << name;
    }
  }
}

// Gradient and Hessian of the objective alone (lambda = 0) against central differences, at
// v_rel = 0 and at |v_rel| = 1e-7 m/s: inside the 1e-6 m/s scale where p's direction is smoothed.
TEST(ImpactObjective, DerivativesAtAndNearRest) {
  for (const char* name : {"matunaga_four_link", "five_link_odd", "homogeneous_12_link", "chain_41_link"}) {
    DockingProblem p = impactProblem(name);
    p.target.velocity = Vec2(0.004, -0.002);
    p.target.mass = 60.0;
    CollocationOptions opt;
    opt.nodes = 4;
    CollocationProblem nlp(p, opt, straightWarmStart(p, opt.nodes));
    const int n = nlp.numVariables(), nnz = nlp.numHessianNonzeros();
    std::mt19937_64 rng(2024);
    for (double speed : {0.0, 1e-7, 3e-3}) {
      const VecX x = withRelativeVelocity(nlp, randomPoint(nlp, rng), speed * Vec2(0.6, -0.8));
      ASSERT_NEAR(terminal(nlp, x).v_rel.norm(), speed, 1e-12);
      VecX grad(n), gp(n), gm(n), values(nnz);
      nlp.objectiveGradient(x.data(), grad.data());
      const VecX lambda = VecX::Zero(nlp.numConstraints());
      const double sigma = 0.7;
      nlp.hessianValues(x.data(), sigma, lambda.data(), values.data());
      MatX H = MatX::Zero(n, n);
      for (int i = 0; i < nnz; ++i) {
        const int r = nlp.hessianRows()[static_cast<std::size_t>(i)], c = nlp.hessianCols()[static_cast<std::size_t>(i)];
        H(r, c) = H(c, r) = values(i);
      }
      double worst_g = 0.0, worst_h = 0.0;
      for (int c = 0; c < n; ++c) {
        const double h = 1e-6 * std::max(1.0, std::abs(x(c)));
        VecX xp = x, xm = x;
        xp(c) += h;
        xm(c) -= h;
        const double fd = (nlp.objective(xp.data()) - nlp.objective(xm.data())) / (2.0 * h);
        const double eg = std::abs(fd - grad(c)) / (1.0 + std::abs(grad(c)));
        worst_g = std::max(worst_g, eg);
        EXPECT_LE(eg, 1e-6) << name << " speed " << speed << " gradient col " << c;
        nlp.objectiveGradient(xp.data(), gp.data());
        nlp.objectiveGradient(xm.data(), gm.data());
        for (int r = 0; r < n; ++r) {
          const double fdh = sigma * (gp(r) - gm(r)) / (2.0 * h);
          const double eh = std::abs(fdh - H(r, c)) / (1.0 + std::abs(H(r, c)));
          worst_h = std::max(worst_h, eh);
          EXPECT_LE(eh, 2e-5) << name << " speed " << speed << " H(" << r << "," << c << ") " << H(r, c) << " fd " << fdh;
        }
      }
      std::printf("[ impact   ] %s |v_rel| = %.0e: max rel err gradient %.2e, Hessian %.2e\n", name, speed, worst_g, worst_h);
    }
  }
}

// With v_min > 0 the optimum arrives at v_min (docs/physics.md §10), and there the plastic
// impulse and p coincide (v_rel along K's eigenvector).
TEST(ImpactObjective, ArrivesAtTheLowerCaptureSpeed) {
  struct Case {
    const char* name;
    double v_min;
  };
  IpoptSolver solver;
  for (const Case c : {Case{"five_link_odd", 0.005}, Case{"matunaga_four_link", 0.01}, Case{"fold_four_link", 0.004}}) {
    DockingProblem p = impactProblem(c.name);
    p.target.capture_speed_min = c.v_min;
    CollocationOptions opt;
    CollocationProblem nlp(p, opt, straightWarmStart(p, opt.nodes));
    const OptimizationResult r = solver.solve(nlp);
    ASSERT_EQ(r.status, OptimizationStatus::Converged) << c.name << ": " << r.message;
    std::printf("[ impact   ] %s window [%.3f, %.3f] m/s: |v_rel| = %.9f m/s, p = %.6e N s, %d iterations\n", c.name,
                c.v_min, p.target.capture_speed_max, r.contact.relative_speed, r.contact.impulse, r.iterations);
    // The row is |v_rel|^2 / v_max^2 >= v_min^2 / v_max^2 (constr_viol_tol 1e-7 on the scaled square).
    EXPECT_GE(r.contact.relative_speed, c.v_min * (1.0 - 1e-6)) << c.name;
    EXPECT_LE(r.contact.relative_speed, c.v_min * (1.0 + 1e-4)) << c.name;
    EXPECT_LE(r.iterations, 80) << c.name;
  }
}

// Iteration budgets of `plan --objective impact` (the measured table is in docs/benchmarks.md;
// benchmarks/impact_iterations.sh runs every problem and seed).
TEST(ImpactObjective, PlansWithinTheIterationBudget) {
  struct Case {
    const char* name;
    std::uint64_t seed;
  };
  for (const Case c : {Case{"matunaga_four_link", 1}, Case{"matunaga_four_link", 7}, Case{"five_link_odd", 3},
                       Case{"fold_four_link", 2}, Case{"blocked_four_link", 4}, Case{"homogeneous_12_link", 1}}) {
    const DockingProblem p = loadProblem(problemPath(c.name));
    PlanOptions o;
    o.objective = PlanningSpec::Objective::Impact;
    o.sampling.seed = c.seed;
    o.compare_resolved_rate = false;
    const PlanResult r = plan(p, o);
    ASSERT_EQ(r.status, PlanStatus::Planned) << c.name << " seed " << c.seed << ": " << r.message;
    ASSERT_TRUE(r.optimization.has_value());
    std::printf("[ impact   ] plan %s seed %llu: %d iterations, |v_rel| = %.3e m/s\n", c.name,
                static_cast<unsigned long long>(c.seed), r.optimization->iterations, r.optimization->contact.relative_speed);
    EXPECT_LE(r.optimization->iterations, 80) << c.name << " seed " << c.seed;
  }
}
