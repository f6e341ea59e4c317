// Software in the loop: the C tracker (double and float builds, planner/flight_tracker.hpp) flies
// planned problems on the true free-floating dynamics in validatePlan's loop (validatePlanWith,
// planner/validation.hpp), side by side with the plan's own validation (docs/flight.md §3.4).
#include "float_tracker.hpp"
#include "dynamics/problem_setup.hpp"
#include "handoff/flight_plan_source.hpp"
#include "handoff/tracker_log.hpp"
#include "planner/flight_tracker.hpp"
#include "planner/plan.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <utility>
#include <sstream>
#include <string>

using namespace symdock;
using symdock::flight_testing::makeFloatFlightTracker;

namespace {

struct Planned {
  DockingProblem problem;
  PlanResult result;
};

/// Each problem planned once per test program and objective (plan() is deterministic,
/// planner/plan.hpp); the default is PlanOptions' time objective.
const Planned& planned(const std::string& name, PlanningSpec::Objective objective = PlanningSpec::Objective::Time) {
  static std::map<std::pair<std::string, int>, Planned> cache;
  const auto key = std::make_pair(name, static_cast<int>(objective));
  auto it = cache.find(key);
  if (it == cache.end()) {
    Planned p;
    p.problem = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml");
    PlanOptions o;
    o.objective = objective;
    p.result = plan(p.problem, o);
    it = cache.emplace(key, std::move(p)).first;
  }
  return it->second;
}

std::unique_ptr<FlightTracker> tracker(const FlightPlanData& data, FlightReal real) {
  return real == FlightReal::Double ? makeFlightTracker(data) : makeFloatFlightTracker(data);
}

/// `tracker` (initialised on `data`, the plan of `traj`) flown on the true chain in validatePlan's
/// loop. A sdf_rate call that refuses a time inside the hold it commands is a std::logic_error there.
ValidationResult fly(const DockingProblem& problem, const Trajectory& traj, const FlightPlanData& data,
                     FlightTracker& tracker, const ValidationOptions& options = {}, const ValidationHooks& hooks = {}) {
  return validatePlanWith(problem, data, traj, tracker, options, {}, hooks);
}

/// The last sdf_step's status and mode (the log's last row).
int lastStatus(const ValidationResult& f) { return f.tracker_log.empty() ? -1 : f.tracker_log.back().out.status; }
int lastMode(const ValidationResult& f) { return f.tracker_log.empty() ? -1 : f.tracker_log.back().out.mode; }

/// Samples whose sdf_step returned SDF_WARN_VISION_DROPOUT.
int dropoutSamples(const ValidationResult& f) {
  return static_cast<int>(std::count_if(f.tracker_log.begin(), f.tracker_log.end(), [](const TrackerLogRow& row) {
    return std::string(flightStatusName(row.out.status)) == "SDF_WARN_VISION_DROPOUT";
  }));
}

void expectCapturedInWindow(const DockingProblem& p, const ValidationResult& f) {
  EXPECT_EQ(f.status, DockingStatus::Captured) << f.message;
  EXPECT_LT(f.final_error, p.control.capture_tolerance);
  EXPECT_GE(f.normal_speed, p.target.capture_speed_min);
  EXPECT_LE(f.normal_speed, p.target.capture_speed_max);
  EXPECT_EQ(lastMode(f), static_cast<int>(FlightMode::Captured));
  EXPECT_EQ(static_cast<int>(f.tracker_log.size()), f.samples);
}

class FlightSil : public ::testing::TestWithParam<std::tuple<const char*, FlightReal>> {};

}  // namespace

