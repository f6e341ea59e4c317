// Tests of planner/sampling: validity and certified motions, goal configurations, planning on the
// shipped problems with every planner, reproducibility, and the failure statuses.
#include "planner/sampling.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/trajectory.hpp"
#include "problems/problem.hpp"

#include "collocation_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace symdock;
using symdock::testing_fixtures::startPosture;

namespace {

constexpr double kPi = std::numbers::pi;
const std::string kDir = SYMDOCK_PROBLEMS_DIR;

DockingProblem load(const std::string& name) { return loadProblem(kDir + "/" + name); }


/// Every point along the polyline at steps of at most `step` rad (max norm) is valid.
void expectPathValid(const StructureChecker& checker, const std::vector<VecX>& path, double step = 1e-3) {
  ASSERT_FALSE(path.empty());
  int checked = 0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const VecX a = path[k], d = path[k + 1] - path[k];
    const int n = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / step)));
    for (int i = 0; i <= n; ++i) {
      const VecX q = a + d * (static_cast<double>(i) / n);
      ASSERT_TRUE(checker.isValid(q)) << "segment " << k << " at " << i << "/" << n << ": " << checker.whyInvalid(q);
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

void expectAtGoal(const DockingProblem& p, const SamplingResult& r) {
  const SymmetricModel model = makeSymmetricModel(p.chain);
  ASSERT_EQ(r.goal.size(), model.N);
  EXPECT_EQ(r.goal, r.path.back());
  EXPECT_LT((endA(model, r.goal) - p.target.position).norm(), 1e-8);
  if (p.target.docking_axis) {
    EXPECT_LE(std::abs(wrapAngle(model.c.dot(r.goal) - *p.target.docking_axis)), p.target.axis_tolerance + 1e-12);
  }
}

Obstacle circle(const Vec2& c, double r) {
  Obstacle o;
  o.kind = Obstacle::Kind::Circle;
  o.circle = {c, r};
  return o;
}

/// obstacles_12_link with one more disc on the straight joint-space line from the start to the goals
/// (which RRTConnect takes in the shipped problem), placed where it leaves the start and some goals
/// valid but blocks every straight start-goal motion, so that the planners have to search.
DockingProblem blockedStraightLine() {
  const DockingProblem shipped = loadProblem(kDir + "/obstacles_12_link.yaml");
  const VecX q0 = startPosture(shipped);
  const StructureChecker free_checker(shipped);
  const std::vector<VecX> free_goals = goalConfigurations(shipped, free_checker, q0);
  const SymmetricModel model = makeSymmetricModel(shipped.chain);
  for (double f : {0.5, 0.4, 0.6, 0.3, 0.7}) {
    Points2 pts;
    fullChainPoints(model, q0 + f * (free_goals.front() - q0), pts);
    for (int k = 0; k < shipped.chain.numLinks(); ++k) {
      for (double t : {0.5, 0.25, 0.75}) {
        DockingProblem p = shipped;
        p.obstacles.push_back(circle((1 - t) * pts.col(k) + t * pts.col(k + 1), 0.03));
        const StructureChecker checker(p);
        if (!checker.isValid(q0)) continue;
        const std::vector<VecX> goals = goalConfigurations(p, checker, q0);
        if (goals.empty()) continue;
        bool blocked = true;
        for (const VecX& g : goals) blocked = blocked && !checker.checkMotion(q0, g);
        if (blocked) return p;
      }
    }
  }
  ADD_FAILURE() << "no blocking disc found";
  return shipped;
}

/// FNV-1a over the bytes of every waypoint: printed, so that runs in separate processes can be compared.
std::uint64_t pathHash(const std::vector<VecX>& path) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const VecX& q : path) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(q.data());
    for (std::size_t i = 0; i < sizeof(double) * static_cast<std::size_t>(q.size()); ++i) {
      h = (h ^ bytes[i]) * 0x100000001b3ULL;
    }
  }
  return h;
}

double pathDistance(const std::vector<VecX>& a, const std::vector<VecX>& b) {
  if (a.size() != b.size()) return 1.0;
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return d;
}

}  // namespace

