// Tests of planner/bound/lower_bound: the certified Chebyshev distance to the goal set and the time bound.
// N = 1 and N = 2 against their finite goal sets (closed form / every IK branch), random N = 3..6
// chains against many IK solutions (soundness) and the gap, the shipped problems, the axis
// constraint, moving targets, empty goal sets. The contact bound (terminal rates): the double-
// integrator reachable sets against sampled bang-bang trajectories, every box bound against the
// arrival time of a goal posture inside it, the bound against the time-optimal NLP (shipped problems
// and random chains) and against the distance bound. No timing asserts (timings are printed only).
#include "planner/bound/lower_bound.hpp"
#include "planner/bound/time_bound.hpp"

#include "chains.hpp"
#include "planner/collocation.hpp"
#include "planner/ipopt_solver.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/trajectory.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace symdock;
namespace tc = symdock::testing;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
const double kLimit = 170.0 * kDegToRad;

std::string problemPath(const std::string& name) { return std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml"; }

double uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

VecX randomPosture(std::mt19937_64& rng, int N, double lo, double hi) {
  VecX q(N);
  for (int k = 0; k < N; ++k) q(k) = uniform(rng, lo, hi);
  return q;
}

double infDistance(const VecX& a, const VecX& b) { return (a - b).cwiseAbs().maxCoeff(); }

GoalSet boxGoal(int N, const Vec2& target, double lo = -kLimit, double hi = kLimit) {
  GoalSet g;
  g.lower = VecX::Constant(N, lo);
  g.upper = VecX::Constant(N, hi);
  g.position = target;
  return g;
}

/// The witness is a goal posture at distance `upper`.
void expectWitness(const SymmetricModel& model, const VecX& q0, const GoalSet& g, const ChebyshevBound& b) {
  ASSERT_EQ(b.witness.size(), model.N);
  EXPECT_NEAR(infDistance(b.witness, q0), b.upper, 1e-15);
  EXPECT_LT((endA(model, b.witness) - g.position).norm(), 1e-9);
  for (int k = 0; k < model.N; ++k) {
    EXPECT_GE(b.witness(k), g.lower(k));
    EXPECT_LE(b.witness(k), g.upper(k));
  }
  if (g.axis) {
    const double phi1 = model.c.dot(b.witness);
    EXPECT_GE(std::cos(phi1 - *g.axis), std::cos(g.axis_tolerance) - 1e-12);
  }
}

struct Loaded {
  DockingProblem problem;
  SymmetricModel model;
  VecX q0;
};

Loaded loadShipped(const std::string& name) {
  Loaded L{loadProblem(problemPath(name)), {}, {}};
  L.model = makeSymmetricModel(L.problem.chain);
  L.q0 = VecX::Zero(L.model.N);
  symmetricJoints(L.model.n_links, L.problem.initial.joints, L.q0);
  return L;
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// N = 1 (n = 2 even, n = 3 odd): the goal set is the finite set q_t + k P inside the limits.
TEST(ChebyshevBound, OneJointClosedForm) {
  std::mt19937_64 rng(11);
  for (int n : {2, 3}) {
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, tc::Dist::Random, 5));
    ASSERT_EQ(model.N, 1);
    const double P = 2.0 * kPi / model.c(0);
    for (int trial = 0; trial < 20; ++trial) {
      const double lim = 3.0 * kPi;  // wide limits: several period copies of the goal
      VecX q0(1), qt(1);
      q0(0) = uniform(rng, -lim, lim);
      qt(0) = uniform(rng, -kPi, kPi);
      const GoalSet g = boxGoal(1, endA(model, qt), -lim, lim);
      double exact = kInf;
      for (int k = -4; k <= 4; ++k) {
        const double q = qt(0) + k * P;
        if (q >= -lim && q <= lim) exact = std::min(exact, std::abs(q - q0(0)));
      }
      const ChebyshevBound b = goalChebyshevDistance(model, q0, g);
      SCOPED_TRACE("n = " + std::to_string(n) + " trial " + std::to_string(trial) + ": " + b.message);
      EXPECT_TRUE(b.certified);
      EXPECT_LE(b.lower, exact + 1e-9);
      EXPECT_GE(b.upper, exact - 1e-9);
      EXPECT_GE(b.lower, (1.0 - 0.005) * b.upper - 1e-9);
      expectWitness(model, q0, g, b);
    }
    // A point off the one-dimensional curve: no goal posture at all.
    VecX q0 = VecX::Zero(1), qt = VecX::Constant(1, 0.7);
    const GoalSet g = boxGoal(1, endA(model, qt) + Vec2(0.0, 1e-3));
    const ChebyshevBound b = goalChebyshevDistance(model, q0, g);
    EXPECT_TRUE(b.certified) << b.message;
    EXPECT_TRUE(b.empty);
    EXPECT_EQ(b.lower, kInf);
  }
}

// N = 2: the exact distance is the minimum over every IK branch inside the limits.
TEST(ChebyshevBound, TwoJointsAgainstEveryBranch) {
  std::mt19937_64 rng(21);
  int compared = 0;
  for (int n : {4, 5}) {
    for (auto dist : {tc::Dist::Table1, tc::Dist::Random, tc::Dist::Homogeneous}) {
      const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, dist, 7));
      ASSERT_EQ(model.N, 2);
      for (int trial = 0; trial < 15; ++trial) {
        const VecX q0 = randomPosture(rng, 2, -kLimit, kLimit);
        const GoalSet g = boxGoal(2, endA(model, randomPosture(rng, 2, -kLimit, kLimit)));
        IkOptions ik;
        ik.lower = g.lower;
        ik.upper = g.upper;
        ik.seed = q0;
        const std::vector<VecX> branches = inverseKinematicsBranches(model, g.position, ik);
        ASSERT_FALSE(branches.empty());
        double exact = kInf;
        for (const VecX& q : branches) exact = std::min(exact, infDistance(q, q0));
        const ChebyshevBound b = goalChebyshevDistance(model, q0, g);
        SCOPED_TRACE(std::string(tc::distName(dist)) + " n = " + std::to_string(n) + " trial " +
                     std::to_string(trial) + ": " + b.message);
        EXPECT_TRUE(b.certified);
        EXPECT_LE(b.lower, exact + 1e-9);
        EXPECT_GE(b.upper, exact - 1e-9);
        EXPECT_GE(b.lower, (1.0 - 0.005) * b.upper - 1e-9);
        expectWitness(model, q0, g, b);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 90);
}

// N = 3..6 random chains and reachable targets: the proven lower bound never exceeds the distance
// of any IK solution found from many random seeds, and the gap target is met.
TEST(ChebyshevBound, RandomChainsSoundAndTight) {
  std::mt19937_64 rng(31);
  for (int N = 3; N <= 6; ++N) {
    for (int n : {2 * N, 2 * N + 1}) {
      const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, tc::Dist::Random, 100 + n));
      for (int trial = 0; trial < 3; ++trial) {
        const VecX q0 = randomPosture(rng, N, -2.0, 2.0);
        const GoalSet g = boxGoal(N, endA(model, randomPosture(rng, N, -2.5, 2.5)));
        const ChebyshevBound b = goalChebyshevDistance(model, q0, g);
        SCOPED_TRACE("n = " + std::to_string(n) + " trial " + std::to_string(trial) + ": " + b.message);
        EXPECT_TRUE(b.certified);
        EXPECT_GE(b.lower, (1.0 - 0.005) * b.upper - 1e-12);
        expectWitness(model, q0, g, b);
        IkOptions ik;
        ik.lower = g.lower;
        ik.upper = g.upper;
        ik.restarts = 0;
        int solutions = 0;
        for (int s = 0; s < 150; ++s) {
          ik.seed = s == 0 ? q0 : randomPosture(rng, N, -kLimit, kLimit);
          ik.rng_seed = static_cast<std::uint64_t>(s + 1);
          const IkResult r = inverseKinematics(model, g.position, ik);
          if (!r.success) continue;
          ++solutions;
          EXPECT_LE(b.lower, infDistance(r.q, q0) + 1e-9);
        }
        EXPECT_GT(solutions, 10);
      }
    }
  }
}

