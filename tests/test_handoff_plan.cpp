// The hand-off of a real plan, in process: Table 1 planned by symdock::plan, its plan directory
// saved and read back, exported and verified with the replay on the true dynamics.
#include "handoff_fixtures.hpp"

#include "handoff/export.hpp"
#include "handoff/export_formats.hpp"
#include "handoff/export_metadata.hpp"
#include "handoff/plan_directory.hpp"
#include "handoff/verify.hpp"

#include "dynamics/problem_setup.hpp"
#include "planner/plan.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace symdock;
namespace fs = std::filesystem;

namespace {

using HandoffPlan = fx::PlannedTable1;

TEST_F(HandoffPlan, SavedDirectoryReadsBackTheSamePlan) {
  const PlanRunInfo info = planRunInfo(options_);
  EXPECT_EQ(info.planner, "RRTConnect");
  EXPECT_EQ(info.nodes, 31);
  const fs::path out = dir_ / "plan";
  savePlanDirectory(out, problem_, bytes_, result_, info);
  for (const char* f : {kPlanJsonFile, kPlanTrajectoryFile, kPlanSvgFile, kPlanDataFile, kPlanProblemFile, kPlanTrackerLogFile}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  const Json pj = planJson(problem_, result_, info.drive);
  EXPECT_EQ(readBytes(out / kPlanJsonFile, kExitUsage), pj.dump(2) + "\n");
  // tracker_log.csv: the validation's flight, a header and one row per sdf_step call (one per sample).
  const std::string log = readBytes(out / kPlanTrackerLogFile, kExitUsage);
  EXPECT_EQ(log.substr(0, log.find('\n')),
            "t,theta_1,theta_2,theta_3,target_rel_x,target_rel_y,valid,rate_1,rate_2,rate_3,mode,status");
  EXPECT_EQ(static_cast<int>(std::count(log.begin(), log.end(), '\n')), result_.validation->samples + 1);
  EXPECT_EQ(fx::keys(pj), (std::vector<std::string>{"problem", "status", "message", "objective", "duration", "contact",
                                                "min_clearance", "planned_clearance", "clearance_replans",
                                                "lower_bound", "lower_bound_scope", "stages",
                                                "resolved_rate", "resolved_rate_limited", "robust", "drive", "total_time"}));
  EXPECT_TRUE(pj["robust"].is_null());  // a nominal plan
  EXPECT_EQ(fx::keys(pj["stages"]), (std::vector<std::string>{"sampling", "bound", "optimization", "validation"}));

  const PlanDirectory back = readPlanDirectory(out);
  const PlanData want = planDataOf(problem_, bytes_, result_, info);
  EXPECT_EQ(back.problem_bytes, bytes_);
  EXPECT_EQ(back.problem.name, problem_.name);
  EXPECT_EQ(back.data.problem_sha256, sha256Hex(bytes_));
  EXPECT_EQ(back.data.planner, "RRTConnect");
  EXPECT_EQ(back.data.seed, 1u);
  EXPECT_EQ(back.data.nodes, 31);
  EXPECT_EQ(back.data.drive, "kinematic");
  EXPECT_FALSE(back.data.target_override);
  EXPECT_EQ(back.data.retime_factor, result_.retime_factor);
  // The knots round-trip exactly (JSON doubles), and so does the validation trace.
  const Trajectory& tr = result_.optimization->trajectory;
  EXPECT_EQ(back.data.trajectory.times(), tr.times());
  EXPECT_EQ(back.data.trajectory.knotPositions(), tr.knotPositions());
  EXPECT_EQ(back.data.trajectory.knotVelocities(), tr.knotVelocities());
  EXPECT_EQ(back.data.trajectory.knotAccelerations(), tr.knotAccelerations());
  EXPECT_EQ(back.data.trace_t, result_.validation->t);
  EXPECT_EQ(back.data.trace_base_attitude, result_.validation->base_attitude);
  ASSERT_EQ(back.data.trace_end_a.size(), result_.validation->end_a.size());
  EXPECT_EQ(back.data.trace_end_a.back(), result_.validation->end_a.back());
  EXPECT_EQ(back.data.validation, pj["stages"]["validation"]);
  EXPECT_EQ(planDataJson(back.data), planDataJson(want));

  // An overridden target is recorded and applied when the directory is read back.
  DockingProblem moved = problem_;
  moved.target.position += Vec2(0.001, 0.0);
  savePlanDirectory(dir_ / "moved", moved, bytes_, result_, planRunInfo(options_, true));
  const PlanDirectory m = readPlanDirectory(dir_ / "moved");
  ASSERT_TRUE(m.data.target_override);
  EXPECT_EQ(m.problem.target.position, moved.target.position);

  // Only a planned result is saved; nothing is left behind.
  PlanResult failed = result_;
  failed.status = PlanStatus::NlpFailed;
  EXPECT_THROW(savePlanDirectory(dir_ / "failed", problem_, bytes_, failed, info), UsageError);
  EXPECT_FALSE(fs::exists(dir_ / "failed"));
}

TEST_F(HandoffPlan, ExportedCsvVerifiesAndItsReplayCaptures) {
  savePlanDirectory(dir_ / "plan", problem_, bytes_, result_, planRunInfo(options_));
  const ExportReport e = exportPlan(dir_ / "plan", "csv", 50.0, std::nullopt, "2026-12-17T12:00:00Z");
  const double T = result_.optimization->trajectory.duration();
  EXPECT_EQ(e.duration, T);
  EXPECT_EQ(e.sample_count, static_cast<int>(std::ceil(T * 50.0 - 1e-9)) + 1);
  EXPECT_EQ(e.time_scale, result_.retime_factor);
  EXPECT_LE(e.peaks.rate, problem_.joints.max_rate * (1 + kLimitTolerance));
  EXPECT_LE(e.peaks.accel, problem_.joints.max_accel * (1 + kLimitTolerance));

  const VerifyReport v = verifyExport(e.file, fs::path(fx::table1Path()));
  EXPECT_EQ(v.exitCode(), kExitSuccess) << v.replay_message;
  EXPECT_EQ(v.crc32, e.crc32);
  ASSERT_TRUE(v.replay);
  ASSERT_TRUE(v.replay->possible);
  ASSERT_TRUE(v.replay->tracked);
  const TrackedReplay& tr = *v.replay->tracked;
  EXPECT_EQ(tr.status, DockingStatus::Captured);
  EXPECT_TRUE(tr.captured_at_T);
  EXPECT_TRUE(tr.inside_window);
  EXPECT_LT(tr.contact.final_error, problem_.control.capture_tolerance);
  // The validation flight of the plan itself: the same tracker on the same dynamics.
  EXPECT_NEAR(tr.contact.normal_speed, result_.validation->normal_speed, 2e-4);
  // Open loop: the asymmetry of the true chain shows as an end A error of millimetres.
  ASSERT_TRUE(v.replay->open_loop);
  EXPECT_GT(v.replay->open_loop->final_error, 1e-4);
  EXPECT_LT(v.replay->open_loop->final_error, 0.05);
  EXPECT_NEAR(v.replay->open_loop->time, T, 1e-9);
  const Json j = verifyReportJson(v);
  EXPECT_EQ(j["status"], "verified");
  EXPECT_EQ(fx::keys(j["replay"]), (std::vector<std::string>{"problem_sha256_match", "drive", "capture_tolerance", "window",
                                                         "open_loop", "tracked"}));
  EXPECT_EQ(fx::keys(j["replay"]["tracked"]), (std::vector<std::string>{"time", "final_error", "normal_speed", "tangential_speed",
                                                                    "status", "error_at_T", "captured_at_T",
                                                                    "inside_window"}));

  // The middle joint bent by 0.05 rad all along and the table re-signed: the file is sound, the
  // replay misses (a report, exit code 14, not an exception).
  const PlanDirectory pd = readPlanDirectory(dir_ / "plan");
  SampleTable bent = sampleTable(pd.problem, pd.data, 50.0);
  for (int r = 0; r < bent.rows(); ++r) bent.data[static_cast<std::size_t>(r * bent.cols() + bent.colTheta(1))] += 0.05;
  const std::string csv = renderExport(
      "csv", exportMetadata(pd.problem, pd.data, bent, 50.0, "csv", "2026-12-17T11:00:00.000Z", "2026-12-17T12:00:00.000000000"),
      bent);
  const VerifyReport b = verifyExportBytes(csv, "bent.csv", fs::path(fx::table1Path()));
  EXPECT_TRUE(b.replay_failed);
  EXPECT_EQ(b.exitCode(), kExitReplay);
  EXPECT_NE(b.replay_message.find("tracked replay"), std::string::npos) << b.replay_message;
  EXPECT_EQ(verifyReportJson(b)["status"], "replay_failed");
  EXPECT_GT(b.replay->tracked->error_at_T, problem_.control.capture_tolerance);

  // Another problem file: not the plan's (exit 3).
  try {
    (void)verifyExport(e.file, fs::path(SYMDOCK_PROBLEMS_DIR) / "blocked_four_link.yaml");
    FAIL() << "verified";
  } catch (const Error& err) {
    EXPECT_EQ(err.code(), kExitProblem);
    EXPECT_NE(std::string(err.what()).find("SHA-256"), std::string::npos) << err.what();
  }
}

}  // namespace