// First in the file: OMPL must not have produced any seed yet when the global seed is set.
TEST(Sampling, GlobalSeedIsSetOnce) {
  EXPECT_TRUE(setGlobalSeed(7));
  EXPECT_TRUE(setGlobalSeed(7));
  EXPECT_FALSE(setGlobalSeed(8));
}

TEST(StructureChecker, ValidityAndCertifiedRadius) {
  const DockingProblem p = load("obstacles_12_link.yaml");
  const StructureChecker checker(p);
  const int N = checker.dimension();
  EXPECT_EQ(N, 6);
  const VecX q0 = startPosture(p);
  EXPECT_TRUE(checker.isValid(q0)) << checker.whyInvalid(q0);
  EXPECT_EQ(checker.whyInvalid(q0), "");
  VecX out = q0;
  out(2) = 3.0;  // beyond 170 deg
  EXPECT_FALSE(checker.isValid(out));
  EXPECT_NE(checker.whyInvalid(out).find("joint 3"), std::string::npos);
  // The stretched posture q = 0 is singular (docs/physics.md §6) and collision-free: valid (docs/physics.md §9, singular
  // postures are not obstacles).
  VecX straight = VecX::Zero(N);
  EXPECT_LT(checker.sigmaMin(straight), 1e-12);
  EXPECT_TRUE(checker.isValid(straight)) << checker.whyInvalid(straight);
  EXPECT_THROW(checker.isValid(VecX::Zero(N + 1)), std::invalid_argument);

  // Every q' with Lambda(q' - q) <= r(q) is valid (the ball the radius certifies).
  const CollisionModel& cm = checker.collision();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int balls = 0;
  for (int trial = 0; trial < 3000 && balls < 300; ++trial) {
    VecX q(N);
    for (int i = 0; i < N; ++i) q(i) = 2.9 * U(rng);
    const double r = checker.certifiedRadius(q);
    if (r <= 0.0) continue;
    ++balls;
    for (int s = 0; s < 20; ++s) {
      VecX dq(N);
      for (int i = 0; i < N; ++i) dq(i) = U(rng);
      dq *= r / displacementBound(cm, dq);  // on the boundary of the certified ball
      const VecX q2 = q + dq;
      if (!checker.withinLimits(q2)) continue;
      EXPECT_TRUE(checker.isValid(q2)) << checker.whyInvalid(q2);
    }
  }
  EXPECT_GE(balls, 100);
}

TEST(StructureChecker, CertifiedMotionsHaveNoInvalidSampleAt1e4) {
  const DockingProblem p = load("obstacles_12_link.yaml");
  const StructureChecker checker(p);
  const int N = checker.dimension();
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int certified = 0, rejected = 0;
  for (int trial = 0; trial < 4000 && certified < 40; ++trial) {
    VecX q1(N), dq(N);
    const double scale = trial % 2 ? 1.5 : 0.4;
    for (int i = 0; i < N; ++i) q1(i) = 2.9 * U(rng), dq(i) = scale * U(rng);
    const VecX q2 = (q1 + dq).cwiseMax(checker.lower()).cwiseMin(checker.upper());
    if (!checker.isValid(q1) || !checker.isValid(q2)) continue;
    double last = -1.0;
    const bool ok = checker.checkMotion(q1, q2, &last);
    EXPECT_EQ(ok, checker.checkMotion(q1, q2));
    if (!ok) {
      ++rejected;
      EXPECT_GE(last, 0.0);
      EXPECT_LT(last, 1.0);
      // Up to the reported fraction the motion is certified.
      if (last > 0.0) {
        EXPECT_TRUE(checker.checkMotion(q1, q1 + last * (q2 - q1)));
      }
      continue;
    }
    ++certified;
    const int n = static_cast<int>(std::ceil((q2 - q1).cwiseAbs().maxCoeff() / 1e-4));
    for (int i = 0; i <= n; ++i) {
      const VecX q = q1 + (q2 - q1) * (static_cast<double>(i) / n);
      ASSERT_TRUE(checker.isValid(q)) << checker.whyInvalid(q);
    }
  }
  EXPECT_GE(certified, 40);
  EXPECT_GT(rejected, 0);
}