// The shipped homogeneous 12-link problem (N = 6): certified within 0.5 %; the time bound follows.
TEST(ChebyshevBound, Homogeneous12Link) {
  const Loaded L = loadShipped("homogeneous_12_link");
  ASSERT_EQ(L.model.N, 6);
  const GoalSet g = dockingGoalSet(L.problem);
  const auto t0 = std::chrono::steady_clock::now();
  const ChebyshevBound b = goalChebyshevDistance(L.model, L.q0, g);
  std::printf("[homogeneous_12_link] N = 6: d in [%.6f, %.6f] rad, gap %.3f %%, %zu boxes, %d trials, %d projections, %.3f s\n",
              b.lower, b.upper, 100.0 * (1.0 - b.lower / b.upper), b.boxes, b.trials, b.projections, seconds(t0));
  EXPECT_TRUE(b.certified) << b.message;
  EXPECT_GE(b.lower, (1.0 - 0.005) * b.upper - 1e-12);
  expectWitness(L.model, L.q0, g, b);
  const JointSpec& js = L.problem.joints;
  const GoalSetTimeBound T = goalSetTimeBound(L.model, L.q0, g, js.max_rate, js.max_accel, js.max_rate);
  EXPECT_TRUE(T.certified);
  EXPECT_EQ(T.iterations, 1);
  EXPECT_DOUBLE_EQ(T.time, minimumJointTime(T.distance.lower, js.max_rate, js.max_accel, js.max_rate));
  EXPECT_GT(T.time, 0.0);
  std::printf("[homogeneous_12_link] T >= %.4f s\n", T.time);
}

// The docking axis only removes goal postures: the bound with it is at least the one without.
TEST(ChebyshevBound, AxisConstraintRaisesTheBound) {
  const Loaded L = loadShipped("homogeneous_12_link");
  GoalSet g = dockingGoalSet(L.problem);
  g.axis.reset();
  const ChebyshevBound free = goalChebyshevDistance(L.model, L.q0, g);
  ASSERT_TRUE(free.certified) << free.message;
  const double phi1 = L.model.c.dot(free.witness);
  std::mt19937_64 rng(41);
  for (double offset : {0.0, 0.6, -1.2, 2.5}) {
    GoalSet ga = g;
    ga.axis = phi1 + offset;
    ga.axis_tolerance = 5.0 * kDegToRad;
    const ChebyshevBound b = goalChebyshevDistance(L.model, L.q0, ga);
    SCOPED_TRACE("axis offset " + std::to_string(offset) + ": " + b.message);
    EXPECT_TRUE(b.certified);
    EXPECT_GE(b.lower, (1.0 - 0.005) * free.lower);
    EXPECT_GE(b.upper, free.lower);
    if (offset != 0.0) {
      EXPECT_GT(b.lower, free.upper);  // the free optimum violates this axis
    }
    if (!b.empty) expectWitness(L.model, L.q0, ga, b);  // offset -1.2: no posture reaches the target so
  }
  // Random N = 4 chain, axis anywhere.
  const SymmetricModel model = makeSymmetricModel(tc::makeChain(8, tc::Dist::Random, 3));
  for (int trial = 0; trial < 6; ++trial) {
    const VecX q0 = randomPosture(rng, 4, -2.0, 2.0);
    const VecX qt = randomPosture(rng, 4, -2.5, 2.5);
    GoalSet gf = boxGoal(4, endA(model, qt));
    GoalSet ga = gf;
    ga.axis = model.c.dot(qt) + uniform(rng, -2.0, 2.0);  // reachable: qt itself may or may not fit
    ga.axis_tolerance = 0.1;
    const ChebyshevBound bf = goalChebyshevDistance(model, q0, gf), ba = goalChebyshevDistance(model, q0, ga);
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + bf.message + " / " + ba.message);
    EXPECT_TRUE(bf.certified);
    EXPECT_TRUE(ba.certified);
    EXPECT_GE(ba.lower, (1.0 - 0.005) * bf.lower);
    EXPECT_GE(ba.upper, bf.lower);
    if (!ba.empty) expectWitness(model, q0, ga, ba);
  }
}

// Soundness on every kind of goal set (N = 1..8, even and odd, static / axis / moving target /
// position tolerance): no goal posture exists inside the proven cube C(lower): the numerical IK
// restricted to that cube (targets drawn from the goal set) never succeeds.
TEST(ChebyshevBound, NoGoalPostureInsideTheProvenCube) {
  std::mt19937_64 rng(81);
  int certified = 0, cases = 0;
  for (int c = 0; c < 120; ++c) {
    const int N = 1 + static_cast<int>(rng() % 8);
    const int n = 2 * N + static_cast<int>(rng() % 2);
    const auto dist = static_cast<tc::Dist>(rng() % 4);
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, dist, rng() % 100));
    const VecX q0 = randomPosture(rng, N, -2.5, 2.5);
    const VecX qt = randomPosture(rng, N, -2.8, 2.8);
    GoalSet g = boxGoal(N, endA(model, qt));
    const int kind = c % 4;
    if (kind == 1) {
      g.axis = model.c.dot(qt) + uniform(rng, -1.0, 1.0);
      g.axis_tolerance = uniform(rng, 0.05, 0.35);
    } else if (kind == 2) {
      g.velocity = Vec2(uniform(rng, -0.025, 0.025), uniform(rng, -0.025, 0.025));
      g.t_max = uniform(rng, 0.0, 10.0);
      g.position -= uniform(rng, 0.0, 1.0) * g.t_max * g.velocity;
    } else if (kind == 3) {
      g.position_tolerance = uniform(rng, 0.0, 0.02);
    }
    const ChebyshevBound b = goalChebyshevDistance(model, q0, g);
    SCOPED_TRACE("case " + std::to_string(c) + " N = " + std::to_string(N) + " kind " + std::to_string(kind) + ": " +
                 b.message);
    ++cases;
    if (b.certified) ++certified;
    ASSERT_LE(b.lower, b.upper);
    if (!b.empty && std::isfinite(b.upper)) {
      ASSERT_EQ(b.witness.size(), N);
      EXPECT_NEAR(infDistance(b.witness, q0), b.upper, 1e-15);
    }
    if (!(std::isfinite(b.lower) && b.lower > 0.0)) continue;
    const double d = b.lower * (1.0 - 1e-6);
    IkOptions ik;
    ik.lower = g.lower.cwiseMax((q0.array() - d).matrix());
    ik.upper = g.upper.cwiseMin((q0.array() + d).matrix());
    ik.restarts = 40;
    for (int rep = 0; rep < 3; ++rep) {
      Vec2 target = g.position;
      if (kind == 1) ik.end_angle = *g.axis + uniform(rng, -0.999, 0.999) * g.axis_tolerance;
      if (kind == 2) target += uniform(rng, g.t_min, g.t_max) * g.velocity;
      if (kind == 3) target += Vec2(uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0)) * 0.999 * g.position_tolerance;
      ik.seed = 0.5 * (ik.lower + ik.upper);
      ik.rng_seed = rng();
      const IkResult r = inverseKinematics(model, target, ik);
      EXPECT_FALSE(r.success) << "goal posture at distance " << infDistance(r.q, q0) << " < lower " << b.lower;
    }
  }
  EXPECT_GE(certified, cases - 3);  // measured: all certified
}

