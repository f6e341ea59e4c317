// The fixed-time trials of the contact bound (planner/bound/lower_bound.hpp, stage 4;
// docs/physics.md §11.5): they only raise the proven bound, never above the relaxation's arrival
// time of a goal posture, never above the time of a feasible plan, and within their box budget.
#include "planner/bound/lower_bound.hpp"
#include "planner/bound/time_bound.hpp"

#include "chains.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace symdock;
namespace tc = symdock::testing;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kLimit = 170.0 * kDegToRad;

double uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

VecX randomPosture(std::mt19937_64& rng, int N, double lo, double hi) {
  VecX q(N);
  for (int k = 0; k < N; ++k) q(k) = uniform(rng, lo, hi);
  return q;
}

Vec2 endA(const SymmetricModel& model, const VecX& q) {
  SymmetricData d(model);
  forwardKinematics(model, d, q);
  return d.p_A;
}

GoalSet boxGoal(int N, const Vec2& target) {
  GoalSet g;
  g.lower = VecX::Constant(N, -kLimit);
  g.upper = VecX::Constant(N, kLimit);
  g.position = target;
  return g;
}

struct Loaded {
  DockingProblem problem;
  SymmetricModel model;
  VecX q0;
};

Loaded loadShipped(const std::string& name) {
  Loaded L{loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml"), {}, {}};
  L.model = makeSymmetricModel(L.problem.chain);
  L.q0 = VecX::Zero(L.model.N);
  symmetricJoints(L.model.n_links, L.problem.initial.joints, L.q0);
  return L;
}

}  // namespace

// N = 2, static target: the goal set is the finite set of IK branches, so T_relax is the smallest
// relaxation arrival time over the branches. With the best-first stage cut to a handful of boxes,
// the trials alone must stay below it (soundness) and, when certified, within the relative gap.
TEST(ContactTrials, TwoJointsAgainstEveryBranch) {
  std::mt19937_64 rng(1201);
  const double v = 0.5, a = 0.2;
  int certified = 0, tried = 0;
  for (int c = 0; c < 16; ++c) {
    const int n = 4 + static_cast<int>(rng() % 2);
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, static_cast<tc::Dist>(rng() % 4), rng() % 100));
    ASSERT_EQ(model.N, 2);
    const VecX q0 = randomPosture(rng, 2, -1.5, 1.5);
    const VecX qt = (q0 + randomPosture(rng, 2, -1.0, 1.0)).cwiseMax(-kLimit).cwiseMin(kLimit);
    const GoalSet g = boxGoal(2, endA(model, qt));
    const CaptureSet cap = captureDisc(uniform(rng, 0.001, 0.03));
    IkOptions ik;
    ik.lower = g.lower;
    ik.upper = g.upper;
    ik.seed = q0;
    double exact = kInf;
    for (const VecX& b : inverseKinematicsBranches(model, g.position, ik)) {
      exact = std::min(exact, relaxedArrivalTime(model, q0, g, v, a, cap, b));
    }
    ASSERT_TRUE(std::isfinite(exact));
    ChebyshevBoundOptions opt;
    opt.max_contact_boxes = 1;  // the root box only: the trials do the work
    opt.max_trial_boxes = 20'000;
    const GoalSetTimeBound T = goalSetTimeBoundWithContact(model, q0, g, v, a, cap, opt);
    SCOPED_TRACE("case " + std::to_string(c) + ": " + T.message);
    EXPECT_LE(T.trial_boxes, opt.max_trial_boxes);
    if (T.trial_boxes > 0) ++tried;
    EXPECT_GE(T.time, T.distance_time);
    EXPECT_LE(T.time, exact * (1.0 + 1e-7) + 1e-9);
    if (T.certified) {
      ++certified;
      EXPECT_GE(T.time, (1.0 - opt.relative_gap) * exact - 1e-9);
    }
  }
  std::printf("[two joints] trials ran on %d of 16 cases, %d certified\n", tried, certified);
  EXPECT_GE(tried, 8);
  EXPECT_GE(certified, 8);
}

