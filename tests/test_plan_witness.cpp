// The witness start (planner/plan.hpp "Witness start", docs/physics.md §10): sampling to one given
// goal posture (SamplingOptions::goal_posture, with the checks of whyNotGoalConfiguration), and a
// long chain whose sampled plan is a poor local optimum re-planned from the bound's witness.
#include "planner/plan.hpp"

#include "collocation_fixtures.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/goal_postures.hpp"
#include "planner/sampling.hpp"
#include "planner/structure_checker.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace symdock;

using symdock::testing_fixtures::problemPath;
using symdock::testing_fixtures::startPosture;

namespace {

DockingProblem load(const std::string& name) { return loadProblem(problemPath(name)); }

}  // namespace

// A goal configuration of the target handed over as the only goal: the path ends exactly there.
TEST(SamplingGoalPosture, PlansToThePostureGiven) {
  const DockingProblem p = load("homogeneous_12_link");
  const VecX q0 = startPosture(p);
  const StructureChecker checker(p);
  const std::vector<VecX> goals = goalConfigurations(p, checker, q0);
  ASSERT_GE(goals.size(), 2u);
  for (const VecX& g : {goals.front(), goals.back()}) {
    EXPECT_EQ(whyNotGoalConfiguration(p, checker, g), "");
    SamplingOptions o;
    o.goal_posture = g;
    const SamplingResult r = planJointPath(p, q0, o);
    ASSERT_EQ(r.status, SamplingResult::Status::Solved) << r.message;
    EXPECT_EQ(r.goal_states, 1u);
    EXPECT_LE((r.path.back() - g).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((r.goal - g).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((r.path.front() - q0).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// A posture that is not a goal is refused with the reason, before any sampling.
TEST(SamplingGoalPosture, RefusesWhatIsNotAGoal) {
  const DockingProblem p = load("homogeneous_12_link");
  const VecX q0 = startPosture(p);
  const StructureChecker checker(p);
  EXPECT_NE(whyNotGoalConfiguration(p, checker, q0).find("from the target"), std::string::npos);
  EXPECT_NE(whyNotGoalConfiguration(p, checker, VecX::Zero(q0.size() + 1)).find("size"), std::string::npos);
  SamplingOptions o;
  o.goal_posture = q0;
  const SamplingResult r = planJointPath(p, q0, o);
  EXPECT_EQ(r.status, SamplingResult::Status::InfeasibleTarget);
  EXPECT_NE(r.message.find("the goal posture is not a valid goal: end A is"), std::string::npos) << r.message;
  DockingProblem moving = p;
  moving.target.velocity = Vec2(0.001, 0.0);
  EXPECT_THROW(planJointPath(moving, q0, o), std::invalid_argument);
}

// chain_41_link: the sampled path's branch plans about 17 % above the relaxation's witness time;
// the witness start lands within 0.2 % of it, and the kept plan is the faster one, flown and still
// above the certified bound. Without the witness start (gap +inf) the plan is the slower one.
TEST(PlanWitnessStart, LongChainReplannedFromTheWitness) {
  const DockingProblem p = load("chain_41_link");
  PlanOptions o;
  o.compare_resolved_rate = false;
  o.sampling.straight_first = false;  // RRTConnect's path, to another goal than the nearest
  const PlanResult with = plan(p, o);
  ASSERT_EQ(with.status, PlanStatus::Planned) << with.message;
  ASSERT_TRUE(with.bound.has_value());
  ASSERT_EQ(with.bound->witness.size(), 20);
  EXPECT_TRUE(with.witness_start);
  const double T = with.optimization->duration, t_witness = with.bound->witness_time;
  EXPECT_GE(T, with.bound->value);
  EXPECT_GE(t_witness, with.bound->value);
  EXPECT_LE(T, 1.002 * t_witness);

  o.witness_start_gap = std::numeric_limits<double>::infinity();
  const PlanResult without = plan(p, o);
  ASSERT_EQ(without.status, PlanStatus::Planned) << without.message;
  EXPECT_FALSE(without.witness_start);
  EXPECT_GT(without.optimization->duration, 1.1 * T);
  EXPECT_LT(without.optimization->iterations, with.optimization->iterations);  // both solves counted

  o.witness_start_gap = -1.0;
  EXPECT_THROW(plan(p, o), std::invalid_argument);
}

namespace {

/// The default plan of `p`, which must land within the witness start's gap of the bound's witness
/// time without a witness start.
PlanResult planWithinTheGap(const DockingProblem& p, const PlanOptions& o) {
  PlanResult r = plan(p, o);
  EXPECT_EQ(r.status, PlanStatus::Planned) << r.message;
  EXPECT_TRUE(r.bound.has_value() && std::isfinite(r.bound->witness_time) && r.optimization);
  if (!r.bound || !r.optimization) return r;
  EXPECT_FALSE(r.witness_start);
  EXPECT_GE(r.optimization->duration, r.bound->value);
  EXPECT_LE(r.optimization->duration, (1.0 + o.witness_start_gap) * r.bound->witness_time);
  return r;
}

}  // namespace

// chain_41_link with straight first (the default): the nearest goal's branch is the witness's, so
// the first solve lands within the gap and no second solve is made; the same T as the witness
// start above.
TEST(PlanWitnessStart, TheStraightMotionsBranchNeedsNoWitnessStart) {
  const DockingProblem p = load("chain_41_link");
  PlanOptions o;
  o.compare_resolved_rate = false;
  const PlanResult r = planWithinTheGap(p, o);
  ASSERT_TRUE(r.optimization && r.sampling);
  EXPECT_EQ(r.sampling->path_source, SamplingResult::PathSource::StraightFirst);
  o.sampling.straight_first = false;
  const PlanResult sampled = plan(p, o);
  ASSERT_EQ(sampled.status, PlanStatus::Planned) << sampled.message;
  EXPECT_TRUE(sampled.witness_start);
  EXPECT_NEAR(r.optimization->duration, sampled.optimization->duration, 1e-9 * r.optimization->duration);
  EXPECT_LT(r.optimization->iterations, sampled.optimization->iterations);
}

// A plan already within the gap of its witness is not re-planned (homogeneous_12_link: ~0.05 %).
TEST(PlanWitnessStart, NotTriedCloseToTheWitness) {
  PlanOptions o;
  o.compare_resolved_rate = false;
  planWithinTheGap(load("homogeneous_12_link"), o);
}

// A moving target: the bound has a witness posture, but a path to one posture is for static targets
// only (SamplingOptions::goal_posture), so the witness start is not tried: the plan is the sampled
// path's, whatever gap it has to the witness (problems/suite/chain21_moving.yaml was an internal
// error).
TEST(PlanWitnessStart, NotTriedForAMovingTarget) {
  const DockingProblem p = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/suite/chain21_moving.yaml");
  ASSERT_FALSE(p.target.velocity.isZero());
  PlanOptions o;
  o.compare_resolved_rate = false;
  o.witness_start_gap = 0.0;  // any gap would ask for it
  const PlanResult r = plan(p, o);
  ASSERT_TRUE(r.bound.has_value());
  EXPECT_EQ(r.bound->witness.size(), makeSymmetricModel(p.chain).N);
  EXPECT_FALSE(r.witness_start);
  EXPECT_EQ(r.status, PlanStatus::Planned) << r.message;
}

// The bound proved on a thread of its own while the first solve runs (PlanOptions::concurrent_bound,
// the default) gives the plan of the bound proved first: the witness start waits for it (chain_41_link
// from RRTConnect's path), and so does the end of the first attempt when no witness start is tried
// (the moving target). The stage lines keep their order: the bound's before the optimisation's.
TEST(PlanWitnessStart, TheConcurrentBoundPlansAsTheSequentialOne) {
  const DockingProblem chain41 = load("chain_41_link");
  const DockingProblem moving = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/suite/chain21_moving.yaml");
  for (const DockingProblem* p : {&chain41, &moving}) {
    PlanOptions o;
    o.compare_resolved_rate = false;
    o.sampling.straight_first = false;
    std::vector<std::string> lines;
    o.on_stage = [&lines](int, const std::string& line) { lines.push_back(line); };
    o.concurrent_bound = false;
    const PlanResult sequential = plan(*p, o);
    const std::vector<std::string> sequential_lines = lines;
    lines.clear();
    o.concurrent_bound = true;
    const PlanResult concurrent = plan(*p, o);
    ASSERT_EQ(sequential.status, PlanStatus::Planned) << sequential.message;
    ASSERT_EQ(concurrent.status, PlanStatus::Planned) << concurrent.message;
    ASSERT_TRUE(sequential.bound && concurrent.bound && sequential.optimization && concurrent.optimization);
    EXPECT_EQ(concurrent.bound->value, sequential.bound->value);
    EXPECT_EQ(concurrent.bound->boxes, sequential.bound->boxes);
    EXPECT_EQ(concurrent.bound->witness_time, sequential.bound->witness_time);
    EXPECT_EQ(concurrent.witness_start, sequential.witness_start);
    EXPECT_EQ(concurrent.optimization->duration, sequential.optimization->duration);
    EXPECT_EQ(concurrent.optimization->iterations, sequential.optimization->iterations);
    EXPECT_EQ(concurrent.window_replans, sequential.window_replans);
    EXPECT_EQ(concurrent.optimization->trajectory.times(), sequential.optimization->trajectory.times());
    EXPECT_EQ(concurrent.optimization->trajectory.knotPositions(), sequential.optimization->trajectory.knotPositions());
    ASSERT_EQ(lines.size(), sequential_lines.size());
    for (std::size_t i = 0; i < lines.size(); ++i) {
      EXPECT_EQ(lines[i].substr(0, lines[i].find(' ')), sequential_lines[i].substr(0, sequential_lines[i].find(' ')))
          << i << ": " << lines[i];
    }
  }
  EXPECT_TRUE(chain41.target.velocity.isZero() && !moving.target.velocity.isZero());
}

// PlanOptions::known_bound: an earlier plan's bound of the same problem is used as proved, and the
// plan is the one that proves it itself (the robust planner's re-plans); the bound of another
// problem (its witness of another size) is refused by name.
TEST(PlanWitnessStart, AKnownBoundGivesThePlanThatProvesIt) {
  const DockingProblem p = load("homogeneous_12_link");
  PlanOptions o;
  o.compare_resolved_rate = false;
  const PlanResult proved = plan(p, o);
  ASSERT_EQ(proved.status, PlanStatus::Planned) << proved.message;
  ASSERT_TRUE(proved.bound && proved.optimization);
  ASSERT_GT(proved.bound->boxes, 0u);
  std::vector<std::string> lines;
  o.on_stage = [&lines](int, const std::string& line) { lines.push_back(line); };
  o.known_bound = &*proved.bound;
  const PlanResult reused = plan(p, o);
  ASSERT_EQ(reused.status, PlanStatus::Planned) << reused.message;
  ASSERT_TRUE(reused.bound && reused.optimization);
  EXPECT_EQ(reused.bound->value, proved.bound->value);
  EXPECT_EQ(reused.bound->witness, proved.bound->witness);
  EXPECT_EQ(reused.optimization->duration, proved.optimization->duration);
  EXPECT_EQ(reused.optimization->iterations, proved.optimization->iterations);
  EXPECT_EQ(reused.witness_start, proved.witness_start);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_NE(lines[1].find("(an earlier plan's proof)"), std::string::npos) << lines[1];

  DockingTimeBound other = *proved.bound;
  other.witness = VecX::Zero(proved.bound->witness.size() + 1);
  o.known_bound = &other;
  try {
    plan(p, o);
    ADD_FAILURE() << "the bound of another problem was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PlanOptions.known_bound"), std::string::npos) << e.what();
  }
}