// Unreachable targets (outside the workspace) and empty joint boxes: +inf, certified.
TEST(ChebyshevBound, EmptyGoalSets) {
  for (int n : {4, 7, 12}) {
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, tc::Dist::Random, 9));
    const int N = model.N;
    const VecX q0 = VecX::Constant(N, -0.3);
    for (const Vec2& target : {Vec2(1.1 * model.total_length, 0.0), Vec2(0.0, 1.05 * model.ellipseB() + 0.05),
                              Vec2(0.8 * model.total_length, 0.8 * model.ellipseB())}) {
      const ChebyshevBound b = goalChebyshevDistance(model, q0, boxGoal(N, target));
      SCOPED_TRACE("n = " + std::to_string(n) + ": " + b.message);
      EXPECT_TRUE(b.certified);
      EXPECT_TRUE(b.empty);
      EXPECT_EQ(b.lower, kInf);
      EXPECT_EQ(b.witness.size(), 0);
      const GoalSetTimeBound T = goalSetTimeBound(model, q0, boxGoal(N, target), 0.5, 0.2, 0.5);
      EXPECT_EQ(T.time, kInf);
    }
    GoalSet g = boxGoal(N, endA(model, VecX::Constant(N, 0.4)));
    g.lower(N - 1) = 0.5;
    g.upper(N - 1) = 0.2;
    const ChebyshevBound b = goalChebyshevDistance(model, q0, g);
    EXPECT_TRUE(b.certified && b.empty) << b.message;
    EXPECT_EQ(b.lower, kInf);
    // A reachable position, but not with every joint within 0.05 rad of straight (end A then stays
    // near (l/2, 0), far from (0, b/2)).
    GoalSet narrow = boxGoal(N, Vec2(0.0, 0.5 * model.ellipseB()), -0.05, 0.05);
    const ChebyshevBound bn = goalChebyshevDistance(model, q0, narrow);
    EXPECT_TRUE(bn.certified && bn.empty) << bn.message;
  }
}

// q_start already docked: distance 0. Unbounded joints use the posture periods.
TEST(ChebyshevBound, TrivialAndUnboundedCases) {
  const SymmetricModel model = makeSymmetricModel(tc::makeChain(7, tc::Dist::Table1, 1));
  const VecX q0 = VecX::Constant(3, 0.4);
  const ChebyshevBound b0 = goalChebyshevDistance(model, q0, boxGoal(3, endA(model, q0)));
  EXPECT_TRUE(b0.certified);
  EXPECT_EQ(b0.lower, 0.0);
  EXPECT_EQ(b0.upper, 0.0);
  std::mt19937_64 rng(61);
  for (int trial = 0; trial < 4; ++trial) {
    const VecX qs = randomPosture(rng, 3, -3.0, 3.0);
    const GoalSet bounded = boxGoal(3, endA(model, randomPosture(rng, 3, -2.0, 2.0)), -kLimit, kLimit);
    const GoalSet unbounded = boxGoal(3, bounded.position, -kInf, kInf);
    const ChebyshevBound bb = goalChebyshevDistance(model, qs, bounded), bu = goalChebyshevDistance(model, qs, unbounded);
    SCOPED_TRACE(bb.message + " / " + bu.message);
    EXPECT_TRUE(bu.certified);
    EXPECT_LE(bu.lower, bb.upper + 1e-12);  // removing limits can only shorten the distance
    EXPECT_LE(bu.lower, kPi / model.c.minCoeff() + 1e-12);
    ASSERT_EQ(bu.witness.size(), 3);
    EXPECT_LT((endA(model, bu.witness) - bounded.position).norm(), 1e-9);
  }
}

// Moving target: every posture docking at some t in the window is at least `lower` away, and the
// iterated time bound never exceeds the true arrival time of a posture reached by a trajectory.
TEST(ChebyshevBound, MovingTargetWindow) {
  const SymmetricModel model = makeSymmetricModel(tc::makeChain(8, tc::Dist::Random, 77));
  std::mt19937_64 rng(71);
  const double v = 0.5, a = 0.2;
  for (int trial = 0; trial < 5; ++trial) {
    const VecX q0 = randomPosture(rng, 4, -1.5, 1.5);
    const VecX qt = randomPosture(rng, 4, -2.0, 2.0);
    const double t_star = uniform(rng, 2.0, 20.0);
    GoalSet g = boxGoal(4, Vec2::Zero());
    g.velocity = Vec2(uniform(rng, -0.02, 0.02), uniform(rng, -0.02, 0.02));
    g.position = endA(model, qt) - t_star * g.velocity;  // qt docks exactly at t_star
    g.t_min = 0.0;
    g.t_max = 30.0;
    const ChebyshevBound b = goalChebyshevDistance(model, q0, g);
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + b.message);
    EXPECT_TRUE(b.certified);
    EXPECT_LE(b.lower, infDistance(qt, q0) + 1e-9);
    // Soundness of the iterated time bound: qt docks at t_star; a joint-wise rest-to-rate motion
    // reaching qt needs at least minimumJointTime(|qt - q0|_inf), so if that fits before t_star
    // (waiting is allowed), the bound must not exceed t_star.
    const double t_reach = minimumJointTime(infDistance(qt, q0), v, a, 0.0);  // rest-to-rest, then wait
    const GoalSetTimeBound T = goalSetTimeBound(model, q0, g, v, a, v);
    if (t_reach <= t_star) {
      EXPECT_LE(T.time, t_star + 1e-9);
    }
    EXPECT_GE(T.time, minimumJointTime(b.lower, v, a, v) - 1e-12);  // the window only shrinks
  }
}

// Timing report of the long chain (N = 20): soundness only, no certification or timing asserts.
TEST(ChebyshevBound, Chain41LinkReport) {
  const Loaded L = loadShipped("chain_41_link");
  ASSERT_EQ(L.model.N, 20);
  const GoalSet g = dockingGoalSet(L.problem);
  ChebyshevBoundOptions opt;
  const auto t0 = std::chrono::steady_clock::now();
  const ChebyshevBound b = goalChebyshevDistance(L.model, L.q0, g, opt);
  std::printf("[chain_41_link] N = 20: d in [%.6f, %.6f] rad, gap %.3f %%, certified %d, %zu boxes, %d trials, %d projections, %.3f s\n  %s\n",
              b.lower, b.upper, 100.0 * (1.0 - b.lower / b.upper), b.certified ? 1 : 0, b.boxes, b.trials,
              b.projections, seconds(t0), b.message.c_str());
  EXPECT_LE(b.lower, b.upper);
  expectWitness(L.model, L.q0, g, b);
}

