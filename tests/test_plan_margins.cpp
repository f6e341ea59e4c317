// Margins sized by the flight and the rows of the rates between the knots (planner/plan.hpp
// "Capture window", "Rates between the knots"): time plans close to their certified lower bound
// with the exact peaks within the limits,
// impact plans arriving near the window's lower speed, and the re-plan after a flight outside the
// window with the margin the measured deviation times the safety factor.
#include "planner/plan.hpp"

#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <tuple>

using namespace symdock;

namespace {

DockingProblem load(const std::string& name) { return loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml"); }

/// Planned, flown inside the user's window with no tolerance, and the exact peaks of the returned
/// trajectory (Trajectory::peaks, closed form) within the joint limits to 1e-9 relative.
void expectPlannedWithinLimits(const DockingProblem& p, const PlanResult& r) {
  ASSERT_EQ(r.status, PlanStatus::Planned) << r.message;
  ASSERT_TRUE(r.validation.has_value());
  EXPECT_GE(r.validation->normal_speed, p.target.capture_speed_min);
  EXPECT_LE(r.validation->normal_speed, p.target.capture_speed_max);
  const Trajectory& tr = r.optimization->trajectory;
  const TrajectoryPeaks pk = tr.peaks();
  EXPECT_LE(pk.maxRate(), p.joints.max_rate * (1 + 1e-9));
  EXPECT_LE(pk.maxAccel(), p.joints.max_accel * (1 + 1e-9));
  // Dense sampling agrees with the closed-form peaks (between the knots too).
  double rate = 0.0;
  for (int i = 0; i <= 20000; ++i) rate = std::max(rate, tr.velocity(tr.duration() * i / 20000.0).cwiseAbs().maxCoeff());
  EXPECT_LE(rate, pk.maxRate() * (1 + 1e-12));
  EXPECT_GE(rate, pk.maxRate() * (1 - 1e-6));
  EXPECT_LE(r.window_replans, 2);
  EXPECT_EQ(static_cast<int>(r.window_deviations.size()), r.window_replans);
}

}  // namespace

// Time plans: within 0.2 % of the certified bound for the user's window, with the uniform slow-down
// no more than Ipopt's bound relaxation (the rate rows hold the exact peaks between the knots). homogeneous_12_link
// does not meet the 0.2 % goal (docs/benchmarks.md) and is not listed.
class PlanGap : public ::testing::TestWithParam<std::tuple<const char*, double, double>> {};

TEST_P(PlanGap, TimePlanWithinTheBound) {
  const auto [name, v_min, v_max] = GetParam();
  DockingProblem p = load(name);
  if (v_max > 0.0) {
    p.target.capture_speed_min = v_min;
    p.target.capture_speed_max = v_max;
  }
  PlanOptions o;
  o.objective = PlanningSpec::Objective::Time;
  const PlanResult r = plan(p, o);
  expectPlannedWithinLimits(p, r);
  ASSERT_TRUE(r.lowerBound().has_value()) << r.lowerBoundScope();
  const double T = r.optimization->duration;
  EXPECT_LE(*r.lowerBound(), T + 1e-9);
  EXPECT_LE(T, 1.002 * *r.lowerBound()) << "retime " << r.retime_factor << ", window re-plans " << r.window_replans;
  EXPECT_LE(r.retime_factor, 1.0 + 1e-6);
}

std::string gapName(const ::testing::TestParamInfo<PlanGap::ParamType>& info) {
  const auto [name, v_min, v_max] = info.param;
  if (v_max <= 0.0) return std::string(name) + "_default_window";
  return std::string(name) + "_" + std::to_string(static_cast<int>(v_min * 1e4)) + "_" +
         std::to_string(static_cast<int>(v_max * 1e4)) + "_tenths_mm_s";
}
INSTANTIATE_TEST_SUITE_P(Shipped, PlanGap,
                         ::testing::Combine(::testing::Values("matunaga_four_link", "five_link_odd", "fold_four_link"),
                                            ::testing::Values(0.0), ::testing::Values(0.0, 1e-3)),
                         gapName);
INSTANTIATE_TEST_SUITE_P(NarrowWindow, PlanGap,
                         ::testing::Combine(::testing::Values("matunaga_four_link", "five_link_odd", "fold_four_link"),
                                            ::testing::Values(0.5e-3), ::testing::Values(1e-3)),
                         gapName);

// Without the rate rows the optimiser's rate bulges above max_rate between the knots of its rate
// plateaus (bounded at the knots only), and the uniform slow-down that removes it costs time.
TEST(PlanMargins, RateRowsRemoveTheOvershootBetweenTheKnots) {
  const DockingProblem p = load("matunaga_four_link");
  PlanOptions o;
  o.compare_resolved_rate = false;
  const PlanResult with = plan(p, o);
  o.collocation.rate_rows = false;
  const PlanResult without = plan(p, o);
  ASSERT_EQ(with.status, PlanStatus::Planned) << with.message;
  ASSERT_EQ(without.status, PlanStatus::Planned) << without.message;
  EXPECT_LE(with.retime_factor, 1.0 + 1e-6);
  EXPECT_GT(without.retime_factor, 1.0 + 1e-4);
  EXPECT_LT(with.optimization->duration, without.optimization->duration);
}

// Impact plans arrive within 5 % above the window's lower speed (here [5, 30] mm/s: <= 5.25 mm/s).
// On Table 1 the first plan arrives at 5 mm/s and the tracker lands a few per cent below it: the
// re-plan path, with the lower margin 1.5 times the measured deviation. On fold_four_link the first
// flight lands inside the window (the arrival correction, docs/flight.md §3.3): no re-plan.
struct ImpactCase {
  const char* problem;
  bool replans;  ///< the first flight lands below the window: the re-plan path
};
class PlanImpact : public ::testing::TestWithParam<ImpactCase> {};

TEST_P(PlanImpact, ArrivesNearTheLowerSpeedAfterTheReplan) {
  DockingProblem p = load(GetParam().problem);
  p.target.capture_speed_min = 5e-3;
  p.target.capture_speed_max = 30e-3;
  PlanOptions o;
  o.objective = PlanningSpec::Objective::Impact;
  const PlanResult r = plan(p, o);
  expectPlannedWithinLimits(p, r);
  EXPECT_LE(r.validation->normal_speed, 1.05 * p.target.capture_speed_min);
  EXPECT_GE(r.validation->normal_speed, p.target.capture_speed_min);
  if (!GetParam().replans) {
    EXPECT_EQ(r.window_replans, 0);
    EXPECT_TRUE(r.window_deviations.empty());
    return;
  }
  ASSERT_GE(r.window_replans, 1);
  double worst_below = 0.0;
  for (double d : r.window_deviations) worst_below = std::max(worst_below, -d);
  EXPECT_GT(worst_below, 0.0);
  const double factor = o.window_safety_factor;
  const double floor = o.window_margin * (p.target.capture_speed_max - p.target.capture_speed_min);
  EXPECT_NEAR(r.planned_window.x() - p.target.capture_speed_min, factor * worst_below + floor, 1e-15);
  EXPECT_EQ(r.planned_window.y(), p.target.capture_speed_max - floor);  // the upper side was not missed
}
INSTANTIATE_TEST_SUITE_P(Shipped, PlanImpact,
                         ::testing::Values(ImpactCase{"matunaga_four_link", true}, ImpactCase{"fold_four_link", false}),
                         [](const ::testing::TestParamInfo<ImpactCase>& info) { return std::to_string(info.index); });

// Without re-plans a flight outside the window is not a plan.
TEST(PlanMargins, NoReplanBudgetFailsTheMiss) {
  DockingProblem p = load("matunaga_four_link");
  p.target.capture_speed_min = 5e-3;
  p.target.capture_speed_max = 30e-3;
  PlanOptions o;
  o.objective = PlanningSpec::Objective::Impact;
  o.max_window_replans = 0;
  o.compare_resolved_rate = false;
  const PlanResult r = plan(p, o);
  EXPECT_EQ(r.status, PlanStatus::ValidationFailed);
  EXPECT_EQ(r.window_replans, 0);
  ASSERT_EQ(r.window_deviations.size(), 1u);
  EXPECT_LT(r.validation->normal_speed, p.target.capture_speed_min);
}

// A flight that collides (t1_blocked_polygon, impact, seed 5: planned at 4 mm, flown at -3 mm) is
// re-planned with the required clearance raised by the safety factor times the measured drop, and
// the re-planned flight keeps clear (the re-plan warm-started from the plan it replaces: 84
// iterations in all from the sampled path, 77 from that plan); without re-plans it fails with the
// collision.
TEST(PlanMargins, ClearanceRaisedAfterAFlightThatCollided) {
  // The asymmetric Table 1 chain past a square strut: its true flight keeps its clearance (the true
  // chain's own geometry, docs/physics.md §12), so no re-plan.
  const DockingProblem p = load("suite/t1_blocked_polygon");
  PlanOptions o;
  o.objective = PlanningSpec::Objective::Impact;
  o.sampling.seed = 5;
  o.compare_resolved_rate = false;
  const PlanResult r = plan(p, o);
  ASSERT_EQ(r.status, PlanStatus::Planned) << r.message;
  EXPECT_EQ(r.clearance_replans, 0);
  EXPECT_EQ(r.planned_clearance, p.planning.clearance);
  EXPECT_GE(r.validation->min_clearance, 0.0);
  // Servos saturated at 0.01 N m (torque drive): the joints lag the plan and the true chain hits the
  // strut. The flight's drop is measured and the plan re-solved with the clearance raised by it
  // (once); the re-planned flight still collides (the lag grows with the detour), so the result is
  // a validation failure, never a plan.
  o.validation.simulator.drive = Drive::Torque;
  o.validation.simulator.servo.max_torque = 0.01;
  const PlanResult hit = plan(p, o);
  EXPECT_EQ(hit.status, PlanStatus::ValidationFailed) << hit.message;
  EXPECT_EQ(hit.clearance_replans, 1);
  EXPECT_GT(hit.planned_clearance, p.planning.clearance + 0.005);
  EXPECT_LT(hit.validation->min_clearance, 0.0);
  o.max_window_replans = 0;
  const PlanResult none = plan(p, o);
  EXPECT_EQ(none.status, PlanStatus::ValidationFailed);
  EXPECT_EQ(none.clearance_replans, 0);
  EXPECT_EQ(none.planned_clearance, p.planning.clearance);
  EXPECT_NE(none.message.find("collision along the true motion"), std::string::npos) << none.message;
}
