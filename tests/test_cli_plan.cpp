// End-to-end tests of `symdock plan`: the JSON contract, output files, exit codes, one-line errors.
#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

using symdock::testing::lineCount;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* kTable1 = "problems/matunaga_four_link.yaml";

fs::path scratchDir(const std::string& name) { return symdock::testing::scratchDir("plan", name); }

void expectNumber(const json& j, const char* key) {
  ASSERT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j[key].is_number()) << key << ": " << j[key].dump();
}

}  // namespace

TEST(CliPlan, JsonContract) {
  const auto r = runSymdock(std::string("plan ") + kTable1 + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "planned");
  EXPECT_EQ(j["objective"], "time");
  expectNumber(j, "duration");
  ASSERT_TRUE(j["contact"].is_object());
  for (const char* k : {"normal_speed", "tangential_speed", "impulse"}) expectNumber(j["contact"], k);
  // The planned window lies inside the user's, the plan's v_n inside the planned window.
  ASSERT_EQ(j["contact"]["window"].size(), 2u);
  ASSERT_EQ(j["contact"]["planned_window"].size(), 2u);
  EXPECT_EQ(j["contact"]["window"][1].get<double>(), 0.03);
  EXPECT_GE(j["contact"]["planned_window"][0].get<double>(), j["contact"]["window"][0].get<double>());
  EXPECT_LT(j["contact"]["planned_window"][1].get<double>(), j["contact"]["window"][1].get<double>());
  EXPECT_LE(j["contact"]["normal_speed"].get<double>(), j["contact"]["planned_window"][1].get<double>() + 1e-9);
  EXPECT_TRUE(j["contact"]["window_replans"].is_number_integer());
  expectNumber(j, "min_clearance");
  expectNumber(j, "lower_bound");  // N = 2, static target: certified
  EXPECT_TRUE(j["lower_bound_scope"].is_string());
  EXPECT_LE(j["lower_bound"].get<double>(), j["duration"].get<double>() + 1e-9);
  expectNumber(j, "total_time");
  const json& s = j["stages"];
  ASSERT_TRUE(s["sampling"].is_object());
  EXPECT_EQ(s["sampling"]["planner"], "RRTConnect");
  EXPECT_EQ(s["sampling"]["path"], "straight");  // Table 1's straight motion certifies: no planner ran
  expectNumber(s["sampling"], "time");
  expectNumber(s["sampling"], "path_length");
  ASSERT_TRUE(s["optimization"].is_object());
  EXPECT_TRUE(s["optimization"]["iterations"].is_number_integer());
  expectNumber(s["optimization"], "time");
  EXPECT_TRUE(s["optimization"]["ipopt_status"].is_string());
  expectNumber(s["optimization"], "max_constraint_violation");
  ASSERT_TRUE(s["validation"].is_object());
  EXPECT_EQ(s["validation"]["status"], "captured");
  for (const char* k : {"final_error", "normal_speed", "impulse", "min_clearance", "frame_rotation_deg", "min_sigma"}) {
    expectNumber(s["validation"], k);
  }
  EXPECT_TRUE(s["validation"]["damped_samples"].is_number_integer());
  // Flown inside the user's window.
  EXPECT_GE(s["validation"]["normal_speed"].get<double>(), 0.0);
  EXPECT_LE(s["validation"]["normal_speed"].get<double>(), 0.03);
  EXPECT_LT(s["validation"]["final_error"].get<double>(), 0.005);
  expectNumber(s["optimization"], "peak_torque");
  // The uniform slow-down that brought the exact peaks within the limits (planner/plan.hpp).
  expectNumber(s["optimization"], "retime_factor");
  EXPECT_GE(s["optimization"]["retime_factor"].get<double>(), 1.0);
  EXPECT_LT(s["optimization"]["retime_factor"].get<double>(), 1.01);
  EXPECT_EQ(s["optimization"]["retime_replans"], 0);
  EXPECT_EQ(s["optimization"]["resolved_all_pairs"], false);
  EXPECT_EQ(s["optimization"]["resolved_torque_rows"], false);
  EXPECT_TRUE(s["optimization"]["max_torque"].is_null());  // Table 1 has no torque limit
  EXPECT_EQ(j["drive"], "kinematic");
  ASSERT_TRUE(j["resolved_rate"].is_object());
  EXPECT_EQ(j["resolved_rate"]["status"], "captured");
  for (const char* k : {"time", "final_error", "min_clearance"}) expectNumber(j["resolved_rate"], k);
  EXPECT_TRUE(j["resolved_rate"]["first_unsafe_time"].is_null());
  // One progress line per stage on stderr.
  EXPECT_NE(r.err.find("[1/3] sampling"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[2/3] optimization"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[3/3] validation"), std::string::npos) << r.err;
}