// docs/physics.md §9: the singular set of J_v is a hypersurface, not an obstacle. A straight motion through the
// stretched (singular) posture, on which det(J_v J_v^T) and det J_v change sign, is certified.
TEST(StructureChecker, MotionsThroughTheSingularSetAreCertified) {
  const DockingProblem p = load("matunaga_four_link.yaml");
  const StructureChecker checker(p);
  const SymmetricModel model = makeSymmetricModel(p.chain);
  SymmetricData data(model);
  const VecX a = VecX::Constant(2, 0.3), b = VecX::Constant(2, -0.3);
  const auto det = [&](const VecX& q) {
    computeJacobian(model, data, q);
    return squareJacobianDeterminant(data);
  };
  EXPECT_LT(det(a) * det(b), 0.0);  // opposite sides of the fold
  EXPECT_LT(checker.sigmaMin(VecX::Zero(2)), 1e-12);
  EXPECT_TRUE(checker.checkMotion(a, b));
}

// structure_checker.hpp: with a Deadline that has expired (here its stop flag), every motion check
// rejects at once, and planJointPath ends without a path (the caller throws: plan.cpp).
TEST(StructureChecker, AnExpiredDeadlineRejectsEveryMotion) {
  const DockingProblem p = load("matunaga_four_link.yaml");
  StructureChecker checker(p);
  const VecX a = VecX::Constant(2, 0.3), b = VecX::Constant(2, -0.3);
  std::atomic<bool> stop{false};
  const Deadline deadline(&stop);
  checker.setDeadline(&deadline);
  EXPECT_TRUE(checker.checkMotion(a, b));
  stop.store(true);
  double last = -1.0;
  EXPECT_FALSE(checker.checkMotion(a, b, &last));
  EXPECT_EQ(last, 0.0);
  EXPECT_TRUE(checker.isValid(a));  // validity itself does not depend on it
  checker.setDeadline(nullptr);
  EXPECT_TRUE(checker.checkMotion(a, b));

  SamplingOptions o;
  o.deadline = &deadline;
  const SamplingResult r = planJointPath(p, startPosture(p), o);
  EXPECT_NE(r.status, SamplingResult::Status::Solved);
}

TEST(Sampling, GoalConfigurationsReachTheTargetAndAreValid) {
  for (const char* name : {"matunaga_four_link.yaml", "obstacles_12_link.yaml"}) {
    const DockingProblem p = load(name);
    const StructureChecker checker(p);
    const VecX q0 = startPosture(p);
    const std::vector<VecX> goals = goalConfigurations(p, checker, q0);
    ASSERT_FALSE(goals.empty()) << name;
    const SymmetricModel model = makeSymmetricModel(p.chain);
    for (const VecX& g : goals) {
      EXPECT_TRUE(checker.isValid(g)) << name;
      EXPECT_GE(checker.sigmaMin(g), kGoalSingularMargin * model.total_length) << name;  // the goal margin
      EXPECT_LT((endA(model, g) - p.target.position).norm(), 1e-8) << name;
      if (p.target.docking_axis) {
        EXPECT_LE(std::abs(wrapAngle(model.c.dot(g) - *p.target.docking_axis)), p.target.axis_tolerance + 1e-12);
      }
    }
    for (std::size_t k = 1; k < goals.size(); ++k) {
      EXPECT_LE((goals[k - 1] - q0).norm(), (goals[k] - q0).norm());
    }
  }
}

