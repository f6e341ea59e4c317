// End-to-end tests of `symdock simulate`: the JSON contract, output files, exit codes, one-line errors.
#include "cli_runner.hpp"
#include "kinematics/types.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using symdock::testing::lineCount;
using symdock::testing::lines;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
namespace fs = std::filesystem;

namespace {

const char* kTable1 = "problems/matunaga_four_link.yaml";

fs::path scratchDir(const std::string& name) { return symdock::testing::scratchDir("sim", name); }

/// The Table 1 problem with its target replaced (written into `dir`).
fs::path table1WithTarget(const fs::path& dir, const std::string& target) {
  std::string yaml = readFile(SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml");
  const std::string from = "position: [0.55, 0.0]";
  const auto pos = yaml.find(from);
  EXPECT_NE(pos, std::string::npos);
  yaml.replace(pos, from.size(), "position: [" + target + "]");
  const fs::path file = dir / "table1_target.yaml";
  std::ofstream(file) << yaml;
  return file;
}

void expectPoint(const nlohmann::json& j, const char* key) {
  ASSERT_TRUE(j.contains(key)) << key;
  ASSERT_TRUE(j[key].is_array()) << key;
  ASSERT_EQ(j[key].size(), 2u) << key;
  EXPECT_TRUE(j[key][0].is_number() && j[key][1].is_number()) << key;
}

}  // namespace

TEST(CliSimulate, JsonContract) {
  const auto r = runSymdock(std::string("simulate ") + kTable1 + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // exactly one JSON object (parse() rejects trailing text)
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["status"], "captured");
  EXPECT_EQ(j["controller"], "symmetric");
  EXPECT_EQ(j["drive"], "kinematic");
  for (const char* k : {"time", "final_error", "frame_rotation_deg", "final_base_attitude", "max_angular_momentum",
                        "max_linear_momentum"}) {
    ASSERT_TRUE(j.contains(k)) << k;
    EXPECT_TRUE(j[k].is_number()) << k;
  }
  ASSERT_TRUE(j.contains("samples"));
  EXPECT_TRUE(j["samples"].is_number_integer());
  EXPECT_GT(j["samples"].get<int>(), 20);
  ASSERT_TRUE(j["speed_ratio"].is_object());
  for (const char* k : {"mean", "min", "max"}) {
    ASSERT_TRUE(j["speed_ratio"][k].is_number()) << k;
    EXPECT_NEAR(j["speed_ratio"][k].get<double>(), 1.0, 0.06) << k;
  }
  EXPECT_LE(j["speed_ratio"]["min"].get<double>(), j["speed_ratio"]["mean"].get<double>());
  EXPECT_LE(j["speed_ratio"]["mean"].get<double>(), j["speed_ratio"]["max"].get<double>());
  expectPoint(j, "initial_end_a");
  expectPoint(j, "final_end_a");
  ASSERT_TRUE(j["final_joints_deg"].is_array());
  EXPECT_EQ(j["final_joints_deg"].size(), 3u);
  ASSERT_TRUE(j.contains("energy_error"));
  EXPECT_TRUE(j["energy_error"].is_null());  // kinematic drive
  EXPECT_LT(j["final_error"].get<double>(), 0.005);
  EXPECT_NEAR(j["final_end_a"][0].get<double>(), 0.55, 0.005);
  EXPECT_LT(j["max_angular_momentum"].get<double>(), 1e-9);
  EXPECT_LT(j["max_linear_momentum"].get<double>(), 1e-9);
  EXPECT_GT(j["frame_rotation_deg"].get<double>(), 0.0);
  EXPECT_LT(j["frame_rotation_deg"].get<double>(), 2.0);
  ASSERT_TRUE(j["joint_limit_excursion_deg"].is_number());
  EXPECT_EQ(j["joint_limit_excursion_deg"].get<double>(), 0.0);  // Table 1 stays within +-170 deg
  EXPECT_EQ(lineCount(r.err), 0) << r.err;  // a short run: no progress lines
}

TEST(CliSimulate, EveryControllerAndTheTorqueDrive) {
  for (const char* c : {"semisymmetric", "conventional"}) {
    const auto r = runSymdock(std::string("simulate ") + kTable1 + " --controller " + c + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["status"], "captured");
    EXPECT_EQ(j["controller"], c);
  }
  const auto r = runSymdock(std::string("simulate ") + kTable1 + " --drive torque --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "captured");
  EXPECT_EQ(j["drive"], "torque");
  ASSERT_TRUE(j["energy_error"].is_number());
  EXPECT_LT(j["energy_error"].get<double>(), 1e-8);
}

TEST(CliSimulate, HumanSummary) {
  const auto r = runSymdock(std::string("simulate ") + kTable1);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("captured"), std::string::npos);
  EXPECT_NE(r.out.find("speed ratio"), std::string::npos);
  EXPECT_NE(r.out.find("frame"), std::string::npos);
}

TEST(CliSimulate, OutDirWritesFourFiles) {
  const fs::path base = scratchDir("out");
  const fs::path dir = base / "run";  // created by the command
  const auto r = runSymdock(std::string("simulate ") + kTable1 + " --json --out '" + dir.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"summary.json", "trace.csv", "trace.svg", "speed.svg"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 4);  // no temporaries left
  EXPECT_EQ(nlohmann::json::parse(readFile(dir / "summary.json")), nlohmann::json::parse(r.out));
  const auto csv = lines(readFile(dir / "trace.csv"));
  ASSERT_GT(csv.size(), 100u);
  const std::string& header = csv.front();
  EXPECT_EQ(header.rfind("t [s],theta_1 [rad],theta_2 [rad],theta_3 [rad],psi_1 [rad],end_a_x [m],end_a_y [m]", 0), 0u) << header;
  for (const char* col : {"end_b_x [m]", "v_a_x [m/s]", "cmd_1 [rad/s]", "cmd_3 [rad/s]", "L [kg m^2/s]"}) {
    EXPECT_NE(header.find(col), std::string::npos) << col;
  }
  const auto columns = std::count(header.begin(), header.end(), ',');
  for (std::size_t i = 1; i < csv.size(); ++i) ASSERT_EQ(std::count(csv[i].begin(), csv[i].end(), ','), columns) << i;
  EXPECT_EQ(csv[1].rfind("0,", 0), 0u);
  for (const char* f : {"trace.svg", "speed.svg"}) {
    const std::string svg = readFile(dir / f);
    EXPECT_EQ(svg.rfind("<svg", 0), 0u) << f;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << f;
  }
  EXPECT_NE(readFile(dir / "trace.svg").find("end A path"), std::string::npos);
  EXPECT_NE(readFile(dir / "speed.svg").find("V_e"), std::string::npos);
  // An existing directory is reused.
  const auto again = runSymdock(std::string("simulate ") + kTable1 + " --controller conventional --out '" + dir.string() + "'");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(readFile(dir / "summary.json"))["controller"], "conventional");
  fs::remove_all(base);
}

