// The three-stage planning pipeline (planner/plan.hpp): sampling -> collocation -> validation on
// the true dynamics.
#include "planner/plan.hpp"

#include "dynamics/problem_setup.hpp"
#include "dynamics/symmetric_dynamics.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include <algorithm>
#include <atomic>
#include <string>
#include <vector>

using namespace symdock;

namespace {

DockingProblem load(const std::string& name) { return loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml"); }

PlanOptions options(PlanningSpec::Objective objective, std::uint64_t seed = 1) {
  PlanOptions o;
  o.objective = objective;
  o.sampling.seed = seed;
  return o;
}

/// The exact peaks of the planned trajectory (Trajectory::peaks: between the knots too) and its
/// fine-resolution torque peak within every joint limit, to the export's 1e-9 relative (plan.hpp
/// "Retiming"); T is the retimed trajectory's.
void expectWithinLimits(const DockingProblem& p, const PlanResult& r) {
  ASSERT_TRUE(r.optimization.has_value());
  const Trajectory& tr = r.optimization->trajectory;
  ASSERT_FALSE(tr.empty());
  const TrajectoryPeaks pk = tr.peaks();
  EXPECT_LE(pk.maxRate(), p.joints.max_rate * (1 + 1e-9)) << "retime factor " << r.retime_factor;
  EXPECT_LE(pk.maxAccel(), p.joints.max_accel * (1 + 1e-9)) << "retime factor " << r.retime_factor;
  EXPECT_GE(pk.position_min.minCoeff(), p.joints.limit_min - 1e-9 * std::abs(p.joints.limit_min));
  EXPECT_LE(pk.position_max.maxCoeff(), p.joints.limit_max + 1e-9 * std::abs(p.joints.limit_max));
  if (p.joints.max_torque) {
    EXPECT_LE(r.optimization->peak_torque, *p.joints.max_torque * (1 + 1e-9));
    const SymmetricDynamics dyn(makeSymmetricModel(p.chain));
    EXPECT_NEAR(peakTorque(dyn, tr, 20), r.optimization->peak_torque, 1e-12 * r.optimization->peak_torque);
  }
  // s <= 1 + max_accel h / (4 max_rate) (plan.hpp "Retiming"; h of the optimiser's solution) plus
  // Ipopt's bound relaxation.
  const double h = tr.duration() / r.retime_factor / (tr.numKnots() - 1);
  EXPECT_GE(r.retime_factor, 1.0);
  EXPECT_LE(r.retime_factor, 1.0 + p.joints.max_accel * h / (4.0 * p.joints.max_rate) + 1e-6);
  EXPECT_EQ(r.optimization->duration, tr.duration());
}

void expectPlanned(const DockingProblem& p, const PlanResult& r) {
  ASSERT_EQ(r.status, PlanStatus::Planned) << r.message;
  ASSERT_TRUE(r.sampling.has_value());
  ASSERT_TRUE(r.optimization.has_value());
  ASSERT_TRUE(r.validation.has_value());
  EXPECT_EQ(r.sampling->status, SamplingResult::Status::Solved);
  EXPECT_EQ(r.optimization->status, OptimizationStatus::Converged);
  EXPECT_FALSE(r.optimization->trajectory.empty());
  EXPECT_EQ(r.validation->status, DockingStatus::Captured) << r.validation->message;
  EXPECT_LT(r.validation->final_error, p.control.capture_tolerance);
  EXPECT_GE(r.validation->min_clearance, 0.0);
  // "planned" means flown inside the USER's capture window, with no tolerance (plan.hpp).
  EXPECT_GE(r.validation->normal_speed, p.target.capture_speed_min);
  EXPECT_LE(r.validation->normal_speed, p.target.capture_speed_max);
  // The optimiser's contact speed lies in the planned window, itself inside the user's.
  EXPECT_GE(r.planned_window.x(), p.target.capture_speed_min);
  EXPECT_LE(r.planned_window.y(), p.target.capture_speed_max);
  EXPECT_GE(r.optimization->contact.normal_speed, r.planned_window.x() - 1e-7);
  EXPECT_LE(r.optimization->contact.normal_speed, r.planned_window.y() + 1e-7);
  EXPECT_GT(r.total_time, 0.0);
  expectWithinLimits(p, r);
}

double jacobianDet(const SymmetricModel& model, const VecX& q) {
  SymmetricData d(model);
  computeJacobian(model, d, q);
  return squareJacobianDeterminant(d);
}

}  // namespace

TEST(Plan, MatunagaFourLinkEndToEnd) {
  const DockingProblem p = load("matunaga_four_link");
  const PlanResult r = plan(p, options(PlanningSpec::Objective::Time));
  expectPlanned(p, r);
  // N = 2 with a static target: the lower bound is certified over every IK branch, and T >= it.
  ASSERT_TRUE(r.lowerBound().has_value()) << r.lowerBoundScope();
  EXPECT_LE(*r.lowerBound(), r.optimization->duration + 1e-9);
  // The tracker flies the plan closely and arrives at T.
  EXPECT_NEAR(r.validation->time, r.optimization->duration, 1e-9);
  EXPECT_LT(r.validation->max_tracking_error, p.control.capture_tolerance);
}

// PlanOptions::stop (a front end's Ctrl-C): the running stage ends at its next check and plan()
// throws InterruptedError naming it. The flag is set when a stage reports (on_stage), so the stage
// named is the next one, whatever the machine; with the records of the validation flight.
TEST(Plan, AStopRequestEndsTheRunningStageWithInterruptedError) {
  const DockingProblem table1 = load("matunaga_four_link");  // N = 2: the bound's closed form, inline
  const DockingProblem homogeneous = load("homogeneous_12_link");  // N = 6: its proof
  struct Case {
    const DockingProblem* problem;
    bool concurrent;  // PlanOptions::concurrent_bound
    int after_stage;  // 0: set before plan(); else at the stage's first line
    const char* stage;
  };
  // With the bound first, each stage in turn. With the proof beside the first solve, the stage the
  // calling thread runs is named (the proof's thread stops at its next box too), and the bound's line
  // comes after the first solve, so a stop there is seen by the validation flight. A closed form
  // runs inline whatever the option.
  const Case cases[] = {{&table1, false, 0, "sampling"},
                        {&table1, false, 1, "the bound"},
                        {&table1, false, 2, "optimization"},
                        {&table1, true, 1, "the bound"},
                        {&homogeneous, false, 1, "the bound"},
                        {&homogeneous, true, 0, "sampling"},
                        {&homogeneous, true, 1, "optimization"},
                        {&homogeneous, true, 2, "the validation flight at t = 0.000 s"}};
  for (const Case c : cases) {
    const DockingProblem& p = *c.problem;
    std::atomic<bool> stop{c.after_stage == 0};
    PlanOptions o = options(PlanningSpec::Objective::Time);
    o.concurrent_bound = c.concurrent;
    o.stop = &stop;
    o.on_stage = [&](int stage, const std::string&) {
      if (stage == c.after_stage) stop.store(true);
    };
    try {
      plan(p, o);
      ADD_FAILURE() << "plan() returned after a stop request at stage " << c.after_stage;
    } catch (const InterruptedError& e) {
      EXPECT_EQ(e.code(), kExitInterrupted);
      EXPECT_EQ(std::string(e.what()).rfind(std::string("interrupted during ") + c.stage + ", after ", 0), 0u) << e.what();
    }
  }
  // A flag that is never set changes nothing.
  const DockingProblem& p = table1;
  std::atomic<bool> never{false};
  PlanOptions o = options(PlanningSpec::Objective::Time);
  const PlanResult a = plan(p, o);
  o.stop = &never;
  const PlanResult b = plan(p, o);
  ASSERT_EQ(b.status, PlanStatus::Planned);
  EXPECT_EQ(a.optimization->duration, b.optimization->duration);
  EXPECT_EQ(a.validation->t, b.validation->t);
  EXPECT_EQ(a.validation->end_a, b.validation->end_a);
}

// ValidationOptions::record_joints: the validation flight's trace with the true joints, their rates
// and the tracker's modes, and nothing else changed.
TEST(Plan, RecordJointsAddsTheJointsAndModesToTheValidationTrace) {
  const DockingProblem p = load("matunaga_four_link");
  PlanOptions o = options(PlanningSpec::Objective::Time);
  const PlanResult a = plan(p, o);
  o.validation.record_joints = true;
  const PlanResult b = plan(p, o);
  ASSERT_EQ(b.status, PlanStatus::Planned);
  EXPECT_EQ(a.optimization->duration, b.optimization->duration);
  EXPECT_EQ(a.validation->t, b.validation->t);
  EXPECT_EQ(a.validation->end_a, b.validation->end_a);
  EXPECT_TRUE(a.validation->theta.empty());
  const ValidationResult& v = *b.validation;
  ASSERT_EQ(v.theta.size(), v.t.size());
  ASSERT_EQ(v.thetadot.size(), v.t.size());
  ASSERT_EQ(v.mode.size(), v.t.size());
  EXPECT_EQ(v.mode.front(), static_cast<int>(FlightMode::Track));
  EXPECT_EQ(v.mode.back(), static_cast<int>(FlightMode::Captured));
  // The joints' end A is the recorded one (forward kinematics of the true chain).
  VecX psi(p.chain.numLinks());
  Points2 P;
  absoluteAngles(b.validation->base_attitude.back(), v.theta.back(), psi);
  jointPositions(p.chain, psi, P);
  EXPECT_NEAR((P.col(0) - v.end_a.back()).norm(), 0.0, 1e-12);
  // The rates are the angles' derivatives: inside a hold (the rate is smooth there) the angles'
  // difference quotient is the trapezoidal mean of the rates to O(h^2) (h = dT / 8: within 1.5e-3 of
  // the peak rate on Table 1; a wrong sign or joint would be off by the rate itself).
  double worst = 0.0, peak = 0.0;
  for (std::size_t i = 0; i + 1 < v.t.size(); ++i) {
    peak = std::max(peak, v.thetadot[i].cwiseAbs().maxCoeff());
    if (std::find(v.sample_t.begin(), v.sample_t.end(), v.t[i]) != v.sample_t.end()) continue;  // a rate step
    if (std::find(v.sample_t.begin(), v.sample_t.end(), v.t[i + 1]) != v.sample_t.end()) continue;
    const VecX quotient = (v.theta[i + 1] - v.theta[i]) / (v.t[i + 1] - v.t[i]);
    worst = std::max(worst, (quotient - 0.5 * (v.thetadot[i] + v.thetadot[i + 1])).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(peak, 0.1 * p.joints.max_rate);
  EXPECT_LT(worst, 1e-2 * peak) << worst;
}

// The optimiser bounds the rates at the knots and, by the rate rows, between them (plan.hpp "Rates
// between the knots"); plan() retimes the rest uniformly so that the exact
// peaks (between the knots too) are within the limits (expectPlanned checks them to 1e-9
// relative). On Table 1 s - 1 is Ipopt's bound relaxation, and T stays above the certified bound.
class PlanRetiming : public ::testing::TestWithParam<const char*> {};

TEST_P(PlanRetiming, ExactPeaksWithinTheLimitsAfterPlan) {
  const DockingProblem p = load(GetParam());
  const PlanResult r = plan(p, options(PlanningSpec::Objective::Time));
  expectPlanned(p, r);
  if (r.lowerBound()) {
    EXPECT_LE(*r.lowerBound(), r.optimization->duration);
  }
  // The retimed contact speed (stationary target: v_n / s) is the optimiser's report and lies in
  // the planned window (expectPlanned), and the validation flies the retimed plan to T.
  EXPECT_NEAR(r.validation->time, r.optimization->duration, 1e-9);
  if (std::string(GetParam()) == "matunaga_four_link") {
    EXPECT_GT(r.retime_factor, 1.0);
  }
}
INSTANTIATE_TEST_SUITE_P(Problems, PlanRetiming,
                         ::testing::Values("matunaga_four_link", "homogeneous_12_link", "obstacles_12_link"));

TEST(Plan, Obstacles12LinkTimeClearanceAlongTrueMotion) {
  const DockingProblem p = load("obstacles_12_link");
  const PlanResult r = plan(p, options(PlanningSpec::Objective::Time));
  expectPlanned(p, r);
  // The certified lower bound of the true chain's clearance along the validated motion.
  EXPECT_GE(r.validation->min_clearance, p.planning.clearance - 2e-3);
  EXPECT_GE(r.optimization->min_clearance, p.planning.clearance - 1e-6);
}

TEST(Plan, SameSeedSamePlan) {
  const DockingProblem p = load("matunaga_four_link");
  const PlanResult a = plan(p, options(PlanningSpec::Objective::Time, 7));
  const PlanResult b = plan(p, options(PlanningSpec::Objective::Time, 7));
  ASSERT_EQ(a.status, PlanStatus::Planned) << a.message;
  ASSERT_EQ(b.status, PlanStatus::Planned) << b.message;
  EXPECT_EQ(a.optimization->duration, b.optimization->duration);  // bitwise
  const Trajectory& ta = a.optimization->trajectory;
  const Trajectory& tb = b.optimization->trajectory;
  ASSERT_EQ(ta.numKnots(), tb.numKnots());
  EXPECT_TRUE((ta.times().array() == tb.times().array()).all());
  EXPECT_TRUE((ta.knotPositions().array() == tb.knotPositions().array()).all());
  EXPECT_TRUE((ta.knotVelocities().array() == tb.knotVelocities().array()).all());
  EXPECT_TRUE((ta.knotAccelerations().array() == tb.knotAccelerations().array()).all());
  EXPECT_EQ(a.validation->final_error, b.validation->final_error);
}

TEST(Plan, TargetOutsideWorkspaceIsInfeasibleWithoutOptimiser) {
  DockingProblem p = load("matunaga_four_link");
  p.target.position = Vec2(2.0, 0.0);  // total length 1.2 m: far outside
  ASSERT_FALSE(insideWorkspace(makeSymmetricModel(p.chain), p.target.position));
  const PlanResult r = plan(p, options(PlanningSpec::Objective::Time));
  EXPECT_EQ(r.status, PlanStatus::InfeasibleTarget);
  EXPECT_STREQ(toString(r.status), "infeasible_target");
  EXPECT_FALSE(r.optimization.has_value());
  EXPECT_FALSE(r.validation.has_value());
  EXPECT_FALSE(r.resolved_rate.has_value());
}

TEST(Plan, ImpactObjectiveLowersImpulseFiveLinkOdd) {
  const DockingProblem p = load("five_link_odd");
  const PlanResult time = plan(p, options(PlanningSpec::Objective::Time));
  const PlanResult impact = plan(p, options(PlanningSpec::Objective::Impact));
  expectPlanned(p, time);
  expectPlanned(p, impact);
  EXPECT_LE(impact.optimization->contact.impulse, time.optimization->contact.impulse + 1e-9);
  EXPECT_EQ(impact.objective, PlanningSpec::Objective::Impact);
  EXPECT_FALSE(impact.lowerBound().has_value());
}

// The rest arrival (plan.hpp): no docking axis, v_min = 0, a static target. The plan arrives with
// every joint at rest, so with zero impulse where the impact objective's own NLP keeps a small one,
// at a T within 0.1 % of that NLP's (which trades T against the impulse; docs/physics.md §10).
TEST(Plan, ImpactWithoutALowerSpeedArrivesAtRest) {
  const DockingProblem p = load("matunaga_four_link");
  ASSERT_FALSE(p.target.docking_axis.has_value());
  ASSERT_EQ(p.target.capture_speed_min, 0.0);
  const PlanResult rest = plan(p, options(PlanningSpec::Objective::Impact));
  PlanOptions fo = options(PlanningSpec::Objective::Impact);
  fo.rest_arrival = false;
  const PlanResult f = plan(p, fo);
  expectPlanned(p, rest);
  expectPlanned(p, f);
  EXPECT_TRUE(rest.rest_arrival);
  EXPECT_FALSE(f.rest_arrival);
  const Trajectory& tr = rest.optimization->trajectory;
  EXPECT_EQ(tr.knotVelocities().col(tr.numKnots() - 1).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(rest.optimization->contact.impulse, 0.0);
  EXPECT_EQ(rest.optimization->objective, 0.0);  // the impact objective's value, not the NLP's T
  EXPECT_EQ(rest.optimization->contact.normal_speed, 0.0);
  EXPECT_GT(f.optimization->contact.impulse, 0.0);
  EXPECT_LE(rest.optimization->duration, f.optimization->duration * 1.001);
  std::printf("[ rest     ] matunaga_four_link impact: rest arrival T = %.6f s, impulse %.3g N s (%d iterations); "
              "impact NLP T = %.6f s, impulse %.3g N s (%d iterations)\n",
              rest.optimization->duration, rest.optimization->contact.impulse, rest.optimization->iterations,
              f.optimization->duration, f.optimization->contact.impulse, f.optimization->iterations);
  EXPECT_LT(rest.validation->impulse, 1e-9);
  // A lower capture speed keeps the impact objective (it must arrive at v_min, not at rest).
  DockingProblem q = p;
  q.target.capture_speed_min = 0.005;
  const PlanResult floor = plan(q, options(PlanningSpec::Objective::Impact));
  expectPlanned(q, floor);
  EXPECT_FALSE(floor.rest_arrival);
}

TEST(Plan, ValidationWithTorqueDriveCaptures) {
  // The optional torque drive: joint rate servos (default gains) track the same commands.
  const DockingProblem p = load("matunaga_four_link");
  PlanOptions o = options(PlanningSpec::Objective::Time);
  o.validation.simulator.drive = Drive::Torque;
  const PlanResult r = plan(p, o);
  expectPlanned(p, r);
}

// An obstacle on the straight line: resolved-rate control (Eq. 43) flies end A through it, the plan
// goes around it and is collision-free along the true motion.
TEST(Plan, BlockedFourLinkGoesAroundWhereResolvedRateCollides) {
  const DockingProblem p = load("blocked_four_link");
  ASSERT_EQ(p.obstacles.size(), 1u);
  const PlanResult r = plan(p, options(PlanningSpec::Objective::Time));
  expectPlanned(p, r);
  ASSERT_TRUE(r.resolved_rate.has_value());
  const ResolvedRateComparison& c = *r.resolved_rate;
  EXPECT_LT(c.min_clearance, -0.02);  // a capsule of radius 0.02 m crosses a circle of radius 0.025 m
  ASSERT_TRUE(c.first_unsafe_time.has_value());
  EXPECT_GT(*c.first_unsafe_time, 0.0);
  EXPECT_EQ(c.t.size(), c.end_a.size());
  // The same start: the comparison's first end A point is the plan's.
  EXPECT_LT((c.end_a.front() - r.validation->end_a.front()).norm(), 1e-12);
  // The obstacle-free bound still bounds the detour.
  ASSERT_TRUE(r.lowerBound().has_value());
  EXPECT_GT(r.optimization->duration, *r.lowerBound() * 1.05);
}

// Torque limits end to end: half the peak torque of the unconstrained plan, planned with the default
// headroom and validated on the torque drive whose servos saturate at the full limit.
TEST(Plan, TorqueLimitedPlanValidatesOnTheTorqueDrive) {
  DockingProblem p = load("matunaga_four_link");
  const PlanResult free = plan(p, options(PlanningSpec::Objective::Time));
  ASSERT_EQ(free.status, PlanStatus::Planned) << free.message;
  const double limit = 0.5 * free.optimization->peak_torque;
  p.joints.max_torque = limit;
  PlanOptions o = options(PlanningSpec::Objective::Time);
  o.validation.simulator = simulatorOptions(p, Drive::Torque);  // servos saturate at joints.max_torque
  const PlanResult r = plan(p, o);
  expectPlanned(p, r);
  EXPECT_LE(r.optimization->peak_torque, 1.02 * (1.0 - o.collocation.torque_headroom) * limit);
  EXPECT_GT(r.optimization->duration, 1.01 * free.optimization->duration);
}

// The torque rows' activation (CollocationOptions::torque_activation_fraction): with the rows left
// out whatever the warm start (a huge fraction), the time-optimal solution of the half-torque
// problem exceeds the limit; the fine-resolution check catches it and plan() re-solves once with
// the rows, reaching the same plan as with the rows from the start.
TEST(Plan, TorqueAboveTheLimitWithoutTheRowsIsReSolvedWithThem) {
  DockingProblem p = load("matunaga_four_link");
  const PlanResult free = plan(p, options(PlanningSpec::Objective::Time));
  ASSERT_EQ(free.status, PlanStatus::Planned) << free.message;
  p.joints.max_torque = 0.5 * free.optimization->peak_torque;
  PlanOptions o = options(PlanningSpec::Objective::Time);
  o.collocation.torque_activation_fraction = 1e9;
  const PlanResult r = plan(p, o);
  expectPlanned(p, r);
  EXPECT_TRUE(r.resolved_torque_rows);
  EXPECT_FALSE(r.resolved_all_pairs);
  EXPECT_LE(r.optimization->peak_torque, 1.02 * (1.0 - o.collocation.torque_headroom) * *p.joints.max_torque);
  o.collocation.torque_activation_fraction = 0.0;  // the rows from the start
  const PlanResult with_rows = plan(p, o);
  expectPlanned(p, with_rows);
  EXPECT_FALSE(with_rows.resolved_torque_rows);
  EXPECT_NEAR(r.optimization->duration, with_rows.optimization->duration, 1e-6 * with_rows.optimization->duration);
}

// five_link_odd's 2 N m limit is 60 times its planned peak: the default activation leaves the rows
// out (no re-solve), and the plan is still within the limit, checked at fine resolution.
TEST(Plan, FarTorqueLimitNeedsNoRows) {
  const DockingProblem p = load("five_link_odd");
  ASSERT_TRUE(p.joints.max_torque.has_value());
  const PlanOptions o = options(PlanningSpec::Objective::Time);
  const PlanResult r = plan(p, o);
  expectPlanned(p, r);
  EXPECT_FALSE(r.resolved_torque_rows);
  EXPECT_LT(r.optimization->peak_torque, 0.1 * *p.joints.max_torque);
  const CollocationProblem nlp(p, o.collocation, r.optimization->trajectory);
  EXPECT_TRUE(nlp.torqueRowsDeferred());
  EXPECT_EQ(nlp.torqueRowBegin(), -1);
  CollocationOptions always = o.collocation;
  always.torque_activation_fraction = 0.0;
  const CollocationProblem with_rows(p, always, r.optimization->trajectory);
  EXPECT_FALSE(with_rows.torqueRowsDeferred());
  EXPECT_GT(with_rows.numTorqueRows(), 0);
  EXPECT_EQ(with_rows.numConstraints(), nlp.numConstraints() + with_rows.numTorqueRows());
}

// The pair selection of the clearance rows (pair_activation_distance) is a heuristic: with no pair
// selected the optimiser cuts through the obstacle of blocked_four_link, the fine-resolution check
// catches it, and plan() re-solves once with every pair.
TEST(Plan, CollisionByAnUnselectedPairIsReSolvedWithEveryPair) {
  const DockingProblem p = load("blocked_four_link");
  PlanOptions o = options(PlanningSpec::Objective::Time);
  o.collocation.pair_activation_distance = 1e-9;  // the warm start keeps more than this: no rows
  std::vector<std::string> lines;
  o.on_stage = [&lines](int, const std::string& line) { lines.push_back(line); };
  const PlanResult r = plan(p, o);
  expectPlanned(p, r);
  EXPECT_FALSE(r.optimization->collision_between_samples);
  EXPECT_GE(r.optimization->min_clearance, p.planning.clearance - 1e-3);
  EXPECT_TRUE(r.resolved_all_pairs);
  const bool reported = std::any_of(lines.begin(), lines.end(), [](const std::string& l) {
    return l.find("re-solving with every pair") != std::string::npos;
  });
  EXPECT_TRUE(reported);
}

// A four-link structure (not Table 1) whose target's only inverse-kinematics branch
// inside the joint limits lies across the fold of J_v (docs/physics.md §6, §9). The plan crosses the singular
// set, validates on the true dynamics, and its T is within 2 % of the certified bound; resolved-rate
// control (Eq. 43) reaches the target only by driving a joint beyond its limit.
TEST(Plan, FoldCrossingTargetIsPlannedWhereResolvedRateLeavesTheJointLimits) {
  const DockingProblem p = load("fold_four_link");
  const SymmetricModel model = makeSymmetricModel(p.chain);
  VecX q0(model.N);
  symmetricJoints(model.n_links, p.initial.joints, q0);
  const double s0 = jacobianDet(model, q0);
  IkOptions ik;
  ik.lower = VecX::Constant(model.N, p.joints.limit_min);
  ik.upper = VecX::Constant(model.N, p.joints.limit_max);
  const std::vector<VecX> branches = inverseKinematicsBranches(model, p.target.position, ik);
  ASSERT_FALSE(branches.empty());
  for (const VecX& g : branches) EXPECT_LT(jacobianDet(model, g) * s0, 0.0) << "a branch on the start's side";

  for (const auto objective : {PlanningSpec::Objective::Time, PlanningSpec::Objective::Impact}) {
    const PlanResult r = plan(p, options(objective));
    expectPlanned(p, r);
    // The planned trajectory crosses det J_v = 0, and the flight passes the fold (sigma_min ~ 0 at
    // some sample) without the singular guard stopping it.
    const Trajectory& traj = r.optimization->trajectory;
    bool crossed = false;
    for (int k = 1; k <= 400; ++k) {
      const double t0 = traj.duration() * (k - 1) / 400.0, t1 = traj.duration() * k / 400.0;
      crossed = crossed || jacobianDet(model, traj.position(t0)) * jacobianDet(model, traj.position(t1)) <= 0.0;
    }
    EXPECT_TRUE(crossed);
    EXPECT_LT(r.validation->min_sigma, 0.05 * model.total_length);
    EXPECT_GT(r.validation->damped_samples, 0);
    if (objective == PlanningSpec::Objective::Time) {
      ASSERT_TRUE(r.lowerBound().has_value()) << r.lowerBoundScope();
      EXPECT_LE(*r.lowerBound(), r.optimization->duration + 1e-9);
      EXPECT_LE(r.optimization->duration, 1.02 * *r.lowerBound());
    }
  }

  // symdock simulate's controller on the same task: it docks only through joint angles beyond the
  // limits (joint 2 bends past 170 deg; never singular on the way).
  const DockingResult d = simulateDocking(p.chain, ControllerOptions{}, dockingTask(p),
                                          simulatorOptions(p, Drive::Kinematic));
  EXPECT_NE(d.status, DockingStatus::Singular);
  EXPECT_GT(jointLimitExcursion(p, d.trace.theta), 10.0 * kDegToRad);  // measured: 47.9 deg
}

// Soft-docking windows. "planned" means flown inside the user's window on the true
// asymmetric dynamics with the problem's sampling time (expectPlanned), for both objectives; the
// time objective stays within 2 % of the bound for the user's window.
class SoftDocking : public ::testing::TestWithParam<std::tuple<const char*, double, double>> {};

TEST_P(SoftDocking, FlownInsideTheWindow) {
  const auto [name, v_min, v_max] = GetParam();
  DockingProblem p = load(name);
  p.target.capture_speed_min = v_min;
  p.target.capture_speed_max = v_max;
  for (const auto objective : {PlanningSpec::Objective::Time, PlanningSpec::Objective::Impact}) {
    const PlanResult r = plan(p, options(objective));
    expectPlanned(p, r);
    EXPECT_LE(r.window_replans, 2);  // PlanOptions::max_window_replans (plan.hpp "Capture window")
    if (objective == PlanningSpec::Objective::Time) {
      ASSERT_TRUE(r.lowerBound().has_value()) << r.lowerBoundScope();
      EXPECT_LE(*r.lowerBound(), r.optimization->duration + 1e-9);
      EXPECT_LE(r.optimization->duration, 1.02 * *r.lowerBound());
    }
  }
}

std::string windowName(const ::testing::TestParamInfo<SoftDocking::ParamType>& info) {
  const auto [name, v_min, v_max] = info.param;
  return std::string(name) + "_" + std::to_string(static_cast<int>(v_min * 1e4)) + "_" +
         std::to_string(static_cast<int>(v_max * 1e4)) + "_tenths_mm_s";
}
INSTANTIATE_TEST_SUITE_P(Windows, SoftDocking,
                         ::testing::Combine(::testing::Values("matunaga_four_link", "fold_four_link"),
                                            ::testing::Values(0.0), ::testing::Values(1e-3, 2e-3)),
                         windowName);
INSTANTIATE_TEST_SUITE_P(NarrowWindow, SoftDocking,
                         ::testing::Combine(::testing::Values("matunaga_four_link", "fold_four_link"),
                                            ::testing::Values(0.5e-3), ::testing::Values(1e-3)),
                         windowName);