TEST(Sampling, ShippedProblemsSolvedCollisionFree) {
  for (const char* name : {"matunaga_four_link.yaml", "obstacles_12_link.yaml"}) {
    const DockingProblem p = load(name);
    SamplingOptions o;
    o.straight_first = false;  // the planner's path
    o.max_iterations = 20000;  // an iteration budget, not the clock (time_limit does not bind)
    o.time_limit = 600.0;
    const SamplingResult r = planJointPath(p, startPosture(p), o);
    ASSERT_EQ(r.status, SamplingResult::Status::Solved) << name << ": " << r.message;
    std::cout << "[ timing   ] " << name << " RRTConnect: total " << r.time << " s, solve " << r.planning_time
              << " s, " << r.path.size() << " waypoints, length " << r.path_length << " rad, " << r.goal_states
              << " goal states\n";
    EXPECT_EQ(r.path.front(), startPosture(p));
    expectAtGoal(p, r);
    const StructureChecker checker(p);
    expectPathValid(checker, r.path);
    for (std::size_t k = 1; k < r.path.size(); ++k) {
      EXPECT_LE((r.path[k] - r.path[k - 1]).cwiseAbs().maxCoeff(), o.resolution + 1e-12);
    }
    EXPECT_EQ(r.planner, "RRTConnect");
    EXPECT_EQ(r.path_source, SamplingResult::PathSource::Planner);
  }
}

// Straight first (sampling.hpp): where the straight motion to a goal configuration certifies, the
// path is the straight motion to the nearest such goal, interpolated at the resolution, and no
// planner runs; where none certifies, the planner's path.
TEST(Sampling, StraightFirstIsTheCertifiedStraightMotionToTheNearestSuchGoal) {
  for (const char* name : {"matunaga_four_link.yaml", "obstacles_12_link.yaml", "homogeneous_12_link.yaml"}) {
    const DockingProblem p = load(name);
    const VecX q0 = startPosture(p);
    const StructureChecker checker(p);
    const std::vector<VecX> goals = goalConfigurations(p, checker, q0);
    ASSERT_FALSE(goals.empty()) << name;
    const VecX* nearest = nullptr;  // the nearest goal whose straight motion certifies
    for (const VecX& g : goals) {
      if (checker.checkMotion(q0, g) && (!nearest || (g - q0).norm() < (*nearest - q0).norm())) nearest = &g;
    }
    ASSERT_NE(nearest, nullptr) << name;
    const SamplingResult r = planJointPath(p, q0, SamplingOptions{});
    ASSERT_EQ(r.status, SamplingResult::Status::Solved) << name << ": " << r.message;
    EXPECT_EQ(r.path_source, SamplingResult::PathSource::StraightFirst) << name;
    EXPECT_EQ(r.planning_time, 0.0) << name;
    EXPECT_EQ(r.goal, *nearest) << name;
    EXPECT_EQ(r.path.front(), q0) << name;
    EXPECT_NEAR(r.path_length, (*nearest - q0).norm(), 1e-12 * (1.0 + r.path_length)) << name;
    expectAtGoal(p, r);
    expectPathValid(checker, r.path);
    const double steps = std::ceil((*nearest - q0).cwiseAbs().maxCoeff() / SamplingOptions{}.resolution);
    EXPECT_EQ(r.path.size(), static_cast<std::size_t>(steps) + 1) << name;
    for (std::size_t k = 1; k < r.path.size(); ++k) {  // on the segment, evenly
      const VecX expected = q0 + (*nearest - q0) * (static_cast<double>(k) / steps);
      EXPECT_LE((r.path[k] - expected).cwiseAbs().maxCoeff(), 1e-12) << name << " waypoint " << k;
    }
    EXPECT_NE(r.message.find("no planner run"), std::string::npos) << r.message;
  }
  // Blocked: no straight motion certifies, the planner runs.
  const DockingProblem b = blockedStraightLine();
  SamplingOptions o;
  o.max_iterations = 3000;
  o.time_limit = 60.0;  // not binding
  const SamplingResult r = planJointPath(b, startPosture(b), o);
  ASSERT_EQ(r.status, SamplingResult::Status::Solved) << r.message;
  EXPECT_EQ(r.path_source, SamplingResult::PathSource::Planner);
  EXPECT_EQ(r.planner, "RRTConnect");
}