// Table 1, fold_four_link (the plan crosses the fold: the damped inverse before T) and
// homogeneous_12_link, each in both builds: captured inside the window, like validatePlan.
TEST_P(FlightSil, CapturesInsideTheWindowLikeValidatePlan) {
  const auto [name, real] = GetParam();
  const Planned& pl = planned(name);
  ASSERT_EQ(pl.result.status, PlanStatus::Planned) << pl.result.message;
  const Trajectory& traj = pl.result.optimization->trajectory;
  const FlightPlanData data = makeFlightPlanData(pl.problem, traj);
  auto t = tracker(data, real);
  const ValidationResult f = fly(pl.problem, traj, data, *t);
  expectCapturedInWindow(pl.problem, f);
  const ValidationResult& v = *pl.result.validation;
  // The flight computer's law captures at the same sample as the plan's validation (at T).
  EXPECT_NEAR(f.time, v.time, 1e-9);
  EXPECT_LT(f.max_tracking_error, 2.0 * v.max_tracking_error + 1e-3);
  if (real == FlightReal::Double) {
    // The plan's validation is this flight: the same tracker build in the same loop.
    EXPECT_EQ(f.final_error, v.final_error);
    EXPECT_EQ(f.normal_speed, v.normal_speed);
    EXPECT_EQ(f.max_tracking_error, v.max_tracking_error);
  }
  std::printf("[flight] %-20s %-6s  C tracker: t = %.3f s, error %.4f mm, v_n = %.6f m/s, v_t = %.6f m/s, "
              "tracking %.3f mm, frame %.3f deg | validatePlan: t = %.3f s, error %.4f mm, v_n = %.6f m/s, "
              "v_t = %.6f m/s, tracking %.3f mm\n",
              name, toString(real), f.time, 1e3 * f.final_error, f.normal_speed, f.tangential_speed,
              1e3 * f.max_tracking_error, f.frame_rotation * 180.0 / 3.141592653589793, v.time, 1e3 * v.final_error,
              v.normal_speed, v.tangential_speed, 1e3 * v.max_tracking_error);
}

INSTANTIATE_TEST_SUITE_P(Problems, FlightSil,
                         ::testing::Combine(::testing::Values("matunaga_four_link", "fold_four_link", "homogeneous_12_link"),
                                            ::testing::Values(FlightReal::Double, FlightReal::Float)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param)) + "_" + toString(std::get<1>(info.param));
                         });

// The wide host build (docs/flight.md §5.1) is the same code in double with larger arrays: on a plan
// the flight build accepts it gives the flight build's commands bit for bit, at every sample.
TEST(FlightWide, GivesTheFlightBuildsCommandsBitForBit) {
  const Planned& pl = planned("homogeneous_12_link");
  ASSERT_EQ(pl.result.status, PlanStatus::Planned) << pl.result.message;
  const Trajectory& traj = pl.result.optimization->trajectory;
  const FlightPlanData data = makeFlightPlanData(pl.problem, traj);
  ASSERT_LE(data.n_joints, flightMaxJoints());
  EXPECT_GT(wideFlightMaxJoints(), flightMaxJoints());
  auto flight = makeFlightTracker(data);
  auto wide = makeWideFlightTracker(data);
  EXPECT_EQ(wide->real(), FlightReal::Double);
  const ValidationResult rf = fly(pl.problem, traj, data, *flight), rw = fly(pl.problem, traj, data, *wide);
  expectCapturedInWindow(pl.problem, rw);
  EXPECT_EQ(rw.samples, rf.samples);
  EXPECT_EQ(rw.sample_t, rf.sample_t);
  EXPECT_EQ(lastMode(rw), lastMode(rf));
  EXPECT_EQ(rw.final_error, rf.final_error);
  EXPECT_EQ(rw.normal_speed, rf.normal_speed);
  EXPECT_EQ(rw.min_sigma, rf.min_sigma);
  // Sample by sample, from the same inputs.
  ASSERT_EQ(flight->init(), 0);
  ASSERT_EQ(wide->init(), 0);
  const int joints = data.n_links - 1;
  FlightInput in;
  in.theta = VecX::Zero(joints);
  in.valid = kFlightValidEncoders | kFlightValidVision;
  for (int k = 0; k < rf.samples; ++k) {
    in.t = rf.sample_t[static_cast<std::size_t>(k)];
    in.theta = VecX::Constant(joints, 0.01 * k) + VecX::LinSpaced(joints, -1.0, 1.0);
    in.target_rel = Vec2(0.3 - 0.01 * k, -0.1);
    FlightOutput a, b;
    ASSERT_EQ(flight->step(in, a), wide->step(in, b)) << "sample " << k;
    EXPECT_EQ(a.rate, b.rate) << "sample " << k;
    EXPECT_EQ(a.mode, b.mode);
    EXPECT_EQ(a.t_next, b.t_next);
    EXPECT_EQ(a.sigma_min, b.sigma_min);
    VecX ra(joints), rb(joints);
    EXPECT_EQ(flight->rate(in.t, ra), wide->rate(in.t, rb));
    EXPECT_EQ(ra, rb);
  }
}

