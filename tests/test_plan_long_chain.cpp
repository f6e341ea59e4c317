// A 201-link chain through the planner's stages (planner/goal_postures.hpp, planner/sampling.hpp,
// planner/flight_tracker.hpp): the goal postures seeded from the start when the default IK
// branches all self-collide, the certified straight motion when the sampler finds no path, the
// wide host build of the tracker flying it, and the trackers' compile-time maxima as a LimitsError
// rather than an internal error.
#include "planner/flight_tracker.hpp"
#include "planner/goal_postures.hpp"
#include "planner/sampling.hpp"
#include "planner/structure_checker.hpp"
#include "planner/trajectory.hpp"
#include "planner/validation.hpp"

#include "kinematics/symmetric_model.hpp"

#include "problems/errors.hpp"
#include "problems/problem.hpp"

#include "collocation_fixtures.hpp"
#include "size_problems.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace symdock;
using symdock::testing_fixtures::startPosture;
using symdock::testing_fixtures::warmStart;

namespace {

DockingProblem chain(int links) { return parseProblem(symdock::testing::chainProblemYaml(links), "chain.yaml"); }

}  // namespace

// Every default IK branch of the 201-link chain self-collides; the start-seeded ones do not. Each
// goal returned passes every test of a goal configuration.
TEST(LongChain, GoalPosturesFromTheStartWhenTheDefaultBranchesCollide) {
  const DockingProblem p = chain(201);
  const StructureChecker checker(p);
  const VecX q0 = startPosture(p);
  ASSERT_TRUE(checker.isValid(q0));
  const std::vector<VecX> goals = goalConfigurations(p, checker, q0);
  ASSERT_FALSE(goals.empty());
  for (const VecX& g : goals) EXPECT_EQ(whyNotGoalConfiguration(p, checker, g), "");
}

// A sampler stopped after one iteration finds no path in 100 dimensions; the straight motion to
// the nearest goal is certified collision-free and becomes the path, from the start to that goal.
// With straight first (the default) it is the path before any planner runs.
TEST(LongChain, StraightMotionWhenTheSamplerFindsNoPath) {
  const DockingProblem p = chain(201);
  const StructureChecker checker(p);
  const VecX q0 = startPosture(p);
  SamplingOptions o;
  o.max_iterations = 1;
  const SamplingResult first = planJointPath(p, q0, o);
  ASSERT_EQ(first.status, SamplingResult::Status::Solved) << first.message;
  EXPECT_EQ(first.path_source, SamplingResult::PathSource::StraightFirst);
  o.straight_first = false;
  const SamplingResult r = planJointPath(p, q0, o);
  ASSERT_EQ(r.status, SamplingResult::Status::Solved) << r.message;
  EXPECT_EQ(r.path_source, SamplingResult::PathSource::StraightFallback);
  EXPECT_EQ(r.path, first.path);  // the same goal, the same waypoints
  EXPECT_LE((r.path.front() - q0).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(whyNotGoalConfiguration(p, checker, r.goal), "");
  for (std::size_t k = 1; k < r.path.size(); ++k) EXPECT_TRUE(checker.checkMotion(r.path[k - 1], r.path[k]));
  EXPECT_NE(r.message.find("the straight motion"), std::string::npos) << r.message;
  // A chain the sampler solves keeps the sampler's path.
  const DockingProblem small = chain(12);
  SamplingOptions planner;
  planner.straight_first = false;
  const SamplingResult s = planJointPath(small, startPosture(small), planner);
  ASSERT_EQ(s.status, SamplingResult::Status::Solved) << s.message;
  EXPECT_EQ(s.path_source, SamplingResult::PathSource::Planner);
}

// Beyond the flight build's SDF_MAX_JOINTS the wide host build flies the plan (docs/flight.md §5.1):
// a 201-link manoeuvre validated on the true dynamics.
TEST(LongChain, TheWideBuildFliesMoreJointsThanTheFlightBuild) {
  DockingProblem p = chain(201);
  const SymmetricModel model = makeSymmetricModel(p.chain);
  const VecX q0 = startPosture(p), q1 = q0 + VecX::Constant(q0.size(), 0.05);
  p.target.position = endA(model, q1);
  const Trajectory tr = warmStart(p, {q0, q1}, 31);
  ASSERT_GT(model.N, flightMaxJoints());
  const ValidationResult v = validatePlan(p, tr);
  EXPECT_EQ(v.status, DockingStatus::Captured) << v.message;
  EXPECT_LT(v.final_error, p.control.capture_tolerance);
  EXPECT_LT(v.max_tracking_error, 1e-6);
  ASSERT_FALSE(v.tracker_log.empty());
  EXPECT_EQ(v.tracker_log.back().in.theta.size(), 200);
}

// Beyond the wide build's SDF_MAX_JOINTS the plan can be neither flown nor exported: a LimitsError
// (exit 13) naming the maxima, not an internal error.
TEST(LongChain, BeyondTheTrackersMaximaIsALimitsError) {
  const DockingProblem p = chain(1003);
  const VecX q0 = startPosture(p);
  const Trajectory tr = warmStart(p, {q0, q0 + VecX::Constant(q0.size(), 0.01)}, 31);
  try {
    makeFlightPlanData(p, tr);
    FAIL() << "no LimitsError";
  } catch (const LimitsError& e) {
    EXPECT_EQ(e.code(), kExitLimits);
    const std::string what = e.what();
    EXPECT_NE(what.find("at most 500 symmetric joints (1001 links)"), std::string::npos) << what;
    EXPECT_NE(what.find("N = 501"), std::string::npos) << what;
  }
}
