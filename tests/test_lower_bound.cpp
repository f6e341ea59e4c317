// Tests of planner/lower_bound: the certified Chebyshev distance to the goal set and the time bound.
// N = 1 and N = 2 against their finite goal sets (closed form / every IK branch), random N = 3..6
// chains against many IK solutions (soundness) and the gap, the shipped problems, the axis
// constraint, moving targets, empty goal sets. No timing asserts (timings are printed only).
#include "planner/lower_bound.hpp"

#include "chains.hpp"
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
const double kLimit = 170.0 * kPi / 180.0;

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
  const TimeLowerBound T = certifiedTimeLowerBound(L.model, L.q0, g, js.max_rate, js.max_accel, js.max_rate);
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
    ga.axis_tolerance = 5.0 * kPi / 180.0;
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
      const TimeLowerBound T = certifiedTimeLowerBound(model, q0, boxGoal(N, target), 0.5, 0.2, 0.5);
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
    const TimeLowerBound T = certifiedTimeLowerBound(model, q0, g, v, a, v);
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
  EXPECT_THROW(certifiedTimeLowerBound(model, q0, g, -1.0, 0.2, 0.5), std::invalid_argument);
}