// The impact objective (`symdock plan --objective impact`): the same three problems planned for the
// smallest contact impulse, flown by both builds; the float build captures inside the window at the
// double build's sample, with the same modes, final error and contact speed up to its rounding.
class FlightSilImpact : public ::testing::TestWithParam<const char*> {};

TEST_P(FlightSilImpact, BothBuildsCaptureInsideTheWindow) {
  const char* name = GetParam();
  const Planned& pl = planned(name, PlanningSpec::Objective::Impact);
  ASSERT_EQ(pl.result.status, PlanStatus::Planned) << pl.result.message;
  const Trajectory& traj = pl.result.optimization->trajectory;
  const FlightPlanData data = makeFlightPlanData(pl.problem, traj);
  auto d = makeFlightTracker(data);
  auto f = makeFloatFlightTracker(data);
  const ValidationResult rd = fly(pl.problem, traj, data, *d), rf = fly(pl.problem, traj, data, *f);
  expectCapturedInWindow(pl.problem, rd);
  expectCapturedInWindow(pl.problem, rf);
  const ValidationResult& v = *pl.result.validation;
  EXPECT_NEAR(rd.time, v.time, 1e-9);
  EXPECT_NEAR(rf.time, rd.time, 1e-9);
  EXPECT_EQ(rf.samples, rd.samples);
  EXPECT_EQ(lastMode(rf), lastMode(rd));
  EXPECT_LT(std::abs(rf.final_error - rd.final_error), 1e-6);
  EXPECT_LT(std::abs(rf.normal_speed - rd.normal_speed), 1e-6);
  std::printf("[flight] impact %-20s T = %.3f s | double: t = %.3f s, error %.4f mm, v_n = %.6f m/s | float: t = %.3f s, "
              "error %.4f mm, v_n = %.6f m/s | float - double: error %+.3e m, v_n %+.3e m/s\n",
              name, traj.duration(), rd.time, 1e3 * rd.final_error, rd.normal_speed, rf.time, 1e3 * rf.final_error,
              rf.normal_speed, rf.final_error - rd.final_error, rf.normal_speed - rd.normal_speed);
}

INSTANTIATE_TEST_SUITE_P(Problems, FlightSilImpact,
                         ::testing::Values("matunaga_four_link", "fold_four_link", "homogeneous_12_link"),
                         [](const auto& info) { return std::string(info.param); });

// Two samples in a row without vision in the middle of the Table 1 manoeuvre: the feed-forward
// alone over those holds (SDF_WARN_VISION_DROPOUT), then the feedback resumes and captures.
class FlightDropout : public ::testing::TestWithParam<FlightReal> {};

