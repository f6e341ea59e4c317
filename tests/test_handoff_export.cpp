// exportPlan and verifyExport on a plan directory made without the planner (handoff_fixtures.hpp):
// the report and its JSON, the typed errors of bad arguments, a changed problem file, and a plan
// beyond its limits (nothing is written), and the plan data file read back.
#include "handoff_fixtures.hpp"

#include "handoff/export.hpp"
#include "handoff/export_formats.hpp"
#include "handoff/export_metadata.hpp"
#include "handoff/verify.hpp"
#include "handoff/workspace_report.hpp"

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

class HandoffExport : public ::testing::Test {
 protected:
  void SetUp() override {
    bytes_ = readBytes(fx::table1Path(), kExitProblem);
    problem_ = parseProblem(bytes_, fx::table1Path());
    dir_ = fx::handoffScratch(::testing::UnitTest::GetInstance()->current_test_info()->name());
    fx::writePlanData(dir_, fx::smoothPlan(problem_, bytes_, 3.3), bytes_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string bytes_;
  DockingProblem problem_;
  fs::path dir_;
};

TEST_F(HandoffExport, ReportAndJsonOfACsvExport) {
  std::vector<std::string> lines;
  const ExportReport r = exportPlan(dir_, "csv", 50.0, std::nullopt, "2026-12-17T12:00:00Z",
                                    [&lines](const std::string& l) { lines.push_back(l); });
  EXPECT_EQ(r.file, dir_ / "export.csv");
  EXPECT_EQ(r.bytes, fs::file_size(r.file));
  EXPECT_EQ(r.sample_count, static_cast<int>(std::ceil(3.3 * 50.0 - 1e-9)) + 1);
  EXPECT_EQ(r.columns, 17);
  EXPECT_EQ(r.joint_count, 3);
  EXPECT_EQ(r.duration, 3.3);
  EXPECT_EQ(r.planned_duration, 3.3);
  EXPECT_EQ(r.time_scale, 1.0);
  EXPECT_EQ(r.epoch, "2026-12-17T12:00:00.000000000");
  EXPECT_NEAR(r.peaks.rate, 1.5 * 0.2 / 3.3, 1e-9);
  EXPECT_EQ(lines.size(), 2u);
  const Json j = exportReportJson(r);
  EXPECT_EQ(fx::keys(j), (std::vector<std::string>{"status", "format", "file", "bytes", "problem", "problem_sha256", "rate",
                                               "sample_period", "sample_count", "columns", "joint_count", "duration",
                                               "planned_duration", "time_scale", "peaks", "crc32", "limits", "epoch", "time"}));
  EXPECT_EQ(j["status"], "exported");
  EXPECT_EQ(j["crc32"], r.crc32);
  EXPECT_EQ(fx::keys(j["peaks"]), (std::vector<std::string>{"rate", "acceleration", "torque"}));
  EXPECT_TRUE(j["peaks"]["torque"].is_null());  // Table 1 has no torque limit

  const VerifyReport v = verifyExport(r.file);
  EXPECT_EQ(v.crc32, r.crc32);
  EXPECT_EQ(v.sample_count, r.sample_count);
  const Json vj = verifyReportJson(v);
  EXPECT_EQ(fx::keys(vj), (std::vector<std::string>{"status", "file", "format", "schema", "schema_version", "problem", "crc32",
                                                "crc_checked", "sample_count", "sample_period", "duration",
                                                "limits_checked", "replay", "tracker_log", "pil"}));
  EXPECT_EQ(vj["status"], "verified");
  EXPECT_EQ(vj["file"], r.file.string());
  EXPECT_TRUE(vj["replay"].is_null());
  EXPECT_TRUE(vj["tracker_log"].is_null());
}

TEST_F(HandoffExport, EveryFormatVerifiesAndCarriesTheSameCrc) {
  for (const std::string& format : exportFormats()) {
    const ExportReport r = exportPlan(dir_, format, 20.0, dir_ / ("out." + format), "2026-12-17T12:00:00");
    const VerifyReport v = verifyExport(r.file);
    EXPECT_EQ(v.format, format);
    EXPECT_EQ(v.crc32, r.crc32) << format;
    EXPECT_EQ(v.limits_checked, format != "ccsds-aem");
    EXPECT_EQ(v.exitCode(), kExitSuccess);
  }
}

TEST_F(HandoffExport, BadArgumentsAreUsageErrorsAndWriteNothing) {
  EXPECT_THROW((void)exportPlan(dir_, "xml"), UsageError);
  EXPECT_THROW((void)exportPlan(dir_, "csv", 0.5), UsageError);
  EXPECT_THROW((void)exportPlan(dir_, "csv", 1001.0), UsageError);
  EXPECT_THROW((void)exportPlan(dir_, "csv", std::nan("")), UsageError);
  EXPECT_THROW((void)exportPlan(dir_, "csv", 50.0, std::nullopt, "2026-13-01T00:00:00"), UsageError);
  EXPECT_THROW((void)exportPlan(dir_ / "missing", "csv"), UsageError);
  EXPECT_THROW((void)exportPlan(dir_, "csv", 50.0, dir_ / "no" / "x.csv"), OutputError);
  EXPECT_FALSE(fs::exists(dir_ / "export.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "no"));
  try {
    (void)verifyExport(dir_ / "missing.csv");
    ADD_FAILURE() << "verified";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitUsage);
  }
}

TEST_F(HandoffExport, AChangedProblemFileIsAProblemError) {
  std::ofstream(dir_ / kPlanProblemFile, std::ios::app) << "\n# edited\n";
  try {
    (void)exportPlan(dir_, "csv");
    FAIL() << "exported";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitProblem);
    EXPECT_NE(std::string(e.what()).find("SHA-256"), std::string::npos) << e.what();
  }
}

TEST_F(HandoffExport, APlanBeyondItsLimitsIsALimitsErrorAndWritesNothing) {
  // d = 1.5 rad over 3.3 s: a peak acceleration of 0.83 rad/s^2, four times Table 1's 0.2 rad/s^2.
  fx::writePlanData(dir_, fx::smoothPlan(problem_, bytes_, 3.3, 9, 1.5), bytes_);
  try {
    (void)exportPlan(dir_, "csv");
    FAIL() << "exported";
  } catch (const LimitsError& e) {
    EXPECT_NE(std::string(e.what()).find("max_accel"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not exported"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "export.csv"));
}

TEST_F(HandoffExport, PlanDataReadsBackTheSame) {
  const PlanData d = fx::smoothPlan(problem_, bytes_, 3.3);
  const PlanData back = readPlanData(dir_);
  EXPECT_EQ(planDataJson(back), planDataJson(d));
  EXPECT_EQ(back.trajectory.times(), d.trajectory.times());
  EXPECT_EQ(back.trajectory.knotPositions(), d.trajectory.knotPositions());
  EXPECT_EQ(back.trace_t, d.trace_t);
  EXPECT_EQ(back.retime_factor, d.retime_factor);
  // A field of the wrong type names the file and is a problem error, not an internal one.
  for (const std::string bad : {R"({"schema": 1})", R"({"schema": "symdock.plan_data", "version": "1"})", "[1, 2]", "{"}) {
    try {
      (void)parsePlanData(bad, "x/plan_data.json");
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), kExitProblem) << bad;
      EXPECT_EQ(std::string(e.what()).rfind("x/plan_data.json: ", 0), 0u) << e.what();
    }
  }
  Json j = Json::parse(planDataJson(d));
  j["seed"] = "one";
  EXPECT_THROW((void)parsePlanData(j.dump(), "x"), Error);
}

TEST_F(HandoffExport, ANameThatIsNotUtf8IsEscapedInEveryFileAndReport) {
  // yaml-cpp takes any bytes in a name: the files and reports escape them (printable()) instead of
  // failing to write JSON.
  problem_.name = "table \xFF 1";
  const PlanData d = fx::smoothPlan(problem_, bytes_, 3.3);
  EXPECT_TRUE(fx::validUtf8(planDataJson(d)));
  const SampleTable t = sampleTable(problem_, d, 50.0);
  const Json m = exportMetadata(problem_, d, t, 50.0, "csv", "2026-12-17T11:00:00.000Z", "2026-12-17T12:00:00.000000000");
  EXPECT_EQ(m["problem"]["name"], "table \\xFF 1");
  for (const std::string& format : exportFormats()) {
    if (format == "hdf5") continue;  // binary
    EXPECT_TRUE(fx::validUtf8(renderExport(format, m, t))) << format;
  }
  EXPECT_TRUE(fx::validUtf8(workspaceJson(problem_, workspaceReport(problem_, problem_.target.position)).dump()));
}

}  // namespace
