// End-to-end tests of big problems and the per-command budgets (docs/commands.md "Budgets"): a
// 1,001-link workspace against its closed forms, a 201-link kinematic flight, and `--max-seconds`
// ending `plan` and `simulate` with exit 17, one line naming the budget and no output.
#include "cli_runner.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/problem.hpp"
#include "size_problems.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

using symdock::testing::chainProblemYaml;
using symdock::testing::lineCount;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// benchmarks/chain_problem.py N, written into `dir`.
fs::path chainProblem(const fs::path& dir, int n) {
  const fs::path file = dir / ("chain_" + std::to_string(n) + ".yaml");
  std::ofstream(file) << chainProblemYaml(n);
  return file;
}

double num(const json& j) { return j.get<double>(); }

/// A run that a budget ended: exit 17, the JSON error object naming the budget, one line on stderr.
void expectBudgetEnded(const symdock::testing::RunResult& r, const std::string& seconds) {
  EXPECT_EQ(r.code, 17) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "error");
  EXPECT_EQ(j["exit_code"], 17);
  const std::string error = j["error"];
  EXPECT_EQ(error.rfind("--max-seconds: the time budget of " + seconds + " s ended during ", 0), 0u) << error;
  const std::string last = symdock::testing::lines(r.err).back();
  EXPECT_NE(last.find("symdock: error: " + error), std::string::npos) << r.err;
}

}  // namespace

TEST(CliSize, Workspace1001LinksMatchesItsClosedForms) {
  const fs::path dir = symdock::testing::scratchDir("size", "ws1001");
  const fs::path problem = chainProblem(dir, 1001), svg = dir / "ws.svg";
  const auto r = runSymdock("workspace '" + problem.string() + "' --json --svg '" + svg.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["model"]["links"], 1001);
  EXPECT_EQ(j["model"]["N"], 500);
  EXPECT_EQ(j["model"]["parity"], "odd");
  const double l = 1001 * 0.05, half = 0.5 * l, l_star = 0.025;  // l* = half the middle link (odd chain)
  EXPECT_NEAR(num(j["model"]["total_length"]), l, 1e-9);
  EXPECT_NEAR(num(j["model"]["total_mass"]), 1001 * 0.2, 1e-9);
  EXPECT_NEAR(num(j["model"]["l_star"]), l_star, 1e-12);
  for (const char* k : {"mass", "com", "inertia", "length"}) EXPECT_EQ(num(j["model"]["asymmetry"][k]), 0.0) << k;
  // docs/physics.md §5: a = l/2 - l*, the ellipse touches the boundary at the top (y_max = b), the
  // workspace spans X in [2 l* - l/2, l/2] (mirror about X = l*), ellipse area pi a b.
  const double a = num(j["ellipse"]["a"]), b = num(j["ellipse"]["b"]);
  EXPECT_NEAR(a, half - l_star, 1e-9);
  EXPECT_NEAR(num(j["workspace"]["y_max"]), b, 1e-9 * b);
  EXPECT_NEAR(num(j["workspace"]["x_range"][1]), half, 1e-9);
  EXPECT_NEAR(num(j["workspace"]["x_range"][0]), 2.0 * l_star - half, 1e-9);
  EXPECT_NEAR(num(j["ellipse"]["area"]), std::numbers::pi * a * b, 1e-9 * a * b);
  // Homogeneous chain, N -> infinity (Eq. 28): M_i -> 1 - u, so sum M_i eps_i -> 1/2 (b -> l/4) and
  // the normalised area -> pi^2 / 6, both within O(1/N).
  EXPECT_NEAR(b / (0.25 * l), 1.0, 1.0 / 500);
  const double area = num(j["workspace"]["area"]);
  EXPECT_NEAR(area / (half * half), std::numbers::pi * std::numbers::pi / 6.0, 2.0 / 500);
  // The quadrature of Eq. 32 against the shoelace area of the boundary polygon (Eqs. 24-25),
  // computed here from the same file.
  const symdock::SymmetricModel model =
      symdock::makeSymmetricModel(symdock::parseProblem(chainProblemYaml(1001), "chain_1001.yaml").chain);
  EXPECT_NEAR(symdock::polygonArea(symdock::workspaceBoundary(model, 4000)) / area, 1.0, 1e-6);
  EXPECT_NEAR(num(j["workspace"]["ellipse_ratio"]), num(j["ellipse"]["area"]) / num(j["workspace"]["area"]), 1e-6);
  // The structure's end A (true chain, measured frame) is the model's (a symmetric posture).
  for (int c = 0; c < 2; ++c) {
    EXPECT_NEAR(num(j["initial"]["end_a"][c]), num(j["initial"]["model_end_a"][c]), 1e-9) << c;
  }
  // D from its definition (Eq. 41 corrected) at the target (0.297 l, -0.139 l).
  const double X = num(j["target"]["position"][0]), Y = num(j["target"]["position"][1]);
  EXPECT_NEAR(X, 0.297 * l, 1e-4);
  const double D = 1.0 - std::pow((std::abs(X) - l_star) / a, 2) - std::pow(Y / b, 2);
  EXPECT_NEAR(num(j["target"]["D"]), D, 1e-6);
  EXPECT_TRUE(j["target"]["inside_ellipse"].get<bool>());
  const std::string s = readFile(svg);
  EXPECT_EQ(s.rfind("<svg", 0), 0u);
  EXPECT_NE(s.find("</svg>"), std::string::npos);
  fs::remove_all(dir);
}