// Timing report of a matunaga-like N = 2 problem.
TEST(ChebyshevBound, FourLinkReport) {
  const Loaded L = loadShipped("matunaga_four_link");
  ASSERT_EQ(L.model.N, 2);
  const GoalSet g = dockingGoalSet(L.problem);
  const auto t0 = std::chrono::steady_clock::now();
  const ChebyshevBound b = goalChebyshevDistance(L.model, L.q0, g);
  std::printf("[matunaga_four_link] N = 2: d in [%.6f, %.6f] rad, %zu boxes, %d trials, %.4f s\n", b.lower, b.upper,
              b.boxes, b.trials, seconds(t0));
  EXPECT_TRUE(b.certified) << b.message;
}

// boundNeedsProof names the cases dockingTimeBound proves by branch and bound (its boxes), and
// the closed forms it does not (no boxes): N <= 2 to a static target, or a terminal posture.
TEST(ChebyshevBound, TheProofIsNeededBeyondTwoJointsOrForAMovingTarget) {
  for (const char* name : {"matunaga_four_link", "five_link_odd", "homogeneous_12_link"}) {
    const Loaded L = loadShipped(name);
    const bool proof = boundNeedsProof(L.problem);
    EXPECT_EQ(proof, L.model.N > 2) << name;
    const DockingTimeBound b = dockingTimeBound(L.problem, L.q0);
    EXPECT_EQ(b.boxes > 0, proof) << name << ": " << b.scope;
    DockingProblem moving = L.problem;
    moving.target.velocity = Vec2(0.001, 0.0);
    EXPECT_TRUE(boundNeedsProof(moving)) << name;
    DockingTimeBoundOptions fixed;
    fixed.terminal_posture = L.q0;
    EXPECT_FALSE(boundNeedsProof(moving, fixed)) << name;
  }
}

// Invalid arguments.
TEST(ChebyshevBound, Throws) {
  const SymmetricModel model = makeSymmetricModel(tc::makeChain(6, tc::Dist::Homogeneous, 1));
  const VecX q0 = VecX::Zero(3);
  GoalSet g = boxGoal(3, Vec2(0.3, 0.1));
  EXPECT_THROW(goalChebyshevDistance(model, VecX::Zero(2), g), std::invalid_argument);
  GoalSet bad = g;
  bad.position_tolerance = -1.0;
  EXPECT_THROW(goalChebyshevDistance(model, q0, bad), std::invalid_argument);
  bad = g;
  bad.velocity = Vec2(0.1, 0.0);
  bad.t_min = 2.0;
  bad.t_max = 1.0;
  EXPECT_THROW(goalChebyshevDistance(model, q0, bad), std::invalid_argument);
  ChebyshevBoundOptions opt;
  opt.relative_gap = 0.0;
  EXPECT_THROW(goalChebyshevDistance(model, q0, g, opt), std::invalid_argument);
  EXPECT_THROW(goalSetTimeBound(model, q0, g, -1.0, 0.2, 0.5), std::invalid_argument);
}


// ---- Contact bound (goalSetTimeBoundWithContact) ----

namespace {

/// One sampled trajectory of a double integrator from rest: `segments` pieces of constant
/// acceleration (random in {-a, 0, a} or uniform) with random durations summing to t, the rate
/// saturating at +-v (the acceleration is cut when |qdot| reaches v). Exact piecewise integration.
void sampleTrajectory(std::mt19937_64& rng, double t, double v, double a, double& D, double& rate) {
  const int segments = 1 + static_cast<int>(rng() % 5);
  std::vector<double> cuts(static_cast<std::size_t>(segments - 1));
  for (double& c : cuts) c = uniform(rng, 0.0, t);
  cuts.push_back(0.0);
  cuts.push_back(t);
  std::sort(cuts.begin(), cuts.end());
  D = 0.0;
  rate = 0.0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double tau = cuts[k + 1] - cuts[k];
    const int kind = static_cast<int>(rng() % 4);
    const double acc = kind == 0 ? a : kind == 1 ? -a : kind == 2 ? 0.0 : uniform(rng, -a, a);
    double t_sat = tau;  // time until the rate reaches +-v
    if (acc > 0.0) t_sat = std::min(tau, (v - rate) / acc);
    if (acc < 0.0) t_sat = std::min(tau, (-v - rate) / acc);
    t_sat = std::max(0.0, t_sat);
    D += rate * t_sat + 0.5 * acc * t_sat * t_sat;
    rate = std::clamp(rate + acc * t_sat, -v, v);
    D += rate * (tau - t_sat);
  }
}

/// The smallest v in [-m, m] with x_max(v, t) >= D by bisection (independent of the closed form).
double bisectRateLower(double D, double t, double v, double a) {
  const double m = std::min(v, a * t);
  double lo = -m, hi = m;
  if (doubleIntegratorMaxDisplacement(lo, t, v, a) >= D) return lo;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (doubleIntegratorMaxDisplacement(mid, t, v, a) >= D ? hi : lo) = mid;
  }
  return hi;
}

/// Integral of the extremal rate profile min(a s, v_end + a (t - s), v) over [0, t] (midpoint rule).
double extremalDisplacement(double v_end, double t, double v, double a) {
  const int n = 200000;
  const double h = t / n;
  double x = 0.0;
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5) * h;
    x += std::min({a * s, v_end + a * (t - s), v}) * h;
  }
  return x;
}

struct ContactCase {
  GoalSet goal;
  CaptureSet capture;
  std::string kind;
  double t_star = 0.0;  ///< moving: the time at which g docks
};

/// A goal set through the posture g of the given kind: 0 static target, disc capture set; 1 docking
/// axis through phi_1(g) (offset within the tolerance), rectangular capture window along it;
/// 2 moving target reached by g at t* in the window; 3 unbounded joints.
ContactCase makeCase(std::mt19937_64& rng, const SymmetricModel& model, const VecX& g, int kind) {
  const int N = model.N;
  ContactCase c;
  c.goal = boxGoal(N, endA(model, g));
  c.capture = captureDisc(uniform(rng, 0.005, 0.05));
  c.kind = "static";
  if (kind == 1) {
    c.goal.axis_tolerance = uniform(rng, 0.05, 0.3);
    c.goal.axis = model.c.dot(g) + uniform(rng, -0.9, 0.9) * c.goal.axis_tolerance;
    const Vec2 n(std::cos(*c.goal.axis), std::sin(*c.goal.axis)), tn(-n.y(), n.x());
    const double vmin = uniform(rng, 0.0, 0.01), vmax = vmin + uniform(rng, 0.005, 0.04), vt = uniform(rng, 0.001, 0.01);
    c.capture = CaptureSet{};
    c.capture.center = 0.5 * (vmin + vmax) * n;
    c.capture.g1 = 0.5 * (vmax - vmin) * n;
    c.capture.g2 = vt * tn;
    c.kind = "axis";
  } else if (kind == 2) {
    c.goal.velocity = Vec2(uniform(rng, -0.02, 0.02), uniform(rng, -0.02, 0.02));
    c.goal.t_min = 0.0;
    c.goal.t_max = 30.0;
    c.t_star = uniform(rng, 1.0, 20.0);
    c.goal.position -= c.t_star * c.goal.velocity;
    c.kind = "moving";
  } else if (kind == 3) {
    c.goal.lower = VecX::Constant(N, -kInf);
    c.goal.upper = VecX::Constant(N, kInf);
    c.kind = "unbounded";
  }
  return c;
}