TEST_P(FlightDropout, TwoSampleVisionDropoutMidManoeuvreStillCaptures) {
  const Planned& pl = planned("matunaga_four_link");
  ASSERT_EQ(pl.result.status, PlanStatus::Planned) << pl.result.message;
  const Trajectory& traj = pl.result.optimization->trajectory;
  const FlightPlanData data = makeFlightPlanData(pl.problem, traj);
  auto t = tracker(data, GetParam());
  const int mid = static_cast<int>(0.5 * traj.duration() / pl.problem.control.sampling_time);
  ValidationHooks h;
  h.valid = [mid](int k, double) { return (k == mid || k == mid + 1) ? kFlightValidEncoders : kFlightValidEncoders | kFlightValidVision; };
  const ValidationResult f = fly(pl.problem, traj, data, *t, {}, h);
  expectCapturedInWindow(pl.problem, f);
  EXPECT_EQ(dropoutSamples(f), 2);
  // The tracker was given those samples without vision, and a NaN camera vector.
  for (int k : {mid, mid + 1}) {
    const FlightInput& in = f.tracker_log[static_cast<std::size_t>(k)].in;
    EXPECT_EQ(in.valid, kFlightValidEncoders) << k;
    EXPECT_TRUE(std::isnan(in.target_rel.x()) && std::isnan(in.target_rel.y())) << k;
  }
  std::printf("[flight] dropout %s: samples %d and %d without vision, captured at t = %.3f s, error %.3f mm, "
              "v_n = %.5f m/s\n", toString(GetParam()), mid, mid + 1, f.time, 1e3 * f.final_error, f.normal_speed);
}

TEST_P(FlightDropout, ThreeSamplesWithoutVisionEndInTheSafeHold) {
  const Planned& pl = planned("matunaga_four_link");
  const Trajectory& traj = pl.result.optimization->trajectory;
  const FlightPlanData data = makeFlightPlanData(pl.problem, traj);
  auto t = tracker(data, GetParam());
  ValidationHooks h;
  h.valid = [](int k, double) { return (k >= 3 && k <= 5) ? kFlightValidEncoders : kFlightValidEncoders | kFlightValidVision; };
  const ValidationResult f = fly(pl.problem, traj, data, *t, {}, h);
  EXPECT_EQ(f.status, DockingStatus::Timeout);
  EXPECT_EQ(lastMode(f), static_cast<int>(FlightMode::SafeHold));
  EXPECT_STREQ(flightStatusName(lastStatus(f)), "SDF_ERR_VISION_LOST");
  EXPECT_EQ(f.samples, 6);
}

INSTANTIATE_TEST_SUITE_P(Builds, FlightDropout, ::testing::Values(FlightReal::Double, FlightReal::Float),
                         [](const auto& info) { return std::string(toString(info.param)); });

// The log (handoff/tracker_log.hpp): a header with the documented columns, one row per sdf_step, %.17g numbers.
TEST(FlightLog, OneRowPerStepWithTheDocumentedColumns) {
  const Planned& pl = planned("matunaga_four_link");
  const Trajectory& traj = pl.result.optimization->trajectory;
  const FlightPlanData data = makeFlightPlanData(pl.problem, traj);
  auto t = makeFlightTracker(data);
  const ValidationResult f = fly(pl.problem, traj, data, *t);
  EXPECT_EQ(static_cast<int>(f.tracker_log.size()), f.samples);
  std::istringstream in(trackerLogCsv(pl.problem.chain.numJoints(), f.tracker_log));
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,theta_1,theta_2,theta_3,target_rel_x,target_rel_y,valid,rate_1,rate_2,rate_3,mode,status");
  int rows = 0;
  std::string line, last;
  while (std::getline(in, line)) {
    ++rows;
    last = line;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 11);
  }
  EXPECT_EQ(rows, f.samples);
  // The last row: the capture sample, mode 4 (SDF_MODE_CAPTURED), status 0, valid 3.
  EXPECT_NE(last.find(",3,"), std::string::npos);
  EXPECT_EQ(last.substr(last.size() - 4), ",4,0");
  // %.17g: the first row's time and first encoder read back as the logged doubles.
  std::istringstream first(trackerLogCsv(pl.problem.chain.numJoints(), {f.tracker_log.front()}));
  std::getline(first, line);
  std::getline(first, line);
  EXPECT_EQ(std::stod(line.substr(0, line.find(','))), f.tracker_log.front().in.t);
  const std::size_t c1 = line.find(',') + 1;
  EXPECT_EQ(std::stod(line.substr(c1, line.find(',', c1) - c1)), f.tracker_log.front().in.theta(0));
}