TEST(Sampling, EveryPlannerNameWorks) {
  const DockingProblem p = load("matunaga_four_link.yaml");
  const StructureChecker checker(p);
  for (const char* planner : {"RRTConnect", "RRT", "RRTstar", "BITstar", "PRM", "PRMstar"}) {
    SamplingOptions o;
    o.planner = planner;
    o.straight_first = false;  // the planner's path
    o.max_iterations = 20000;  // the optimal planners stop at their cost threshold within it
    o.time_limit = 600.0;      // not binding
    const SamplingResult r = planJointPath(p, startPosture(p), o);
    ASSERT_EQ(r.status, SamplingResult::Status::Solved) << planner << ": " << r.message;
    std::cout << "[ timing   ] matunaga_four_link " << planner << " (" << r.planner << "): solve " << r.planning_time
              << " s, length " << r.path_length << " rad\n";
    expectAtGoal(p, r);
    expectPathValid(checker, r.path);
    if (std::string(planner) == "BITstar") {
      EXPECT_EQ(r.planner, "kBITstar");
    }
  }
  SamplingOptions bad;
  bad.planner = "NoSuchPlanner";
  EXPECT_THROW(planJointPath(p, startPosture(p), bad), std::invalid_argument);
  bad = {};
  bad.time_limit = 0.0;
  EXPECT_THROW(planJointPath(p, startPosture(p), bad), std::invalid_argument);
  EXPECT_THROW(planJointPath(p, VecX::Zero(3), SamplingOptions{}), std::invalid_argument);
}

TEST(Sampling, ObstacleProblemWithOptimalPlanners) {
  const DockingProblem p = load("obstacles_12_link.yaml");
  const StructureChecker checker(p);
  for (const char* planner : {"RRTstar", "BITstar"}) {
    SamplingOptions o;
    o.planner = planner;
    o.straight_first = false;  // the planner's path
    o.max_iterations = 20000;
    o.time_limit = 600.0;  // not binding
    const SamplingResult r = planJointPath(p, startPosture(p), o);
    ASSERT_EQ(r.status, SamplingResult::Status::Solved) << planner << ": " << r.message;
    std::cout << "[ timing   ] obstacles_12_link " << planner << ": solve " << r.planning_time << " s, length "
              << r.path_length << " rad\n";
    expectAtGoal(p, r);
    expectPathValid(checker, r.path);
  }
}

TEST(Sampling, BlockedStraightLineNeedsSearch) {
  const DockingProblem p = blockedStraightLine();
  const VecX q0 = startPosture(p);
  const StructureChecker checker(p);
  ASSERT_TRUE(checker.isValid(q0));
  const std::vector<VecX> goals = goalConfigurations(p, checker, q0);
  ASSERT_FALSE(goals.empty());
  for (const VecX& g : goals) EXPECT_FALSE(checker.checkMotion(q0, g));  // no straight connection
  for (const char* planner : {"RRTConnect", "RRTstar", "BITstar"}) {
    SamplingOptions o;
    o.planner = planner;
    o.time_limit = 60.0;     // not binding (no wall-clock dependence, also under sanitizers):
    o.max_iterations = 3000; // the optimal planners stop here (their cost threshold is not reachable)
    const SamplingResult r = planJointPath(p, q0, o);
    ASSERT_EQ(r.status, SamplingResult::Status::Solved) << planner << ": " << r.message;
    std::cout << "[ timing   ] obstacles_12_link + blocking disc " << planner << ": solve " << r.planning_time
              << " s, total " << r.time << " s, length " << r.path_length << " rad, " << r.path.size()
              << " waypoints\n";
    expectAtGoal(p, r);
    expectPathValid(checker, r.path);
    if (std::string(planner) == "RRTConnect") {  // simplification shortens and keeps validity
      o.simplify = false;
      const SamplingResult raw = planJointPath(p, q0, o);
      ASSERT_EQ(raw.status, SamplingResult::Status::Solved) << planner << ": " << raw.message;
      std::cout << "[ timing   ]   without simplification: length " << raw.path_length << " rad\n";
      expectPathValid(checker, raw.path);
      EXPECT_LT(r.path_length, raw.path_length);
    }
  }
}

class SameSeed : public ::testing::TestWithParam<const char*> {};

