// End-to-end tests of `symdock workspace`: the JSON contract, exit codes, one-line errors, atomic output.
#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <unistd.h>

using symdock::testing::lineCount;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
namespace fs = std::filesystem;

using symdock::testing::scratchDir;

TEST(CliWorkspace, JsonContractOnTable1) {
  const auto r = runSymdock("workspace problems/matunaga_four_link.yaml --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["model"]["links"], 4);
  EXPECT_EQ(j["model"]["N"], 2);
  EXPECT_EQ(j["model"]["parity"], "even");
  EXPECT_NEAR(j["model"]["total_mass"].get<double>(), 4.596, 1e-9);
  EXPECT_NEAR(j["model"]["total_length"].get<double>(), 1.2, 1e-9);
  EXPECT_NEAR(j["model"]["M"][0].get<double>(), 0.694194, 5e-7);
  EXPECT_NEAR(j["model"]["M"][1].get<double>(), 0.237054, 5e-7);
  EXPECT_NEAR(j["ellipse"]["a"].get<double>(), 0.6, 1e-9);
  EXPECT_NEAR(j["ellipse"]["b"].get<double>(), 0.279374, 5e-7);
  EXPECT_NEAR(j["ellipse"]["area"].get<double>(), std::numbers::pi * 0.6 * j["ellipse"]["b"].get<double>(), 1e-8);
  const double ratio = j["workspace"]["ellipse_ratio"].get<double>();
  EXPECT_GE(ratio, std::numbers::pi / 4.0);
  EXPECT_LE(ratio, 1.0);
  EXPECT_NEAR(j["workspace"]["x_range"][0].get<double>(), -0.6, 1e-9);
  EXPECT_NEAR(j["workspace"]["x_range"][1].get<double>(), 0.6, 1e-9);
  EXPECT_NEAR(j["workspace"]["y_max"].get<double>(), j["ellipse"]["b"].get<double>(), 1e-9);
  for (const char* k : {"mass", "com", "inertia"}) EXPECT_TRUE(j["model"]["asymmetry"].contains(k)) << k;
  EXPECT_EQ(j["initial"]["end_a"].size(), 2u);
  EXPECT_GT(j["initial"]["jacobian_det"].get<double>(), 0.0);
  EXPECT_NEAR(j["target"]["D"].get<double>(), 1.0 - (0.55 / 0.6) * (0.55 / 0.6), 1e-9);
  EXPECT_TRUE(j["target"]["inside_ellipse"].get<bool>());
  EXPECT_TRUE(j["target"]["inside_workspace"].get<bool>());
}

TEST(CliWorkspace, TargetOverrideOutsideWorkspace) {
  const auto r = runSymdock("workspace problems/matunaga_four_link.yaml --target 0.7,0.1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["target"]["position"][0].get<double>(), 0.7, 1e-12);
  EXPECT_LT(j["target"]["D"].get<double>(), 0.0);
  EXPECT_FALSE(j["target"]["inside_workspace"].get<bool>());
}

TEST(CliWorkspace, HumanSummaryAndSvg) {
  const fs::path svg = scratchDir("ws", "svg") / "ws.svg";
  const auto r = runSymdock("workspace problems/five_link_odd.yaml --svg '" + svg.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ellipse"), std::string::npos);
  EXPECT_NE(r.out.find("inside workspace"), std::string::npos);
  const std::string s = readFile(svg);
  EXPECT_EQ(s.rfind("<svg", 0), 0u);
  EXPECT_NE(s.find("workspace boundary"), std::string::npos);
  EXPECT_NE(s.find("X [m]"), std::string::npos);
  EXPECT_NE(s.find("</svg>"), std::string::npos);
  fs::remove(svg);
}

TEST(CliWorkspace, UnwritableSvgFailsCleanly) {
  const auto r = runSymdock("workspace problems/matunaga_four_link.yaml --svg /nonexistent-dir/ws.svg");
  EXPECT_EQ(r.code, 4);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent-dir/ws.svg"), std::string::npos);
  EXPECT_FALSE(fs::exists("/nonexistent-dir/ws.svg"));
}

TEST(CliWorkspace, SvgOntoADirectoryIsRefused) {
  const fs::path dir = scratchDir("ws", "svg_dir");
  fs::create_directory(dir / "ws.svg");
  const auto r = runSymdock("workspace problems/matunaga_four_link.yaml --svg '" + (dir / "ws.svg").string() + "'");
  EXPECT_EQ(r.code, 4);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("ws.svg"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir / "ws.svg"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  fs::remove_all(dir);
}

TEST(CliWorkspace, MissingProblemFile) {
  const auto r = runSymdock("workspace problems/no_such_file.yaml --json");
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no_such_file.yaml"), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);  // --json: the error is a JSON object too
  EXPECT_EQ(j["status"], "error");
  EXPECT_EQ(j["exit_code"], 3);
}

TEST(CliWorkspace, InvalidProblemNamesTheField) {
  const fs::path dir = scratchDir("ws", "invalid");
  std::string yaml = readFile(SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml");
  const auto pos = yaml.find("mass: 1.011");
  ASSERT_NE(pos, std::string::npos);
  yaml.replace(pos, 11, "mass: -1.011");
  const fs::path bad = dir / "bad.yaml";
  std::ofstream(bad) << yaml;
  const fs::path svg = dir / "never.svg";
  const auto r = runSymdock("workspace '" + bad.string() + "' --svg '" + svg.string() + "'");
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("structure.links[1].mass"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(svg));
  fs::remove_all(dir);
}

TEST(CliWorkspace, BadCommandLines) {
  EXPECT_EQ(runSymdock("workspace problems/matunaga_four_link.yaml --target 0.5").code, 2);
  EXPECT_EQ(runSymdock("workspace problems/matunaga_four_link.yaml --target a,b").code, 2);
  EXPECT_EQ(runSymdock("workspace").code, 2);
  EXPECT_EQ(runSymdock("frobnicate").code, 2);
  EXPECT_EQ(runSymdock("").code, 2);
  const auto help = runSymdock("workspace --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--svg"), std::string::npos);
}
