// The data of `symdock view`'s plan page (handoff/view_data.hpp viewData) and its page
// (handoff/view_page.hpp) on a plan directory of Table 1: the trajectory's samples are the plan's
// (trajectory.csv to its 12 digits), the frames are the structure at those samples, the validated
// path is the plan's validation flight, the resolved-rate path is a direct compareResolvedRate()
// (and the plan's own comparison), the target override is applied; the page holds that data, and
// the writer leaves the page or nothing.
#include "handoff_fixtures.hpp"

#include "handoff/plan_directory.hpp"
#include "handoff/view_data.hpp"
#include "handoff/view_page.hpp"

#include "dynamics/problem_setup.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/plan.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace symdock;
namespace fs = std::filesystem;

namespace {

using HandoffView = fx::PlannedTable1;

/// |a - b| within the 12 significant digits trajectory.csv writes.
void expectTwelveDigits(double a, double b, const std::string& what) {
  EXPECT_LE(std::abs(a - b), 1e-11 * std::max(std::abs(b), 1e-3)) << what << ": " << a << " vs " << b;
}

void expectSameComparison(const ResolvedRateComparison& a, const ResolvedRateComparison& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.final_error, b.final_error);
  EXPECT_EQ(a.min_clearance, b.min_clearance);
  EXPECT_EQ(a.joint_limit_excursion, b.joint_limit_excursion);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.end_a, b.end_a);
}

TEST_F(HandoffView, TheDataIsThePlansTrajectoryFlightsAndComparison) {
  const fs::path dir = dir_ / "plan";
  savePlanDirectory(dir, problem_, bytes_, result_, planRunInfo(options_));
  const PlanView v = viewData(dir);
  EXPECT_EQ(v.source, dir.string());
  EXPECT_EQ(v.plan.dump(), planJson(problem_, result_, Drive::Kinematic).dump());  // plan.json, its field order

  // trajectory.csv's samples: the optimised trajectory at 0.02 s steps plus t = T.
  const Trajectory& traj = result_.optimization->trajectory;
  const std::vector<PlanSample> want = planSamples(problem_, traj);
  ASSERT_EQ(v.samples.size(), want.size());
  const double T = traj.duration();
  EXPECT_EQ(want.size(), static_cast<std::size_t>(std::ceil(T / 0.02 - 1e-9)) + 1);
  EXPECT_EQ(want.back().t, T);
  for (std::size_t i = 0; i < want.size(); ++i) {  // t is written to 10 significant digits
    EXPECT_NEAR(v.samples[i].t, i + 1 == want.size() ? T : 0.02 * static_cast<double>(i), 1e-9) << i;
    for (Eigen::Index j = 0; j < want[i].q.size(); ++j) {
      expectTwelveDigits(v.samples[i].q(j), want[i].q(j), "q");
      expectTwelveDigits(v.samples[i].qdot(j), want[i].qdot(j), "qdot");
    }
    for (int k = 0; k < 2; ++k) {
      expectTwelveDigits(v.samples[i].end_a(k), want[i].end_a(k), "end_a");
      expectTwelveDigits(v.samples[i].v_a(k), want[i].v_a(k), "v_a");
    }
  }
  // The plan starts at the problem's posture and reaches the target at T (within the capture tolerance).
  const SymmetricModel model = makeSymmetricModel(problem_.chain);
  EXPECT_LE((v.samples.back().end_a - problem_.target.position).norm(), problem_.control.capture_tolerance);
  EXPECT_LT((endA(model, result_.q_start) - v.samples.front().end_a).norm(), 1e-11);

  // Frames: every sample while there are at most kViewMaxFrames (Table 1: T / 0.02 s ~ 216 of them),
  // each the whole chain, end A first, at its sample's joints.
  ASSERT_LE(v.samples.size(), kViewMaxFrames);
  ASSERT_EQ(v.frames.size(), v.samples.size());
  for (std::size_t k = 0; k < v.frames.size(); ++k) {
    EXPECT_EQ(v.frames[k].sample, k);
    ASSERT_EQ(v.frames[k].points.size(), 5u);  // four links, five joint points
    EXPECT_LT((v.frames[k].points.front() - v.samples[k].end_a).norm(), 1e-11);
    for (std::size_t p = 0; p + 1 < 5; ++p) {  // link lengths 0.3 m
      EXPECT_NEAR((v.frames[k].points[p + 1] - v.frames[k].points[p]).norm(), 0.3, 1e-12);
    }
  }

  // The validation flight and the resolved-rate comparison: the plan's, and a direct call's.
  EXPECT_EQ(v.directory.data.trace_end_a, result_.validation->end_a);
  const ResolvedRateComparison direct = compareResolvedRate(problem_, simulatorOptions(problem_, Drive::Kinematic));
  expectSameComparison(v.resolved_rate, direct);
  ASSERT_TRUE(result_.resolved_rate);
  expectSameComparison(v.resolved_rate, *result_.resolved_rate);
  EXPECT_EQ(v.resolved_rate.status, DockingStatus::Captured);
  EXPECT_LE((v.resolved_rate.end_a.back() - problem_.target.position).norm(), problem_.control.capture_tolerance);

  // The workspace boundary: about kViewBoundaryPoints points, all of them within reach (|P| <= a = 0.6 m).
  EXPECT_GE(v.boundary.size(), static_cast<std::size_t>(kViewBoundaryPoints));
  EXPECT_LE(v.boundary.size(), static_cast<std::size_t>(2 * kViewBoundaryPoints));
  for (const Vec2& p : v.boundary) EXPECT_LE(p.norm(), 0.6 + 1e-9);
}