TEST_P(SameSeed, GivesTheIdenticalPathInOneProcess) {
  const DockingProblem p = blockedStraightLine();
  const VecX q0 = startPosture(p);
  SamplingOptions o;
  o.planner = GetParam();
  o.seed = 42;
  o.time_limit = 30.0;     // not binding: the planners stop by their own criterion or ...
  o.max_iterations = 2000; // ... by this deterministic iteration budget
  const SamplingResult a = planJointPath(p, q0, o);
  const SamplingResult b = planJointPath(p, q0, o);
  ASSERT_EQ(a.status, SamplingResult::Status::Solved) << o.planner << ": " << a.message;
  ASSERT_EQ(b.status, SamplingResult::Status::Solved) << o.planner << ": " << b.message;
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t k = 0; k < a.path.size(); ++k) EXPECT_EQ(a.path[k], b.path[k]) << "waypoint " << k;
  std::cout << "[ timing   ] " << o.planner << " 2000 iterations: solve " << a.planning_time << " s / "
            << b.planning_time << " s, length " << a.path_length << " rad, " << a.path.size()
            << " waypoints, path hash " << std::hex << pathHash(a.path) << std::dec << "\n";
}

// PRM and PRMstar: OMPL's PRM::solve() checks for a solution in a second thread; SerialPRM does not.
INSTANTIATE_TEST_SUITE_P(Planners, SameSeed, ::testing::Values("RRTConnect", "RRTstar", "BITstar", "PRM", "PRMstar"));

TEST(Sampling, SerialPrmStopsAtTheCostThresholdReproducibly) {
  // Without an iteration limit: PRM / PRM* must stop by their own criterion (a path within the cost
  // threshold), long before the generous time limit, with the same path each time; another seed gives
  // a valid path too.
  const DockingProblem p = blockedStraightLine();
  const VecX q0 = startPosture(p);
  const StructureChecker checker(p);
  for (const char* planner : {"PRM", "PRMstar"}) {
    SamplingOptions o;
    o.planner = planner;
    o.seed = 9;
    o.time_limit = 60.0;
    o.cost_threshold_factor = 3.5;  // reachable here (1.5 is not: see SameSeed)
    const SamplingResult a = planJointPath(p, q0, o);
    const SamplingResult b = planJointPath(p, q0, o);
    ASSERT_EQ(a.status, SamplingResult::Status::Solved) << planner << ": " << a.message;
    ASSERT_EQ(b.status, SamplingResult::Status::Solved) << planner << ": " << b.message;
    EXPECT_EQ(a.planner, planner);
    ASSERT_EQ(a.path.size(), b.path.size()) << planner;
    for (std::size_t k = 0; k < a.path.size(); ++k) EXPECT_EQ(a.path[k], b.path[k]) << planner << " waypoint " << k;
    expectAtGoal(p, a);
    expectPathValid(checker, a.path);
    o.seed = 10;
    const SamplingResult c = planJointPath(p, q0, o);
    ASSERT_EQ(c.status, SamplingResult::Status::Solved) << planner << ": " << c.message;
    expectAtGoal(p, c);
    expectPathValid(checker, c.path);
    std::cout << "[ timing   ] obstacles_12_link + blocking disc " << planner << " to the cost threshold: solve "
              << a.planning_time << " s / " << b.planning_time << " s, length " << a.path_length << " rad, path hash "
              << std::hex << pathHash(a.path) << std::dec << "; seed 10: solve " << c.planning_time << " s, length "
              << c.path_length << " rad\n";
  }
}

TEST(Sampling, DifferentSeedsExploreDifferently) {
  const DockingProblem p = blockedStraightLine();
  const VecX q0 = startPosture(p);
  // At least one of a few other seeds gives another path.
  SamplingOptions o;
  o.seed = 1;
  const SamplingResult ref = planJointPath(p, q0, o);
  ASSERT_EQ(ref.status, SamplingResult::Status::Solved);
  bool differs = false;
  for (std::uint64_t s = 2; s < 6 && !differs; ++s) {
    o.seed = s;
    const SamplingResult r = planJointPath(p, q0, o);
    ASSERT_EQ(r.status, SamplingResult::Status::Solved);
    differs = pathDistance(ref.path, r.path) > 1e-9;
  }
  EXPECT_TRUE(differs);
}