VecX linkAngles(const SymmetricModel& model, const VecX& q) {
  VecX phi(model.N);
  double acc = 0.0;
  for (int i = model.N - 1; i >= 0; --i) {
    acc += model.c(i) * q(i);
    phi(i) = acc;
  }
  return phi;
}

/// Time-optimal NLP (planner/collocation.hpp) from straight warm starts to each given posture; the
/// smallest converged duration (+inf: none converged). Every converged end state (posture q(T))
/// is checked against the relaxation: its arrival time is at most T (the NLP's trajectory is one
/// of the relaxation's, up to the rate bound being enforced at the nodes only).
double nlpOptimum(const DockingProblem& p, const CollocationOptions& opt, const std::vector<VecX>& goals, IpoptSolver& solver,
                  int* converged = nullptr) {
  const SymmetricModel model = makeSymmetricModel(p.chain);
  VecX q0(model.N);
  symmetricJoints(model.n_links, p.initial.joints, q0);
  double best = kInf;
  for (const VecX& g : goals) {
    const PathProfile prof({q0, g}, VecX::Constant(model.N, p.joints.max_rate), VecX::Constant(model.N, p.joints.max_accel));
    CollocationProblem nlp(p, opt, prof.sample(opt.nodes, 1e-2));
    const OptimizationResult r = solver.solve(nlp);
    // Without clearance rows a converged plan may pass through itself: fillResult() then reports
    // Failed (collision at fine resolution), but the point is still this NLP's (local) optimum.
    const bool ok = r.status == OptimizationStatus::Converged ||
                    (!opt.clearance_constraints && r.collision_between_samples && r.max_constraint_violation <= 1e-6);
    if (!ok) {
      std::printf("  (NLP from a warm start: %s, %s, T = %.4f)\n", toString(r.status), r.message.c_str(), r.duration);
      continue;
    }
    if (converged) ++*converged;
    best = std::min(best, r.duration);
    // The end state: z[qIndex(K-1, j)] of the converged point is not returned, but the trajectory
    // is (when status is Converged); for collision-downgraded results it is empty.
    if (!r.trajectory.empty()) {
      VecX qf(model.N), qdf(model.N), qddf(model.N);
      r.trajectory.evaluate(r.duration, qf, qdf, qddf);
      const double Tf = relaxedArrivalTime(model, q0, dockingGoalSet(p), p.joints.max_rate, p.joints.max_accel,
                                           dockingCaptureSet(p), qf, 1e3);
      EXPECT_LE(Tf, r.duration * (1.0 + 1e-6)) << "the NLP's end posture arrives later in the relaxation";
    }
  }
  return best;
}

}  // namespace

// R(t): the rate interval at a displacement contains the end rate of every sampled admissible
// trajectory (random bang-bang / saturated switching sequences), its ends are the exact inverse of
// x_max (bisection) and are attained by the extremal profile min(a s, v + a (t - s), v_max), which
// is admissible and integrates to the displacement; intervals over [D_lo, D_hi] are the hull.
TEST(ContactBound, TerminalRatesMatchSampledTrajectories) {
  std::mt19937_64 rng(501);
  int samples = 0, extremal = 0;
  for (const auto& [v, a] : {std::pair{0.5, 0.2}, std::pair{0.3, 1.0}, std::pair{1.0, 0.5}}) {
    for (double t : {0.4, 1.7, 3.09, 7.5}) {
      SCOPED_TRACE("v = " + std::to_string(v) + " a = " + std::to_string(a) + " t = " + std::to_string(t));
      const double m = std::min(v, a * t), Dmax = doubleIntegratorMaxDisplacement(m, t, v, a);
      EXPECT_NEAR(minimumJointTime(Dmax, v, a, v), t, 1e-9 * t);  // the reach limit
      // Bins in D: the sampled extreme rates approach the interval ends.
      const int bins = 20;
      std::vector<double> smin(bins, kInf), smax(bins, -kInf);
      for (int s = 0; s < 40000; ++s) {
        double D, rate;
        sampleTrajectory(rng, t, v, a, D, rate);
        double lo, hi;
        ASSERT_TRUE(doubleIntegratorTerminalRates(D, D, t, v, a, lo, hi)) << "D = " << D;
        EXPECT_LE(lo, rate + 1e-12);
        EXPECT_GE(hi, rate - 1e-12);
        ++samples;
        const int b = std::clamp(static_cast<int>((D + Dmax) / (2.0 * Dmax) * bins), 0, bins - 1);
        smin[static_cast<std::size_t>(b)] = std::min(smin[static_cast<std::size_t>(b)], rate);
        smax[static_cast<std::size_t>(b)] = std::max(smax[static_cast<std::size_t>(b)], rate);
      }
      for (int b = 1; b + 1 < bins; ++b) {  // the interval over the bin vs the samples in it
        const double Dl = -Dmax + 2.0 * Dmax * b / bins, Dh = Dl + 2.0 * Dmax / bins;
        double lo, hi;
        ASSERT_TRUE(doubleIntegratorTerminalRates(Dl, Dh, t, v, a, lo, hi));
        EXPECT_LE(lo, smin[static_cast<std::size_t>(b)] + 1e-12);
        EXPECT_GE(hi, smax[static_cast<std::size_t>(b)] - 1e-12);
        EXPECT_LT(smin[static_cast<std::size_t>(b)] - lo, 0.25 * v) << "bin " << b;  // sampling gets close
        EXPECT_LT(hi - smax[static_cast<std::size_t>(b)], 0.25 * v) << "bin " << b;
      }
      // Exact ends and the extremal profiles.
      for (int k = 0; k <= 40; ++k) {
        const double D = -Dmax + 2.0 * Dmax * k / 40.0;
        double lo, hi;
        ASSERT_TRUE(doubleIntegratorTerminalRates(D, D, t, v, a, lo, hi));
        const double lo_exact = bisectRateLower(D, t, v, a), hi_exact = -bisectRateLower(-D, t, v, a);
        EXPECT_LE(lo, lo_exact + 1e-12);
        EXPECT_GE(hi, hi_exact - 1e-12);
        // Outward padding: ~sqrt(eps) near the reach limit (the square-root branch point).
        const double pad = 2e-6 * (1.0 + v);
        EXPECT_NEAR(lo, lo_exact, pad);
        EXPECT_NEAR(hi, hi_exact, pad);
        // The extremal profile ends at lo_exact with displacement D (where lo_exact > -m: below,
        // every D down to x_min(-m) is reachable with the end rate -m).
        if (k > 0 && k < 40 && lo_exact > -m + 1e-9) {
          EXPECT_NEAR(extremalDisplacement(lo_exact, t, v, a), D, 1e-6 * (1.0 + Dmax));
          ++extremal;
        }
        if (k > 0 && k < 40 && hi_exact < m - 1e-9) {
          EXPECT_NEAR(-extremalDisplacement(-hi_exact, t, v, a), D, 1e-6 * (1.0 + Dmax));
          ++extremal;
        }
        // Hull over an interval: [lo(D_lo), hi(D_hi)].
        const double D2 = std::min(Dmax, D + 0.1 * Dmax);
        double lo2, hi2;
        ASSERT_TRUE(doubleIntegratorTerminalRates(D, D2, t, v, a, lo2, hi2));
        EXPECT_NEAR(lo2, lo_exact, pad);
        EXPECT_NEAR(hi2, -bisectRateLower(-D2, t, v, a), pad);
      }
      double lo, hi;
      EXPECT_FALSE(doubleIntegratorTerminalRates(1.001 * Dmax + 1e-9, 2.0 * Dmax + 1.0, t, v, a, lo, hi));
      EXPECT_FALSE(doubleIntegratorTerminalRates(-2.0 * Dmax - 1.0, -1.001 * Dmax - 1e-9, t, v, a, lo, hi));
      EXPECT_TRUE(doubleIntegratorTerminalRates(-2.0 * Dmax, 2.0 * Dmax, t, v, a, lo, hi));
      EXPECT_NEAR(lo, -m, 1e-7);
      EXPECT_NEAR(hi, m, 1e-7);
    }
  }
  EXPECT_EQ(samples, 12 * 40000);
  EXPECT_GT(extremal, 12 * 39);  // most grid points on at least one side
}