TEST_F(HandoffView, ALongPlanIsAnimatedAtEverySecondSample) {
  // 10.01 s: 502 samples (0 to 10 s every 0.02 s, and T), so every 2nd of them and the last.
  const PlanData data = fx::smoothPlan(problem_, bytes_, 10.01);
  const fs::path dir = dir_ / "long";
  fs::create_directories(dir);
  fx::writePlanData(dir, data, bytes_);
  std::ofstream(dir / kPlanTrajectoryFile) << planTrajectoryCsv(problem_, data.trajectory);
  std::ofstream(dir / kPlanJsonFile) << R"({"status": "planned"})";
  const PlanView v = viewData(dir);
  ASSERT_EQ(v.samples.size(), 502u);
  ASSERT_EQ(v.frames.size(), 252u);
  for (std::size_t k = 0; k + 1 < v.frames.size(); ++k) EXPECT_EQ(v.frames[k].sample, 2 * k);
  EXPECT_EQ(v.frames.back().sample, 501u);
  EXPECT_EQ(v.plan, Json({{"status", "planned"}}));
  EXPECT_EQ(v.directory.data.trace_end_a, data.trace_end_a);
  EXPECT_EQ(planViewJson(v)["frames"].size(), 252u);
  EXPECT_EQ(planViewJson(v)["planned"].size(), 502u);
}

TEST_F(HandoffView, ThePageHoldsTheData) {
  const fs::path dir = dir_ / "plan";
  savePlanDirectory(dir, problem_, bytes_, result_, planRunInfo(options_));
  const PlanView v = viewData(dir);
  const Json j = planViewJson(v);
  EXPECT_EQ(fx::keys(j), (std::vector<std::string>{"kind", "title", "source", "plan", "frames", "planned", "validated",
                                                   "resolved_rate", "obstacles", "boundary", "target", "target_velocity",
                                                   "joints", "max_rate_deg"}));
  EXPECT_EQ(j["kind"], "plan");
  EXPECT_EQ(j["title"], "matunaga_four_link: time objective plan");
  EXPECT_EQ(j["joints"], 2);
  EXPECT_EQ(j["max_rate_deg"].get<double>(), 28.64789);  // 0.5 rad/s to 8 digits
  ASSERT_EQ(j["frames"].size(), v.frames.size());
  const Json& f = j["frames"].back();
  EXPECT_EQ(f["t"].get<double>(), roundSig(v.samples.back().t, 8));
  EXPECT_EQ(f["q_deg"][0].get<double>(), roundSig(v.samples.back().q(0) * kRadToDeg, 6));
  EXPECT_EQ(f["speed"].get<double>(), roundSig(v.samples.back().v_a.norm(), 6));
  EXPECT_EQ(j["planned"].size(), v.samples.size());
  EXPECT_EQ(j["validated"].size(), result_.validation->end_a.size());
  EXPECT_EQ(j["validated"].back()[0].get<double>(), result_.validation->end_a.back().x());  // full precision
  EXPECT_EQ(j["resolved_rate"].size(), v.resolved_rate.end_a.size());
  EXPECT_EQ(j["target"], Json::array({0.55, 0.0}));
  EXPECT_TRUE(j["obstacles"].empty());

  const std::string page = planViewPage(v);
  EXPECT_EQ(page, viewPage(j));
  EXPECT_NE(page.find(j.dump()), std::string::npos);  // embedded as compact JSON (no "</" in it)
  EXPECT_EQ(page.find("@DATA@"), std::string::npos);
  // "</" in the data cannot close the page's <script> element.
  const std::string escaped = viewPage(Json{{"kind", "plan"}, {"title", "a</script>b"}});
  EXPECT_NE(escaped.find(R"("a<\/script>b")"), std::string::npos);
}