TEST(Sampling, InfeasibleTargetOutsideTheWorkspaceSkipsThePlanner) {
  DockingProblem p = load("matunaga_four_link.yaml");
  p.target.position = Vec2(0.9, 0.3);  // beyond the reach a = 0.6 m
  const SamplingResult r = planJointPath(p, startPosture(p), SamplingOptions{});
  EXPECT_EQ(r.status, SamplingResult::Status::InfeasibleTarget) << r.message;
  EXPECT_STREQ(toString(r.status), "infeasible_target");
  EXPECT_NE(r.message.find("outside the symmetric workspace"), std::string::npos);
  EXPECT_EQ(r.planning_time, 0.0);
  EXPECT_TRUE(r.path.empty());

  // Inside the workspace but every IK solution collides: also infeasible (no valid goal).
  DockingProblem q = load("matunaga_four_link.yaml");
  q.obstacles.push_back(circle(q.target.position, 0.05));
  const SamplingResult r2 = planJointPath(q, startPosture(q), SamplingOptions{});
  EXPECT_EQ(r2.status, SamplingResult::Status::InfeasibleTarget) << r2.message;
  EXPECT_NE(r2.message.find("no valid goal configuration"), std::string::npos);
  EXPECT_EQ(r2.planning_time, 0.0);
}

TEST(Sampling, InvalidStart) {
  DockingProblem p = load("matunaga_four_link.yaml");
  const VecX q0 = startPosture(p);
  const SymmetricModel model = makeSymmetricModel(p.chain);
  p.obstacles.push_back(circle(endA(model, q0), 0.03));  // on end A's start position
  const SamplingResult r = planJointPath(p, q0, SamplingOptions{});
  EXPECT_EQ(r.status, SamplingResult::Status::InvalidStart) << r.message;
  EXPECT_NE(r.message.find("link 1 vs obstacle 1"), std::string::npos) << r.message;
  EXPECT_STREQ(toString(r.status), "invalid_start");
  VecX beyond = startPosture(load("matunaga_four_link.yaml"));
  beyond(0) = -3.1;  // outside the -170 deg limit
  const SamplingResult r2 = planJointPath(load("matunaga_four_link.yaml"), beyond, SamplingOptions{});
  EXPECT_EQ(r2.status, SamplingResult::Status::InvalidStart) << r2.message;
}

TEST(Sampling, GoalsAcrossTheSingularSetArePlannedThroughIt) {
  // docs/physics.md §9: the singular set is not an obstacle. For N = 2, J_v is square and det(J_v) is
  // continuous, so a path from the start to a posture with the other sign of det(J_v) crosses the
  // singular set. Pick a target with inverse-kinematics branches of both signs and put a disc on
  // link 1 of every branch of the start's sign: every valid goal lies across the fold (with a
  // singular margin in the validity rule, this problem had no path).
  const DockingProblem base = load("matunaga_four_link.yaml");
  const SymmetricModel model = makeSymmetricModel(base.chain);
  const VecX q0 = startPosture(base);
  const auto det = [&](const VecX& q) {
    SymmetricData d(model);
    computeJacobian(model, d, q);
    return squareJacobianDeterminant(d);
  };
  const double s0 = det(q0);
  ASSERT_NE(s0, 0.0);
  bool built = false;
  DockingProblem p;
  for (double x = 0.15; x <= 0.5 && !built; x += 0.05) {
    for (double y = -0.15; y <= 0.15 && !built; y += 0.05) {
      p = base;
      p.target.position = Vec2(x, y);
      IkOptions ik;
      ik.lower = VecX::Constant(2, base.joints.limit_min);
      ik.upper = VecX::Constant(2, base.joints.limit_max);
      int behind = 0;
      for (const VecX& g : inverseKinematicsBranches(model, p.target.position, ik)) {
        if (det(g) * s0 > 0.0) {
          Points2 pts;
          fullChainPoints(model, g, pts);
          p.obstacles.push_back(circle(0.5 * (pts.col(0) + pts.col(1)), 0.03));
        } else {
          ++behind;
        }
      }
      if (behind == 0 || p.obstacles.empty()) continue;
      const StructureChecker checker(p);
      if (!checker.isValid(q0)) continue;
      const std::vector<VecX> goals = goalConfigurations(p, checker, q0);
      if (goals.empty()) continue;
      bool all_behind = true;
      for (const VecX& g : goals) all_behind = all_behind && det(g) * s0 < 0.0;
      built = all_behind;
    }
  }
  ASSERT_TRUE(built) << "no target with goals only across the singular set";
  SamplingOptions o;
  o.max_iterations = 20000;  // a count budget; RRTConnect stops at its first solution
  o.time_limit = 60.0;
  const SamplingResult r = planJointPath(p, q0, o);
  ASSERT_EQ(r.status, SamplingResult::Status::Solved) << r.message;
  expectAtGoal(p, r);
  const StructureChecker checker(p);
  expectPathValid(checker, r.path);
  EXPECT_LT(det(r.path.back()) * s0, 0.0);
  bool crossed = false;
  for (std::size_t k = 1; k < r.path.size(); ++k) crossed = crossed || det(r.path[k - 1]) * det(r.path[k]) <= 0.0;
  EXPECT_TRUE(crossed);
}