// The relaxation's point test (relaxedArrivalTime, the reference of the box-bound test below)
// against sampled rates (interval corners and random points): whenever some sampled rate vector
// within the per-joint intervals at time t puts J_v qd - v_T into the capture set, the arrival time
// is at most t; when some joint cannot reach its displacement by t, it is above t.
TEST(ContactBound, PointTestAgreesWithSampledRates) {
  std::mt19937_64 rng(551);
  const double v = 0.5, a = 0.2;
  int feasible_samples = 0, cases = 0;
  for (int c = 0; c < 120; ++c) {
    const int N = 1 + static_cast<int>(rng() % 4);
    const int n = 2 * N + static_cast<int>(rng() % 2);
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, static_cast<tc::Dist>(rng() % 4), rng() % 100));
    const VecX q0 = randomPosture(rng, N, -1.5, 1.5);
    const VecX g = (q0 + randomPosture(rng, N, -1.2, 1.2)).cwiseMax(-kLimit).cwiseMin(kLimit);
    const ContactCase cc = makeCase(rng, model, g, c % 2);  // static disc / axis rectangle
    const double Tg = relaxedArrivalTime(model, q0, cc.goal, v, a, cc.capture, g);
    SymmetricData data(model);
    computeJacobian(model, data, g);
    auto inCapture = [&](const Vec2& vrel) {
      const Vec2 d = vrel - cc.capture.center;
      if (cc.capture.radius > 0.0) return d.norm() <= cc.capture.radius;
      // rectangle center + [-1, 1] g1 + [-1, 1] g2 (orthogonal generators)
      return std::abs(d.dot(cc.capture.g1)) <= cc.capture.g1.squaredNorm() &&
             std::abs(d.dot(cc.capture.g2)) <= cc.capture.g2.squaredNorm();
    };
    ++cases;
    for (double t : {0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 9.0}) {
      VecX lo(N), hi(N);
      bool reach = true;
      for (int j = 0; j < N; ++j) reach = reach && doubleIntegratorTerminalRates(g(j) - q0(j), g(j) - q0(j), t, v, a, lo(j), hi(j));
      if (!reach) {
        EXPECT_GT(Tg, t * (1.0 - 1e-9));  // some joint cannot even reach its displacement by t
        continue;
      }
      bool found = false;
      VecX qd(N);
      for (int sidx = 0; sidx < 4000 && !found; ++sidx) {
        for (int j = 0; j < N; ++j) {
          const int pick = static_cast<int>(rng() % 3);
          qd(j) = pick == 0 ? lo(j) : pick == 1 ? hi(j) : uniform(rng, lo(j), hi(j));
        }
        found = inCapture(data.J_v * qd - cc.goal.velocity);
      }
      if (found) {
        ++feasible_samples;
        EXPECT_LE(Tg, t * (1.0 + 1e-9)) << "case " << c << ": a sampled rate vector is feasible at t = " << t;
      }
    }
  }
  std::printf("[point test] %d cases, %d (posture, t) pairs with a sampled feasible rate vector\n", cases, feasible_samples);
  EXPECT_GT(feasible_samples, 100);
}

// Soundness of every box bound of the contact search: a link-angle box around a goal posture g
// never gets a bound above the arrival time at which g itself passes the relaxation's point test
// (moving target: above the time t* at which g docks, when g passes the test by then)
// (static, docking axis with a rectangular capture window, moving target, unbounded joints; N = 1..6;
// boxes from 3 rad down to 3e-3 rad). Small boxes are also tight.
TEST(ContactBound, BoxBoundNeverExceedsTheArrivalTimeOfAGoalPostureInside) {
  std::mt19937_64 rng(601);
  const double v = 0.5, a = 0.2;
  int checked = 0, tight = 0, small = 0, cases = 0;
  for (int c = 0; c < 400; ++c) {
    const int N = 1 + static_cast<int>(rng() % 6);
    const int n = 2 * N + static_cast<int>(rng() % 2);
    const auto dist = static_cast<tc::Dist>(rng() % 4);
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, dist, rng() % 100));
    const VecX q0 = randomPosture(rng, N, -1.5, 1.5);
    VecX g = q0 + randomPosture(rng, N, -1.5, 1.5);
    g = g.cwiseMax(-kLimit).cwiseMin(kLimit);
    const ContactCase cc = makeCase(rng, model, g, c % 4);
    const double Tp = relaxedArrivalTime(model, q0, cc.goal, v, a, cc.capture, g);
    if (!std::isfinite(Tp)) continue;
    double Tg = Tp;
    if (cc.kind == "moving") {  // g arrives at t* (waiting first) if it can make its rates by then
      if (Tp > cc.t_star) continue;
      Tg = cc.t_star;
    }
    ++cases;
    const VecX phi = linkAngles(model, g);
    for (double r : {3.0, 1.0, 0.3, 0.1, 0.03, 0.01, 0.003}) {
      for (int rep = 0; rep < 3; ++rep) {
        VecX lo(N), hi(N);
        for (int i = 0; i < N; ++i) {
          lo(i) = phi(i) - r * uniform(rng, 0.0, 1.0);
          hi(i) = phi(i) + r * uniform(rng, 0.0, 1.0);
        }
        const double lb = contactBoxBound(model, q0, cc.goal, v, a, cc.capture, lo, hi, 2.0 * Tg + 1.0);
        SCOPED_TRACE("case " + std::to_string(c) + " (" + cc.kind + ", N = " + std::to_string(N) + ") r = " + std::to_string(r));
        EXPECT_LE(lb, Tg * (1.0 + 1e-7) + 1e-9) << "T(g) = " << Tg;
        ++checked;
        if (r == 0.003) {
          ++small;
          if (lb >= 0.97 * Tp) ++tight;
        }
      }
    }
  }
  std::printf("[box bounds] %d cases, %d boxes checked; boxes of 3e-3 rad within 3 %% of T(g): %d of %d\n", cases, checked,
              tight, small);
  EXPECT_GE(cases, 200);
  EXPECT_GE(tight, small * 3 / 4);
}