TEST_F(HandoffView, TheOverriddenTargetIsTheOnePlannedFor) {
  DockingProblem moved = problem_;
  moved.target.position = Vec2(0.5, 0.1);
  PlanOptions options = options_;
  const PlanResult r = plan(moved, options);
  ASSERT_EQ(r.status, PlanStatus::Planned) << r.message;
  const fs::path dir = dir_ / "moved";
  savePlanDirectory(dir, moved, bytes_, r, planRunInfo(options, true));
  const PlanView v = viewData(dir);
  EXPECT_EQ(v.directory.problem.target.position, Vec2(0.5, 0.1));
  EXPECT_EQ(planViewJson(v)["target"], Json::array({0.5, 0.1}));
  expectSameComparison(v.resolved_rate, compareResolvedRate(moved, simulatorOptions(moved, Drive::Kinematic)));
  expectSameComparison(v.resolved_rate, *r.resolved_rate);
  EXPECT_LE((v.resolved_rate.end_a.back() - Vec2(0.5, 0.1)).norm(), problem_.control.capture_tolerance);
}

TEST_F(HandoffView, TheWriterWritesThePageOrNothing) {
  const fs::path dir = dir_ / "plan";
  savePlanDirectory(dir, problem_, bytes_, result_, planRunInfo(options_));
  const Json report = writePlanView(dir);
  const std::string page = readBytes(dir / "view.html", kExitUsage);
  EXPECT_EQ(page, planViewPage(viewData(dir)));
  EXPECT_EQ(fx::keys(report), (std::vector<std::string>{"status", "kind", "out", "bytes"}));
  EXPECT_EQ(report["status"], "written");
  EXPECT_EQ(report["kind"], "plan");
  EXPECT_EQ(report["out"], (dir / "view.html").string());
  EXPECT_EQ(report["bytes"].get<std::size_t>(), page.size());
  EXPECT_EQ(writePlanView(dir, dir_ / "other.html")["out"], (dir_ / "other.html").string());
  EXPECT_EQ(readBytes(dir_ / "other.html", kExitUsage), page);

  // Not a plan directory: a usage error before anything is written.
  const auto code = [](const auto& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.code();
    }
    return kExitSuccess;
  };
  EXPECT_EQ(code([&] { writePlanView(dir_ / "none", dir_ / "none.html"); }), kExitUsage);
  fs::create_directories(dir_ / "mc");
  std::ofstream(dir_ / "mc" / "runs.csv") << "run\n";
  EXPECT_EQ(viewKind(dir_ / "mc"), ViewKind::Montecarlo);
  EXPECT_EQ(code([&] { writePlanView(dir_ / "mc"); }), kExitUsage);
  EXPECT_FALSE(fs::exists(dir_ / "mc" / "view.html"));
  EXPECT_EQ(code([&] { writePlanView(dir, dir_ / "no" / "such" / "v.html"); }), kExitOutput);
  // A plan directory whose trajectory.csv is damaged: nothing is written.
  std::ofstream(dir / kPlanTrajectoryFile, std::ios::app) << "1,2,3\n";
  EXPECT_EQ(code([&] { writePlanView(dir, dir_ / "damaged.html"); }), kExitProblem);
  EXPECT_FALSE(fs::exists(dir_ / "damaged.html"));
  fs::remove(dir / kPlanProblemFile);
  EXPECT_EQ(code([&] { viewKind(dir); }), kExitUsage);
}

}  // namespace