TEST(Sampling, StaticTargetIsPlannedAtItsPosition) {
  const DockingProblem p = load("matunaga_four_link.yaml");
  const SamplingResult r = planJointPath(p, startPosture(p), SamplingOptions{});
  ASSERT_EQ(r.status, SamplingResult::Status::Solved) << r.message;
  EXPECT_EQ(r.goal_time, 0.0);
  EXPECT_EQ(r.goal_position, p.target.position);
  EXPECT_EQ(r.message.find("moving target"), std::string::npos);
}

TEST(Sampling, MovingTargetIsPlannedAtItsPredictedArrivalPosition) {
  DockingProblem p = load("matunaga_four_link.yaml");
  p.target.velocity = Vec2(-0.01, 0.004);  // inwards: p(t) stays in the workspace
  const VecX q0 = startPosture(p);
  const SymmetricModel model = makeSymmetricModel(p.chain);
  const SamplingResult r = planJointPath(p, q0, SamplingOptions{});
  ASSERT_EQ(r.status, SamplingResult::Status::Solved) << r.message;
  EXPECT_GT(r.goal_time, 0.0);
  const Vec2 predicted = p.target.position + p.target.velocity * r.goal_time;
  EXPECT_LT((r.goal_position - predicted).norm(), 1e-15);
  EXPECT_LT((endA(model, r.path.back()) - predicted).norm(), 1e-8);
  EXPECT_NE(r.message.find("converged"), std::string::npos) << r.message;
  // goal_time is the fixed point: the rest-to-rest time to the goal region at goal_position.
  const StructureChecker checker(p);
  const std::vector<VecX> goals = goalConfigurationsAt(p, checker, q0, r.goal_position);
  ASSERT_FALSE(goals.empty());
  double T = 1e300;
  for (const VecX& g : goals) {
    T = std::min(T, minimumJointTime((g - q0).cwiseAbs().maxCoeff(), p.joints.max_rate, p.joints.max_accel, 0.0));
  }
  EXPECT_NEAR(T, r.goal_time, kArrivalTimeTolerance);
  expectPathValid(checker, r.path);
  std::cout << "[ timing   ] moving target: " << r.message << "\n";
}

TEST(Sampling, MovingTargetLeavingTheWorkspaceFallsBackToTheBestValidEstimate) {
  DockingProblem p = load("matunaga_four_link.yaml");
  p.target.velocity = Vec2(0.05, 0.0);  // outwards, 0.05 m from the reach: gone within ~1 s
  const SymmetricModel model = makeSymmetricModel(p.chain);
  const SamplingResult r = planJointPath(p, startPosture(p), SamplingOptions{});
  ASSERT_EQ(r.status, SamplingResult::Status::Solved) << r.message;
  EXPECT_NE(r.message.find("outside the symmetric workspace"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("best valid estimate"), std::string::npos) << r.message;
  EXPECT_EQ(r.goal_time, 0.0);  // the only valid iterate
  EXPECT_EQ(r.goal_position, p.target.position);
  EXPECT_LT((endA(model, r.path.back()) - p.target.position).norm(), 1e-8);
}