// The shipped problems, time-optimal: the contact bound lies below the NLP optimum, at or above
// the distance bound, and for N = 2 at or above (within the gap) the NLP's own per-branch bound.
// homogeneous_12_link: the bar (optimum within 2 % of the bound).
TEST(ContactBound, BelowTheNlpOptimumOnTheShippedProblems) {
  IpoptSolver solver;
  for (const char* name : {"homogeneous_12_link", "five_link_odd", "matunaga_four_link", "obstacles_12_link"}) {
    SCOPED_TRACE(name);
    Loaded L = loadShipped(name);
    L.problem.planning.objective = PlanningSpec::Objective::Time;
    const GoalSet g = dockingGoalSet(L.problem);
    const JointSpec& js = L.problem.joints;
    const auto t0 = std::chrono::steady_clock::now();
    const GoalSetTimeBound T = goalSetTimeBoundWithContact(L.model, L.q0, g, js.max_rate, js.max_accel,
                                                                dockingCaptureSet(L.problem));
    const double secs = seconds(t0);
    const GoalSetTimeBound old = goalSetTimeBound(L.model, L.q0, g, js.max_rate, js.max_accel, js.max_rate);
    EXPECT_TRUE(T.contact);
    EXPECT_TRUE(T.certified) << T.message;  // within the default box budgets
    EXPECT_LE(T.contact_boxes, ChebyshevBoundOptions{}.max_contact_boxes / 2);
    EXPECT_GE(T.time, old.time - 1e-12);
    EXPECT_GE(T.time, T.distance_time);
    EXPECT_LE(T.time, T.upper);
    CollocationOptions opt;
    if (!L.problem.obstacles.empty()) opt.pair_activation_distance = 0.25;
    std::vector<VecX> goals;
    if (L.model.N <= 2) {
      IkOptions ik;
      ik.lower = g.lower;
      ik.upper = g.upper;
      ik.seed = L.q0;
      goals = inverseKinematicsBranches(L.model, g.position, ik);
    }
    if (T.witness.size() == L.model.N) goals.push_back(T.witness);
    ASSERT_FALSE(goals.empty());
    int converged = 0;
    const double Tnlp = nlpOptimum(L.problem, opt, goals, solver, &converged);
    ASSERT_GT(converged, 0);
    std::printf("[%s] contact bound %.4f s (distance bound %.4f s, relaxation witness %.4f s, %zu boxes, %.3f s), NLP %.4f s: "
                "gap %.2f %%\n  %s\n",
                name, T.time, old.time, T.upper, T.contact_boxes, secs, Tnlp, 100.0 * (1.0 - T.time / Tnlp), T.message.c_str());
    EXPECT_LE(T.time, Tnlp * (1.0 + 1e-6));
    if (L.model.N <= 2) {  // the NLP's own bound over every IK branch (J_v^-1 terminal rates)
      const double per_branch = dockingTimeBound(L.problem, L.q0).value;
      std::printf("  per-branch bound %.4f s\n", per_branch);
      EXPECT_GE(T.time, (1.0 - 0.005) * per_branch);
    }
    if (std::string(name) == "homogeneous_12_link") {
      EXPECT_TRUE(T.certified) << T.message;
      EXPECT_GE(T.time, 0.98 * Tnlp);
    }
  }
}

// Random N = 3..5 chains and reachable targets, without and with a docking axis (rectangular
// capture window), and moving (even chains); no clearance rows, so that the NLP is as close to the relaxation as possible:
// the bound never exceeds the NLP optimum (the best of two warm starts).
TEST(ContactBound, BelowTheNlpOptimumOnRandomChains) {
  std::mt19937_64 rng(701);
  IpoptSolver solver;
  CollocationOptions opt;
  opt.clearance_constraints = false;
  int solved = 0, problems = 0;
  for (int N = 3; N <= 5; ++N) {
    for (int n : {2 * N, 2 * N + 1}) {
      for (int variant = 0; variant < 3; ++variant) {
        const bool axis = variant == 1, moving = variant == 2;
        if (moving && n % 2 == 1) continue;
        DockingProblem p;
        p.name = "random";
        p.chain = tc::makeChain(n, tc::Dist::Random, 200 + static_cast<std::uint64_t>(n));
        const SymmetricModel model = makeSymmetricModel(p.chain);
        const VecX q0 = randomPosture(rng, N, -1.0, 1.0);
        const VecX qt = q0 + randomPosture(rng, N, -0.8, 0.8);
        p.initial.joints = VecX::Zero(n - 1);
        fullJoints(n, q0, p.initial.joints);
        p.target.position = endA(model, qt);
        if (axis) {
          p.target.docking_axis = wrapAngle(model.c.dot(qt) + uniform(rng, -0.1, 0.1));
          p.target.axis_tolerance = 10.0 * kDegToRad;
        }
        if (moving) {  // qt docks at t* (the target moves by ~2-5 cm meanwhile)
          p.target.velocity = Vec2(uniform(rng, -0.015, 0.015), uniform(rng, -0.015, 0.015));
          p.target.position -= uniform(rng, 2.0, 4.0) * p.target.velocity;
        }
        p.planning.objective = PlanningSpec::Objective::Time;
        validate(p);
        ++problems;
        const GoalSet g = dockingGoalSet(p);
        const auto t0 = std::chrono::steady_clock::now();
        const GoalSetTimeBound T = goalSetTimeBoundWithContact(model, q0, g, p.joints.max_rate, p.joints.max_accel,
                                                                    dockingCaptureSet(p));
        const double secs = seconds(t0);
        std::vector<VecX> goals = {qt};
        if (T.witness.size() == N) goals.push_back(T.witness);
        const double Tnlp = nlpOptimum(p, opt, goals, solver);
        std::printf("[random n = %d%s] contact bound %.4f s (distance %.4f s, witness %.4f s, %.3f s), NLP %.4f s: gap %.2f %%\n",
                    n, axis ? ", axis" : moving ? ", moving" : "", T.time, T.distance_time, T.upper, secs, Tnlp, 100.0 * (1.0 - T.time / Tnlp));
        EXPECT_GE(T.time, T.distance_time);
        if (!std::isfinite(Tnlp)) continue;
        ++solved;
        EXPECT_LE(T.time, Tnlp * (1.0 + 1e-6)) << "n = " << n << " variant " << variant;
      }
    }
  }
  EXPECT_GE(solved, problems - 2);
}