// The generated C source (handoff/flight_plan_source.hpp) holds the same plan: both CRCs, the arrays
// as %.17g literals; written as both files.
TEST(FlightSource, GeneratedPlanSourceCarriesBothCrcs) {
  const Planned& pl = planned("matunaga_four_link");
  const FlightPlanData data = makeFlightPlanData(pl.problem, pl.result.optimization->trajectory);
  const std::string dir = ::testing::TempDir() + "/flight_source_test";
  writeFlightPlanSource(data, dir);
  std::ifstream in(dir + "/sdf_plan_data.c");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string c = ss.str();
  char hex[16];
  for (const FlightReal r : {FlightReal::Double, FlightReal::Float}) {
    std::snprintf(hex, sizeof hex, "0x%08Xu", flightPlanCrc(data, r));
    EXPECT_NE(c.find(hex), std::string::npos) << toString(r);
    std::snprintf(hex, sizeof hex, "0x%08Xu", flightPlanHeaderCrc(data, r));
    EXPECT_NE(c.find(hex), std::string::npos) << toString(r);
  }
  EXPECT_NE(c.find("const sdf_plan symdock_plan = {"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/sdf_plan_data.h"));
  std::filesystem::remove_all(dir);
}

// The float build flies the same flight as the double one up to its rounding (docs/flight.md §7.3):
// same samples and modes, final error and contact speed within micrometres and micrometres per second.
TEST(FlightFloat, FliesTheDoubleFlightUpToRounding) {
  for (const char* name : {"matunaga_four_link", "fold_four_link", "homogeneous_12_link"}) {
    const Planned& pl = planned(name);
    const Trajectory& traj = pl.result.optimization->trajectory;
    const FlightPlanData data = makeFlightPlanData(pl.problem, traj);
    auto d = makeFlightTracker(data);
    auto f = makeFloatFlightTracker(data);
    const ValidationResult rd = fly(pl.problem, traj, data, *d), rf = fly(pl.problem, traj, data, *f);
    EXPECT_EQ(rd.samples, rf.samples) << name;
    EXPECT_EQ(rd.status, rf.status) << name;
    EXPECT_LT(std::abs(rd.final_error - rf.final_error), 1e-6) << name;
    EXPECT_LT(std::abs(rd.normal_speed - rf.normal_speed), 1e-6) << name;
    std::printf("[flight] float - double %-20s: final error %+.3e m, v_n %+.3e m/s, v_t %+.3e m/s, tracking %+.3e m\n",
                name, rf.final_error - rd.final_error, rf.normal_speed - rd.normal_speed,
                rf.tangential_speed - rd.tangential_speed, rf.max_tracking_error - rd.max_tracking_error);
  }
}

// The torque drive (joint servos on the true chain, docs/physics.md §7): the servo follows sdf_rate
// with its lag, and the flight still captures inside the window.
TEST(FlightSilTorque, Table1CapturesOnTheTorqueDrive) {
  const Planned& pl = planned("matunaga_four_link");
  const Trajectory& traj = pl.result.optimization->trajectory;
  const FlightPlanData data = makeFlightPlanData(pl.problem, traj);
  auto t = makeFlightTracker(data);
  ValidationOptions o;
  o.simulator = simulatorOptions(pl.problem, Drive::Torque);
  const ValidationResult f = fly(pl.problem, traj, data, *t, o);
  expectCapturedInWindow(pl.problem, f);
  std::printf("[flight] torque drive: captured at t = %.3f s, error %.4f mm, v_n = %.6f m/s\n", f.time, 1e3 * f.final_error,
              f.normal_speed);
}