// N = 3..8 with a small best-first budget: the trials raise the bound (never lower it, the same
// stages 1-3 run first), and the result stays below the relaxation arrival time of every goal
// posture found by inverse kinematics from random seeds.
TEST(ContactTrials, OnlyRaiseTheBoundAndStaySound) {
  std::mt19937_64 rng(1301);
  const double v = 0.5, a = 0.2;
  int raised = 0, postures = 0;
  for (int c = 0; c < 12; ++c) {
    const int N = 3 + static_cast<int>(rng() % 6);
    const int n = 2 * N + static_cast<int>(rng() % 2);
    const SymmetricModel model = makeSymmetricModel(tc::makeChain(n, static_cast<tc::Dist>(rng() % 4), rng() % 100));
    const VecX q0 = randomPosture(rng, N, -1.0, 1.0);
    const VecX qt = (q0 + randomPosture(rng, N, -0.6, 0.6)).cwiseMax(-kLimit).cwiseMin(kLimit);
    const GoalSet g = boxGoal(N, endA(model, qt));
    const CaptureSet cap = captureDisc(0.03);
    ChebyshevBoundOptions without;
    without.max_contact_boxes = 500;
    without.max_trial_boxes = 0;
    ChebyshevBoundOptions with = without;
    with.max_trial_boxes = 16'000;
    const GoalSetTimeBound T0 = goalSetTimeBoundWithContact(model, q0, g, v, a, cap, without);
    const GoalSetTimeBound T1 = goalSetTimeBoundWithContact(model, q0, g, v, a, cap, with);
    SCOPED_TRACE("case " + std::to_string(c) + " (N = " + std::to_string(N) + "): " + T1.message);
    EXPECT_EQ(T0.trial_boxes, 0u);
    EXPECT_LE(T1.trial_boxes, with.max_trial_boxes);
    EXPECT_GE(T1.time, T0.time);
    if (T1.time > T0.time) ++raised;
    EXPECT_LE(T1.time, T1.upper * (1.0 + 1e-12));
    if (T1.witness.size() == N) {
      EXPECT_NEAR(relaxedArrivalTime(model, q0, g, v, a, cap, T1.witness), T1.upper, 1e-9 * T1.upper);
    }
    IkOptions ik;
    ik.lower = g.lower;
    ik.upper = g.upper;
    ik.restarts = 0;
    for (int s = 0; s < 60; ++s) {
      ik.seed = s == 0 ? qt : (q0 + randomPosture(rng, N, -0.8, 0.8)).cwiseMax(ik.lower).cwiseMin(ik.upper);
      ik.rng_seed = static_cast<std::uint64_t>(s + 1);
      const IkResult r = inverseKinematics(model, g.position, ik);
      if (!r.success) continue;
      const double Tq = relaxedArrivalTime(model, q0, g, v, a, cap, r.q);
      if (!std::isfinite(Tq)) continue;
      ++postures;
      EXPECT_LE(T1.time, Tq * (1.0 + 1e-7) + 1e-9) << "goal posture with relaxation arrival " << Tq;
    }
  }
  std::printf("[trials] raised the bound on %d of 12 chains; %d goal postures checked\n", raised, postures);
  EXPECT_GE(raised, 4);
  EXPECT_GT(postures, 200);
}

// chain_41_link (N = 20): the trials raise the proven bound above the distance bound, the value is
// deterministic, and it stays below a feasible plan: the plan to the bound's own relaxation witness
// posture (a planned, validated trajectory of the NLP).
TEST(ContactTrials, Chain41LinkBelowAPlanToTheWitness) {
  const Loaded L = loadShipped("chain_41_link");
  const GoalSet g = dockingGoalSet(L.problem);
  const CaptureSet cap = dockingCaptureSet(L.problem);
  const double v = L.problem.joints.max_rate, a = L.problem.joints.max_accel;
  const ChebyshevBoundOptions opt;
  const GoalSetTimeBound T = goalSetTimeBoundWithContact(L.model, L.q0, g, v, a, cap, opt);
  const GoalSetTimeBound again = goalSetTimeBoundWithContact(L.model, L.q0, g, v, a, cap, opt);
  std::printf("[chain_41_link] %s\n", T.message.c_str());
  EXPECT_EQ(T.time, again.time);
  EXPECT_EQ(T.trial_boxes, again.trial_boxes);
  EXPECT_LE(T.trial_boxes, opt.max_trial_boxes);
  EXPECT_GT(T.time, T.distance_time * 1.01);  // measured: 1.2565 s against 1.2310 s
  ASSERT_EQ(T.witness.size(), L.model.N);
  EXPECT_LE(T.time, T.upper);
  PlanOptions po;
  po.collocation.terminal_posture = T.witness;
  po.compare_resolved_rate = false;
  const PlanResult r = plan(L.problem, po);
  ASSERT_EQ(r.status, PlanStatus::Planned) << r.message;
  const double Tplan = r.optimization->trajectory.duration();
  std::printf("[chain_41_link] plan to the relaxation witness: T = %.4f s (witness arrival %.4f s)\n", Tplan, T.upper);
  EXPECT_LE(T.time, Tplan);
  EXPECT_LE(T.upper, Tplan * (1.0 + 1e-6));  // the relaxation is below every NLP trajectory
}