TEST(CliPlan, OutWritesThreeFiles) {
  const fs::path base = scratchDir("out");
  const fs::path dir = base / "run";
  const auto r = runSymdock(std::string("plan ") + kTable1 + " --objective impact --nodes 21 --out '" + dir.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(readFile(dir / "plan.json"));
  EXPECT_EQ(j["status"], "planned");
  EXPECT_EQ(j["objective"], "impact");
  EXPECT_TRUE(j["lower_bound"].is_null());
  const std::string csv = readFile(dir / "trajectory.csv");
  ASSERT_FALSE(csv.empty());
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "t [s],q_1 [rad],q_2 [rad],qdot_1 [rad/s],qdot_2 [rad/s],qddot_1 [rad/s^2],qddot_2 [rad/s^2],"
            "end_a_x [m],end_a_y [m],v_a_x [m/s],v_a_y [m/s]");
  EXPECT_GT(lineCount(csv), 10);
  const std::string svg = readFile(dir / "plan.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  // plan_data.json and problem.yaml are what `symdock export` reads (test_cli_export.cpp); no temporary files left.
  EXPECT_EQ(names, (std::vector<std::string>{"plan.json", "plan.svg", "plan_data.json", "problem.yaml", "tracker_log.csv",
                                                "trajectory.csv"}));
  fs::remove_all(base);
}

TEST(CliPlan, BadOptionsExit2WithOneLine) {
  for (const std::string args :
       {" --objective fastest", " --planner Dijkstra", " --nodes 2", " --nodes abc", " --seed -1", " --drive wheels",
        " --nodes 1001", " --nodes 99999999999", " --nodes 0x10", " --seed=-1", " --seed 0x10", " --seed 1.5",
        " --seed 18446744073709551616", " --target 0.5", " --target a,b"}) {
    const auto r = runSymdock(std::string("plan ") + kTable1 + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("symdock: error: ", 0), 0u) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  // --json: the CLI11 error is a JSON object on stdout as well.
  const auto r = runSymdock(std::string("plan ") + kTable1 + " --nodes 2 --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--nodes"), std::string::npos) << r.err;
  EXPECT_EQ(json::parse(r.out)["exit_code"], 2);
  const auto help = runSymdock("plan --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--nodes"), std::string::npos);
}

// A write that fails half-way (plan.svg is a directory): plan.json and trajectory.csv, already
// written, are removed again (OutputSet's rollback).
TEST(CliPlan, FailedWriteRollsBackTheOutputSet) {
  symdock::testing::expectOutputRollback(std::string("plan ") + kTable1, "plan.svg");
}

TEST(CliPlan, UnwritableOutExits4AndLeavesNothing) {
  const auto r = runSymdock(std::string("plan ") + kTable1 + " --out /nonexistent-dir/run");
  EXPECT_EQ(r.code, 4);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;  // refused before any stage ran
  EXPECT_FALSE(fs::exists("/nonexistent-dir"));
  // An existing regular file is not a directory: refused before any work, left untouched.
  symdock::testing::expectOutFileRefused(std::string("plan ") + kTable1);
}

TEST(CliPlan, TargetOutsideExits5WithoutOptimiser) {
  const fs::path base = scratchDir("far");
  const fs::path dir = base / "run";
  const auto r = runSymdock(std::string("plan ") + kTable1 + " --target 2.0,0.0 --json --out '" + dir.string() + "'");
  EXPECT_EQ(r.code, 5) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "infeasible_target");
  EXPECT_TRUE(j["stages"]["optimization"].is_null());
  EXPECT_TRUE(j["stages"]["validation"].is_null());
  EXPECT_TRUE(j["duration"].is_null());
  EXPECT_TRUE(j["resolved_rate"].is_null());
  EXPECT_FALSE(fs::exists(dir));  // a failed plan writes nothing
  fs::remove_all(base);
}