TEST(CliSize, Simulate201LinksKinematicReachesWithZeroMomentum) {
  const fs::path dir = symdock::testing::scratchDir("size", "sim201");
  const auto r = runSymdock("simulate '" + chainProblem(dir, 201).string() + "' --drive kinematic --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "captured");
  EXPECT_LT(num(j["final_error"]), 0.005);
  // Symmetric chain, symmetric motion from rest: zero angular momentum and a frame that does not
  // turn (docs/physics.md §2), to the integrator's tolerance.
  EXPECT_LT(num(j["max_angular_momentum"]), 1e-8);
  EXPECT_LT(num(j["max_linear_momentum"]), 1e-8);
  EXPECT_LT(num(j["frame_rotation_deg"]), 1e-5);
  // End A moves at most at V_e = 0.03 m/s: the capture time is at least the distance over V_e.
  const double dx = num(j["target"]["position"][0]) - num(j["initial_end_a"][0]);
  const double dy = num(j["target"]["position"][1]) - num(j["initial_end_a"][1]);
  EXPECT_GT(std::hypot(dx, dy), 0.5);
  EXPECT_GE(num(j["time"]), (std::hypot(dx, dy) - 0.005) / 0.03);
  fs::remove_all(dir);
}

TEST(CliSize, PlanBudgetEndsWithExit17AndNoOutput) {
  const fs::path dir = symdock::testing::scratchDir("size", "plan_budget");
  const fs::path out = dir / "plan";
  const auto r = runSymdock("plan '" + chainProblem(dir, 201).string() + "' --max-seconds 0.001 --json --out '" +
                            out.string() + "'");
  expectBudgetEnded(r, "0.001");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(CliSize, SimulateBudgetEndsWithExit17AndNoOutput) {
  const fs::path dir = symdock::testing::scratchDir("size", "sim_budget");
  const fs::path out = dir / "run";
  const auto r = runSymdock("simulate '" + chainProblem(dir, 201).string() + "' --max-seconds 0.001 --json --out '" +
                            out.string() + "'");
  expectBudgetEnded(r, "0.001");
  EXPECT_NE(r.out.find("during the flight at t = "), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(CliSize, BudgetThatDoesNotEndChangesNothing) {
  const auto plain = runSymdock("plan problems/matunaga_four_link.yaml --json");
  const auto budget = runSymdock("plan problems/matunaga_four_link.yaml --json --max-seconds 3600");
  ASSERT_EQ(plain.code, 0) << plain.err;
  ASSERT_EQ(budget.code, 0) << budget.err;
  const json a = json::parse(plain.out), b = json::parse(budget.out);
  EXPECT_EQ(a["status"], "planned");
  EXPECT_EQ(a["duration"], b["duration"]);
  EXPECT_EQ(a["stages"]["optimization"]["iterations"], b["stages"]["optimization"]["iterations"]);
  for (const char* k : {"status", "time", "final_error", "normal_speed", "min_clearance"}) {
    EXPECT_EQ(a["stages"]["validation"][k], b["stages"]["validation"][k]) << k;
  }
}

TEST(CliSize, BadBudgetsExit2) {
  for (const char* v : {"0", "-1", "inf", "nan", "x"}) {
    for (const char* cmd : {"plan", "simulate"}) {
      const auto r = runSymdock(std::string(cmd) + " problems/matunaga_four_link.yaml --max-seconds " + v);
      EXPECT_EQ(r.code, 2) << cmd << " " << v << ": " << r.err;
      EXPECT_EQ(lineCount(r.err), 1) << r.err;
      EXPECT_NE(r.err.find("--max-seconds"), std::string::npos) << r.err;
    }
  }
}