// Never below the distance bound (the same options), on random chains of every kind of goal set;
// the relaxation witness is a goal posture whose arrival time is the reported upper value.
TEST(ContactBound, AtLeastTheDistanceBound) {
  std::mt19937_64 rng(801);
  const double v = 0.5, a = 0.2;
  for (int c = 0; c < 24; ++c) {
    const int N = 1 + static_cast<int>(rng() % 6);
    const int n = 2 * N + static_cast<int>(rng() % 2);
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, static_cast<tc::Dist>(rng() % 4), rng() % 100));
    const VecX q0 = randomPosture(rng, N, -1.5, 1.5);
    const VecX g = (q0 + randomPosture(rng, N, -1.0, 1.0)).cwiseMax(-kLimit).cwiseMin(kLimit);
    const ContactCase cc = makeCase(rng, model, g, c % 4);
    ChebyshevBoundOptions opt;
    opt.max_contact_boxes = 20'000;  // a deterministic budget (no clock)
    const GoalSetTimeBound T = goalSetTimeBoundWithContact(model, q0, cc.goal, v, a, cc.capture, opt);
    EXPECT_LE(T.contact_boxes, opt.max_contact_boxes);
    EXPECT_LE(T.distance.boxes, opt.max_boxes);
    const GoalSetTimeBound old = goalSetTimeBound(model, q0, cc.goal, v, a, v, opt);
    SCOPED_TRACE("case " + std::to_string(c) + " (" + cc.kind + ", N = " + std::to_string(N) + "): " + T.message);
    EXPECT_GE(T.time, T.distance_time);
    if (old.certified) {  // stage 1 is the same computation (deterministic unless the clock cuts it)
      EXPECT_EQ(T.distance_time, old.time);
      EXPECT_GE(T.time, old.time);
    }
    if (std::isfinite(T.upper) && cc.kind != "moving") {
      ASSERT_EQ(T.witness.size(), N);
      EXPECT_LE(T.time, T.upper * (1.0 + 1e-12));
      EXPECT_LT((endA(model, T.witness) - cc.goal.position).norm(), 1e-9);
      EXPECT_NEAR(relaxedArrivalTime(model, q0, cc.goal, v, a, cc.capture, T.witness), T.upper, 1e-9 * T.upper);
    }
    // The relaxation contains g itself (moving: g docks at its t*, if it can arrive by then).
    const double Tg = relaxedArrivalTime(model, q0, cc.goal, v, a, cc.capture, g);
    if (cc.kind != "moving") {
      EXPECT_LE(T.time, Tg * (1.0 + 1e-7) + 1e-9);
    } else if (Tg <= cc.t_star) {
      EXPECT_LE(T.time, cc.t_star * (1.0 + 1e-7) + 1e-9);
    }
  }
}

// End to end: the contact bound never exceeds the relaxation's arrival time of any goal posture
// (many IK solutions from random seeds; static, axis, unbounded joints; N = 2..6), and when it is
// certified the best of them is within a few per cent (the witness search is local).
TEST(ContactBound, NeverAboveTheArrivalTimeOfAnyGoalPosture) {
  std::mt19937_64 rng(851);
  const double v = 0.5, a = 0.2;
  int postures = 0;
  double ratio_min = kInf, ratio_max = 0.0;
  for (int c = 0; c < 18; ++c) {
    const int N = 2 + static_cast<int>(rng() % 5);
    const int n = 2 * N + static_cast<int>(rng() % 2);
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, static_cast<tc::Dist>(rng() % 4), rng() % 100));
    const VecX q0 = randomPosture(rng, N, -1.5, 1.5);
    const VecX g = (q0 + randomPosture(rng, N, -1.0, 1.0)).cwiseMax(-kLimit).cwiseMin(kLimit);
    const int kinds[3] = {0, 1, 3};
    const ContactCase cc = makeCase(rng, model, g, kinds[c % 3]);
    ChebyshevBoundOptions opt;
    opt.max_contact_boxes = 20'000;
    const GoalSetTimeBound T = goalSetTimeBoundWithContact(model, q0, cc.goal, v, a, cc.capture, opt);
    EXPECT_LE(T.contact_boxes, opt.max_contact_boxes);
    SCOPED_TRACE("case " + std::to_string(c) + " (" + cc.kind + ", N = " + std::to_string(N) + "): " + T.message);
    IkOptions ik;
    ik.lower = cc.goal.lower.cwiseMax(VecX::Constant(N, -3.0 * kPi));
    ik.upper = cc.goal.upper.cwiseMin(VecX::Constant(N, 3.0 * kPi));
    ik.restarts = 0;
    double best = kInf;
    for (int s = 0; s < 200; ++s) {
      ik.seed = s == 0 ? q0 : (q0 + randomPosture(rng, N, -1.5, 1.5)).cwiseMax(ik.lower).cwiseMin(ik.upper);
      ik.rng_seed = static_cast<std::uint64_t>(s + 1);
      if (cc.goal.axis) ik.end_angle = *cc.goal.axis + uniform(rng, -0.99, 0.99) * cc.goal.axis_tolerance;
      const IkResult r = inverseKinematics(model, cc.goal.position, ik);
      if (!r.success) continue;
      const double Tq = relaxedArrivalTime(model, q0, cc.goal, v, a, cc.capture, r.q);
      if (!std::isfinite(Tq)) continue;
      ++postures;
      best = std::min(best, Tq);
      EXPECT_LE(T.time, Tq * (1.0 + 1e-7) + 1e-9) << "goal posture with relaxation arrival " << Tq;
    }
    if (T.certified && std::isfinite(best)) {
      EXPECT_GE(T.time, 0.9 * best);
    }
    if (std::isfinite(best)) ratio_min = std::min(ratio_min, T.time / best);
    if (std::isfinite(best)) ratio_max = std::max(ratio_max, T.time / best);
  }
  std::printf("[goal postures] %d postures from IK; bound / best posture arrival in [%.4f, %.4f]\n", postures, ratio_min,
              ratio_max);
  EXPECT_GT(postures, 500);
}

// Report of the long chain (N = 20): the contact search is allowed to run out of budget;
// the bound stays proven and at least the distance bound.
TEST(ContactBound, Chain41LinkReport) {
  const Loaded L = loadShipped("chain_41_link");
  const GoalSet g = dockingGoalSet(L.problem);
  ChebyshevBoundOptions opt;
  const auto t0 = std::chrono::steady_clock::now();
  const GoalSetTimeBound T = goalSetTimeBoundWithContact(L.model, L.q0, g, L.problem.joints.max_rate,
                                                              L.problem.joints.max_accel, dockingCaptureSet(L.problem), opt);
  // The default budgets bound the work deterministically (measured: 587 distance boxes; the contact
  // search stops at its no-progress limit of 20000 boxes).
  EXPECT_LE(T.distance.boxes, opt.max_boxes);
  EXPECT_LE(T.contact_boxes, opt.max_contact_boxes);
  EXPECT_TRUE(T.distance.certified);
  std::printf("[chain_41_link] contact bound %.4f s (distance bound %.4f s, witness %.4f s), %zu boxes, %.3f s\n  %s\n", T.time,
              T.distance_time, T.upper, T.contact_boxes, seconds(t0), T.message.c_str());
  EXPECT_GE(T.time, T.distance_time);
  EXPECT_LE(T.time, T.upper);
}

TEST(ContactBound, Throws) {
  const SymmetricModel model = makeSymmetricModel(tc::makeChain(6, tc::Dist::Homogeneous, 1));
  const VecX q0 = VecX::Zero(3);
  const GoalSet g = boxGoal(3, Vec2(0.3, 0.1));
  EXPECT_THROW(goalSetTimeBoundWithContact(model, q0, g, 0.5, 0.2, -0.01), std::invalid_argument);
  CaptureSet bad;
  bad.center = Vec2(kInf, 0.0);
  EXPECT_THROW(goalSetTimeBoundWithContact(model, q0, g, 0.5, 0.2, bad), std::invalid_argument);
  EXPECT_THROW(goalSetTimeBoundWithContact(model, q0, g, 0.5, -0.2, 0.03), std::invalid_argument);
  EXPECT_THROW(goalSetTimeBoundWithContact(model, VecX::Zero(2), g, 0.5, 0.2, 0.03), std::invalid_argument);
}