// The blocked problem on the torque drive: the plan goes around the obstacle, the comparison reports
// where resolved-rate control becomes unsafe, and the drive is in the JSON.
TEST(CliPlan, BlockedProblemComparisonAndTorqueDrive) {
  const std::string problem = std::string(SYMDOCK_PROBLEMS_DIR) + "/blocked_four_link.yaml";
  const auto r = runSymdock("plan " + problem + " --drive torque --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "planned");
  EXPECT_EQ(j["drive"], "torque");
  EXPECT_EQ(j["stages"]["sampling"]["path"], "planner");  // the straight line runs through the obstacle
  EXPECT_GE(j["stages"]["validation"]["min_clearance"].get<double>(), 0.0);
  EXPECT_LT(j["resolved_rate"]["min_clearance"].get<double>(), 0.0);
  expectNumber(j["resolved_rate"], "first_unsafe_time");
  EXPECT_NE(r.err.find("[3/3] comparison: resolved-rate control"), std::string::npos) << r.err;
}

// The fold-crossing target plans (exit 0) and its flight passes sigma_min ~ 0 with damped
// feedback; `symdock simulate` on the same file docks only beyond the joint limits.
TEST(CliPlan, FoldCrossingTargetPlansWhereSimulateLeavesTheLimits) {
  const auto r = runSymdock("plan problems/fold_four_link.yaml --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "planned");
  EXPECT_GT(j["stages"]["validation"]["damped_samples"].get<int>(), 0);
  EXPECT_LE(j["duration"].get<double>(), 1.02 * j["lower_bound"].get<double>());
  const auto s = runSymdock("simulate problems/fold_four_link.yaml --json");
  ASSERT_EQ(s.code, 0) << s.err;  // captured ...
  const json k = json::parse(s.out);
  EXPECT_EQ(k["status"], "captured");
  EXPECT_GT(k["joint_limit_excursion_deg"].get<double>(), 10.0);  // ... 47.9 deg beyond the 170 deg limit
  EXPECT_NEAR(j["resolved_rate"]["joint_limit_excursion_deg"].get<double>(), k["joint_limit_excursion_deg"].get<double>(),
              1e-9);  // plan's comparison flies the same controller
}

TEST(CliPlan, RobustPlanCertifiesAndExportsItsCertificate) {
  const fs::path d = scratchDir("robust");
  std::ofstream(d / "none.yaml") << "mass: {distribution: none}\ninertia: {distribution: none}\ncom: {distribution: none}\n"
                                    "initial_joints_deg: {distribution: none}\ntarget_velocity: {distribution: none}\n"
                                    "sampling_time: {distribution: none}\nservo_gain: {distribution: none}\n"
                                    "torque_limit: {distribution: none}\nsensor_noise: 0\nencoder_bias_deg: {distribution: none}\n"
                                    "sampling_jitter: {distribution: none}\n";
  // No dispersion: the nominal plan itself is certified (69 of 69 runs, the default certificate for P = 0.9,
  // which may miss 2), and --out writes it.
  const auto r = runSymdock(std::string("plan ") + kTable1 + " --robust 0.9 --dispersions '" + (d / "none.yaml").string() +
                            "' --out '" + (d / "plan").string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j["robust"].is_object());
  const json& c = j["robust"];
  EXPECT_EQ(c["certified"], true);
  EXPECT_EQ(c["runs"], 69);
  EXPECT_EQ(c["docked_runs"], 69);
  EXPECT_GE(c["wilson_low"].get<double>(), 0.9);
  EXPECT_EQ(c["cost_percent"], 0.0);
  EXPECT_EQ(c["margins"]["speed_hi"], 0.0);
  EXPECT_EQ(c["dispersions"]["sensor_noise"], 0.0);
  EXPECT_EQ(c["dispersions_sha256"].get<std::string>().size(), 64u);
  const json data = json::parse(readFile(d / "plan" / "plan_data.json"));
  EXPECT_EQ(data["robust"]["dispersions_sha256"], c["dispersions_sha256"]);
  // montecarlo --plan flies it, and names it in its summary.
  const auto mc = runSymdock("montecarlo --plan '" + (d / "plan").string() + "' --runs 5 --json");
  ASSERT_EQ(mc.code, 0) << mc.err;
  const json m = json::parse(mc.out);
  EXPECT_EQ(m["nominal_plan"]["robust"]["certified"], true);
  EXPECT_EQ(m["methods"]["tracker"]["docked"], 5);
  // The exports carry the certificate's inputs, and verify re-checks them.
  for (const char* format : {"csv", "flight-c"}) {
    ASSERT_EQ(runSymdock("export '" + (d / "plan").string() + "' --format " + format).code, 0) << format;
  }
  EXPECT_EQ(runSymdock("verify '" + (d / "plan" / "export.csv").string() + "' --problem " + kTable1).code, 0);
  EXPECT_EQ(runSymdock("verify '" + (d / "plan" / "flight-c").string() + "' --problem " + kTable1).code, 0);
  {
    std::string csv = readFile(d / "plan" / "export.csv");
    const std::string from = "\"sensor_noise\":0.0", to = "\"sensor_noise\":0.5";
    ASSERT_NE(csv.find(from), std::string::npos);
    csv.replace(csv.find(from), from.size(), to);
    std::ofstream(d / "plan" / "edited.csv") << csv;
    const auto v = runSymdock("verify '" + (d / "plan" / "edited.csv").string() + "'");
    EXPECT_EQ(v.code, 12) << v.err;
    EXPECT_NE(v.err.find("metadata.robust: dispersions_sha256"), std::string::npos) << v.err;
  }
  // A certificate whose dispersions were edited is refused where the plan data is read.
  std::string text = readFile(d / "plan" / "plan_data.json");
  const std::string from = "\"sensor_noise\":0.0", to = "\"sensor_noise\":0.5";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  std::ofstream(d / "plan" / "plan_data.json", std::ios::trunc) << text;
  const auto bad = runSymdock("montecarlo --plan '" + (d / "plan").string() + "' --runs 5");
  EXPECT_EQ(bad.code, 3) << bad.err;
  EXPECT_NE(bad.err.find("robust.dispersions_sha256"), std::string::npos) << bad.err;
  EXPECT_EQ(lineCount(bad.err), 1) << bad.err;
  fs::remove_all(d);
}

TEST(CliPlan, RobustPlanThatCannotBeCertifiedExits18AndWritesNothing) {
  const fs::path d = scratchDir("robust_refused");
  std::ofstream(d / "wide.yaml") << "target_velocity: {distribution: uniform, half_width: 0.02}\n";
  const auto r = runSymdock(std::string("plan ") + kTable1 + " --robust 0.997 --dispersions '" + (d / "wide.yaml").string() +
                            "' --out '" + (d / "plan").string() + "' --json");
  EXPECT_EQ(r.code, 18) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "not_certified");
  EXPECT_EQ(j["robust"]["certified"], false);
  EXPECT_LT(j["robust"]["wilson_low"].get<double>(), 0.997);
  EXPECT_FALSE(fs::exists(d / "plan" / "plan_data.json"));
  EXPECT_EQ(lineCount(r.err.substr(r.err.rfind("symdock: plan:"))), 1);
  // Robust options without --robust, and montecarlo with both or neither source, are usage errors.
  EXPECT_EQ(runSymdock(std::string("plan ") + kTable1 + " --dispersions '" + (d / "wide.yaml").string() + "'").code, 2);
  EXPECT_EQ(runSymdock(std::string("plan ") + kTable1 + " --robust 1.5").code, 2);
  EXPECT_EQ(runSymdock("montecarlo --runs 3").code, 2);
  EXPECT_EQ(runSymdock(std::string("montecarlo ") + kTable1 + " --plan '" + d.string() + "' --runs 3").code, 2);
  fs::remove_all(d);
}
