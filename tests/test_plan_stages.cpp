// planner/plan_stages.hpp: the stages of plan() on their own, with known answers: the options'
// refusals, the planned window's margins, the re-plan policy after a flight (the margin and
// clearance it asks for, and when it gives up), the retiming of a plan flown faster than its
// limits, and a comparison that the budget leaves out.
#include "planner/plan_stages.hpp"

#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace symdock;

namespace {

DockingProblem load(const std::string& name) { return loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml"); }

/// The message of the std::invalid_argument `f` throws ("" when it does not).
template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TargetSpec window(double lo, double hi) {
  TargetSpec t;
  t.capture_speed_min = lo;
  t.capture_speed_max = hi;
  return t;
}

ValidationResult captured(double v_n, double clearance) {
  ValidationResult v;
  v.status = DockingStatus::Captured;
  v.normal_speed = v_n;
  v.min_clearance = clearance;
  return v;
}

OptimizationResult planned(double v_n, double clearance) {
  OptimizationResult o;
  o.contact.normal_speed = v_n;
  o.min_clearance = clearance;
  return o;
}

}  // namespace

TEST(PlanStages, EveryOptionOutOfItsRangeIsRefusedByName) {
  EXPECT_EQ(refusal([] { checkPlanOptions(PlanOptions{}); }), "");
  const auto named = [](auto edit, const std::string& field) {
    PlanOptions o;
    edit(o);
    const std::string m = refusal([&] { checkPlanOptions(o); });
    EXPECT_NE(m.find("PlanOptions." + field), std::string::npos) << field << ": " << m;
  };
  named([](PlanOptions& o) { o.window_margin = 0.5; }, "window_margin");
  named([](PlanOptions& o) { o.window_margin = -1e-9; }, "window_margin");
  named([](PlanOptions& o) { o.max_window_replans = -1; }, "max_window_replans");
  named([](PlanOptions& o) { o.max_seconds = 0.0; }, "max_seconds");
  named([](PlanOptions& o) { o.window_safety_factor = 0.99; }, "window_safety_factor");
  named([](PlanOptions& o) { o.window_safety_factor = std::numeric_limits<double>::infinity(); }, "window_safety_factor");
  named([](PlanOptions& o) { o.witness_start_gap = -0.1; }, "witness_start_gap");
  named([](PlanOptions& o) { o.speed_margin_lo = std::nan(""); }, "speed_margin_lo");
  named([](PlanOptions& o) { o.speed_margin_hi = -1.0; }, "speed_margin_hi");
  named([](PlanOptions& o) { o.clearance_margin = std::numeric_limits<double>::infinity(); }, "clearance_margin");
}

TEST(PlanStages, ThePlannedWindowsMarginsAreTheWindowMarginPlusTheSpeedMargins) {
  PlanOptions o;
  o.window_margin = 0.01;
  o.speed_margin_lo = 0.001;
  o.speed_margin_hi = 0.002;
  // Without a signed speed (no docking axis, v_min = 0) the window has no lower side to keep.
  WindowMargins m = plannedWindowMargins(window(0.0, 0.03), o);
  EXPECT_DOUBLE_EQ(m.lo, 0.001);
  EXPECT_DOUBLE_EQ(m.hi, 0.01 * 0.03 + 0.002);
  m = plannedWindowMargins(window(0.01, 0.03), o);
  EXPECT_DOUBLE_EQ(m.lo, 0.01 * 0.02 + 0.001);
  EXPECT_DOUBLE_EQ(m.hi, 0.01 * 0.02 + 0.002);
  o.speed_margin_hi = 0.019;  // 0.0012 + 0.0192 >= 0.02: the window closes
  EXPECT_NE(refusal([&] { plannedWindowMargins(window(0.01, 0.03), o); }).find("close the capture window"), std::string::npos);
}

TEST(PlanStages, AFlightAboveTheWindowRaisesTheUpperMarginByTheSafetyFactorTimesItsDeviation) {
  PlanOptions o;  // window_margin 1e-4, safety factor, 2 re-plans
  const TargetSpec tg = window(0.0, 0.03);
  PlanResult r;
  WindowMargins m{0.0, 3e-6};
  double clearance = 0.01;
  const double delta = 0.0015;
  FlightDecision d = replanAfterFlight(captured(0.0295 + delta, 0.02), planned(0.0295, 0.02), tg, o, r, m, clearance);
  EXPECT_EQ(d.verdict, FlightVerdict::ReplanWindow);
  EXPECT_NEAR(m.hi, o.window_safety_factor * delta + o.window_margin * 0.03, 1e-15);
  EXPECT_EQ(m.lo, 0.0);
  EXPECT_EQ(clearance, 0.01);
  ASSERT_EQ(r.window_deviations.size(), 1u);
  EXPECT_NEAR(r.window_deviations[0], delta, 1e-15);
  EXPECT_NE(d.message.find("outside the capture window"), std::string::npos) << d.message;
  // A smaller deviation never lowers a margin.
  const double hi = m.hi;
  d = replanAfterFlight(captured(0.0301, 0.02), planned(0.0300, 0.02), tg, o, r, m, clearance);
  EXPECT_EQ(m.hi, hi);
  // Inside the window: the plan.
  EXPECT_EQ(replanAfterFlight(captured(0.029, 0.02), planned(0.0295, 0.02), tg, o, r, m, clearance).verdict,
            FlightVerdict::Accept);
  // No window re-plan left, or margins that would close the window: it fails.
  r.window_replans = o.max_window_replans;
  EXPECT_EQ(replanAfterFlight(captured(0.031, 0.02), planned(0.0295, 0.02), tg, o, r, m, clearance).verdict, FlightVerdict::Fail);
  r.window_replans = 0;
  EXPECT_EQ(replanAfterFlight(captured(0.0605, 0.02), planned(0.0295, 0.02), tg, o, r, m, clearance).verdict,
            FlightVerdict::Fail);  // margins.hi >= 0.031 > the window
}

TEST(PlanStages, ACollisionRaisesTheClearanceByTheSafetyFactorTimesTheDrop) {
  PlanOptions o;
  const TargetSpec tg = window(0.0, 0.03);
  PlanResult r;
  WindowMargins m;
  double clearance = 0.01;
  const FlightDecision d = replanAfterFlight(captured(0.02, -0.002), planned(0.02, 0.0105), tg, o, r, m, clearance);
  EXPECT_EQ(d.verdict, FlightVerdict::ReplanClearance);
  EXPECT_NEAR(clearance, 0.01 + o.window_safety_factor * 0.0125, 1e-15);
  EXPECT_EQ(r.clearance_replans, 1);
  EXPECT_TRUE(r.window_deviations.empty());
  // A flight that did not come closer than planned cannot be helped by a clearance: it fails; so
  // does one after the last clearance re-plan.
  EXPECT_EQ(replanAfterFlight(captured(0.02, -0.002), planned(0.02, -0.003), tg, o, r, m, clearance).verdict,
            FlightVerdict::Fail);
  r.clearance_replans = o.max_window_replans;
  EXPECT_EQ(replanAfterFlight(captured(0.02, -0.002), planned(0.02, 0.01), tg, o, r, m, clearance).verdict, FlightVerdict::Fail);
  // Not captured: it fails, naming the flight's status.
  ValidationResult v = captured(0.0, 0.1);
  v.status = DockingStatus::Timeout;
  v.message = "no capture";
  const FlightDecision t = replanAfterFlight(v, planned(0.02, 0.1), tg, o, r, m, clearance);
  EXPECT_EQ(t.verdict, FlightVerdict::Fail);
  EXPECT_EQ(t.message, "validation timeout: no capture");
}

TEST(PlanStages, APlanAboveTighterLimitsIsRetimedByTheirRatioAndReEvaluated) {
  // The Table 1 plan against limits 1.25 times below its own exact peak rate (1.25^2 below its
  // peak acceleration): the retiming slows it by 1.25 (and the 1e-12 guard), T grows by that factor
  // and the re-evaluated contact speed (a static target) falls by it.
  const DockingProblem p = load("matunaga_four_link");
  PlanOptions po;
  po.compare_resolved_rate = false;
  const PlanResult r = plan(p, po);
  ASSERT_EQ(r.status, PlanStatus::Planned);
  const Trajectory& tr = r.optimization->trajectory;
  const TrajectoryPeaks peaks = tr.peaks();
  JointSpec tight = p.joints;
  tight.max_rate = peaks.maxRate() / 1.25;
  tight.max_accel = peaks.maxAccel() / (1.25 * 1.25);
  tight.max_torque.reset();
  CollocationProblem nlp(p, po.collocation, tr);
  OptimizationResult opt = *r.optimization;
  const double s = retimeWithinLimits(opt, nlp, tight);
  EXPECT_NEAR(s, 1.25, 1e-9);
  EXPECT_NEAR(opt.duration, 1.25 * tr.duration(), 1e-9 * tr.duration());
  EXPECT_NEAR(opt.trajectory.duration(), opt.duration, 1e-12);
  EXPECT_NEAR(opt.contact.normal_speed, r.optimization->contact.normal_speed / 1.25, 1e-9);
  EXPECT_LE(opt.trajectory.peaks().maxRate(), tight.max_rate);
  EXPECT_LE(opt.trajectory.peaks().maxAccel(), tight.max_accel * (1.0 + 1e-9));
  // Within the plan's own limits: nothing changes.
  OptimizationResult same = *r.optimization;
  EXPECT_EQ(retimeWithinLimits(same, nlp, p.joints), 1.0);
  EXPECT_EQ(same.duration, r.optimization->duration);
  EXPECT_EQ(same.contact.normal_speed, r.optimization->contact.normal_speed);
}

TEST(PlanStages, AComparisonTheBudgetEndsFirstIsLeftOutNotAnError) {
  const DockingProblem p = load("matunaga_four_link");
  const Deadline spent(1e-9);
  while (!spent.expired()) {
  }
  PlanResult r;
  std::vector<std::string> lines;
  flyComparison(p, SimulatorOptions{}, spent, r, [&](int stage, const std::string& line) {
    EXPECT_EQ(stage, 3);
    lines.push_back(line);
  });
  EXPECT_FALSE(r.resolved_rate);
  EXPECT_FALSE(r.resolved_rate_limited);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].rfind("comparison: not flown (", 0), 0u) << lines[0];
  // With time: both laws flown.
  flyComparison(p, SimulatorOptions{}, Deadline(), r, [](int, const std::string&) {});
  ASSERT_TRUE(r.resolved_rate && r.resolved_rate_limited);
  EXPECT_EQ(r.resolved_rate->status, DockingStatus::Captured);
  EXPECT_TRUE(r.resolved_rate_limited->limited);
}