TEST(CliSimulate, BadCommandLines) {
  const std::string base = std::string("simulate ") + kTable1;
  for (const std::string& args :
       {base + " --controller bogus", base + " --controller open-loop --duration 2",
        base + " --controller open-loop --joint-rates 0.1,0.2 --duration 2",
        base + " --controller open-loop --joint-rates 0.1,0.2,0.3,0.4 --duration 2",
        base + " --controller open-loop --joint-rates 0.1,abc,0.3 --duration 2",
        base + " --controller open-loop --joint-rates 0.1,,0.3 --duration 2",
        base + " --controller open-loop --joint-rates 0.1,0.2,0.3", base + " --drive magnetic",
        base + " --duration -1", base + " --duration soon", base + " --duration inf", base + " --duration=0",
        base + " --joint-rates 0.1,0.2,0.3", base + " --drive"}) {
    const auto r = runSymdock(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(lineCount(r.err), 1) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  // --json: the error is a JSON object on stdout as well.
  const auto r = runSymdock(base + " --controller bogus --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lineCount(r.err), 1);
  EXPECT_EQ(nlohmann::json::parse(r.out)["exit_code"], 2);
  EXPECT_EQ(runSymdock("simulate").code, 2);
}

TEST(CliSimulate, UnwritableOutLeavesNothing) {
  const auto r = runSymdock(std::string("simulate ") + kTable1 + " --out /nonexistent-dir/run");
  EXPECT_EQ(r.code, 4);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent-dir/run"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists("/nonexistent-dir"));
  // An existing regular file is not a directory: refused before any work, left untouched.
  symdock::testing::expectOutFileRefused(std::string("simulate ") + kTable1);
}

// A write that fails half-way (trace.svg is a directory): summary.json and trace.csv, already
// written, are removed again (OutputSet's rollback); the directory's other contents stay.
TEST(CliSimulate, FailedWriteRollsBackTheOutputSet) {
  symdock::testing::expectOutputRollback(std::string("simulate ") + kTable1, "trace.svg");
}

TEST(CliSimulate, BadProblemExits3) {
  const auto r = runSymdock("simulate problems/no_such_file.yaml --json");
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["exit_code"], 3);
}

TEST(CliSimulate, OpenLoopReplay) {
  const auto r = runSymdock(std::string("simulate ") + kTable1 +
                            " --controller open-loop --joint-rates=-0.1,0.05,0.02 --duration 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["controller"], "open-loop");
  EXPECT_NEAR(j["time"].get<double>(), 2.0, 1e-12);
  EXPECT_LT(j["max_angular_momentum"].get<double>(), 1e-9);
  EXPECT_LT(j["max_linear_momentum"].get<double>(), 1e-9);
  EXPECT_NEAR(j["final_joints_deg"][0].get<double>(), -120.0 - 0.2 * symdock::kRadToDeg, 1e-6);
  EXPECT_TRUE(j["speed_ratio"]["mean"].is_null());  // no controller samples
  EXPECT_EQ(j["samples"], 0);
}

TEST(CliSimulate, NonCaptureExitCodes) {
  // Timeout: too little time.
  const auto t = runSymdock(std::string("simulate ") + kTable1 + " --duration 3 --json");
  EXPECT_EQ(t.code, 7) << t.err;
  EXPECT_EQ(nlohmann::json::parse(t.out)["status"], "timeout");
  EXPECT_EQ(lineCount(t.err), 1) << t.err;
  // Singular: a target just outside the tip of the workspace; the files are still written.
  const fs::path base = scratchDir("singular");
  const fs::path problem = table1WithTarget(base, "0.605, 0.0");
  const auto s = runSymdock("simulate '" + problem.string() + "' --json --out '" + (base / "run").string() + "'");
  EXPECT_EQ(s.code, 6) << s.err;
  const auto j = nlohmann::json::parse(s.out);
  EXPECT_EQ(j["status"], "singular");
  EXPECT_FALSE(j["target"]["inside_workspace"].get<bool>());
  // stderr: the progress line at t = 10 s, then one line saying why it stopped.
  const auto err = lines(s.err);
  ASSERT_FALSE(err.empty());
  EXPECT_NE(err.back().find("singularity guard"), std::string::npos) << s.err;
  for (std::size_t i = 0; i + 1 < err.size(); ++i) EXPECT_EQ(err[i].rfind("symdock simulate: t = ", 0), 0u) << err[i];
  EXPECT_TRUE(fs::exists(base / "run" / "trace.csv"));
  fs::remove_all(base);
}

TEST(CliSimulate, ProgressOnLongRuns) {
  // 14 s of simulated time: one progress line at t = 10 s, on stderr only.
  const auto r = runSymdock("simulate problems/homogeneous_12_link.yaml --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::accept(r.out));
  EXPECT_GE(lineCount(r.err), 1);
  EXPECT_NE(r.err.find("t = 10.0 s"), std::string::npos) << r.err;
}
