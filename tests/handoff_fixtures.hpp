// Fixtures of the handoff tests: a small plan of Table 1 made without the planner (a smooth
// rest-to-rest motion of both symmetric joints), and a strict UTF-8 check.
#pragma once

#include "handoff/checksum.hpp"
#include "handoff/json_numbers.hpp"
#include "handoff/plan_data.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "problems/problem.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

namespace symdock::handoff_test {

/// The keys of a JSON object, in order (the --json contracts fix the order).
inline std::vector<std::string> keys(const Json& j) {
  std::vector<std::string> k;
  for (const auto& [key, value] : j.items()) k.push_back(key);
  return k;
}

inline std::string table1Path() { return std::string(SYMDOCK_PROBLEMS_DIR) + "/matunaga_four_link.yaml"; }

/// Table 1's plan data for q(t) = q_0 + d s(t / T), s the smoothstep 3 u^2 - 2 u^3 (rest to rest,
/// peak rate 1.5 |d| / T, peak acceleration 6 |d| / T^2), on K knots. The "validation trace" is the
/// symmetric model's own end A and psi_1 = c^T q + pi at 2K points, plus a small offset.
inline PlanData smoothPlan(const DockingProblem& problem, const std::string& problem_bytes, double T, int K = 9,
                           double d = 0.2) {
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const int N = model.N;
  VecX q0(N);
  symmetricJoints(model.n_links, problem.initial.joints, q0);
  const VecX dir = VecX::Constant(N, d);
  auto at = [&](double t, VecX& q, VecX& qd, VecX& qdd) {
    const double u = t / T;
    q = q0 + dir * (3 * u * u - 2 * u * u * u);
    qd = dir * (6 * u * (1 - u) / T);
    qdd = dir * (6 * (1 - 2 * u) / (T * T));
  };
  VecX times(K), q(N), qd(N), qdd(N);
  MatX Q(N, K), Qd(N, K), U(N, K);
  for (int k = 0; k < K; ++k) {
    times(k) = k + 1 == K ? T : T * k / (K - 1);
    at(times(k), q, qd, qdd);
    Q.col(k) = q;
    Qd.col(k) = qd;
    U.col(k) = qdd;
  }
  PlanData data;
  data.problem_name = problem.name;
  data.problem_sha256 = sha256Hex(problem_bytes);
  data.objective = "time";
  data.planner = "RRTConnect";
  data.drive = "kinematic";
  data.seed = 1;
  data.nodes = K;
  data.trajectory = Trajectory(times, Q, Qd, U, Interpolation::CubicHermite);
  data.retime_factor = 1.0;
  data.validation = Json{{"status", "captured"}};
  for (int i = 0; i < 2 * K; ++i) {
    const double t = i + 1 == 2 * K ? T : T * i / (2 * K - 1);
    at(t, q, qd, qdd);
    data.trace_t.push_back(t);
    data.trace_end_a.push_back(endA(model, q) + Vec2(1e-4 * t, -2e-4 * t));
    data.trace_base_attitude.push_back(model.c.dot(q) + std::numbers::pi + 1e-3 * t);
  }
  return data;
}

/// Whether `s` is well-formed UTF-8 (no overlong forms, no surrogates, nothing beyond U+10FFFF).
inline bool validUtf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    unsigned cp = 0;
    if (b < 0x80) {
      ++i;
      continue;
    } else if (b >= 0xC2 && b <= 0xDF) {
      n = 1;
      cp = b & 0x1F;
    } else if (b >= 0xE0 && b <= 0xEF) {
      n = 2;
      cp = b & 0x0F;
    } else if (b >= 0xF0 && b <= 0xF4) {
      n = 3;
      cp = b & 0x07;
    } else {
      return false;
    }
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return false;
      const auto c = static_cast<unsigned char>(s[i + k]);
      if ((c & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (c & 0x3F);
    }
    if ((n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      return false;
    }
    i += n + 1;
  }
  return true;
}

}  // namespace symdock::handoff_test

#include "dynamics/problem_setup.hpp"
#include "planner/plan.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace symdock::handoff_test {

/// A fresh, empty scratch directory <tmp>/symdock_handoff_<pid>_<name>.
inline std::filesystem::path handoffScratch(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("symdock_handoff_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// A plan directory holding only what export reads: plan_data.json of `data` and problem.yaml.
inline void writePlanData(const std::filesystem::path& dir, const PlanData& data, const std::string& problem_bytes) {
  std::ofstream(dir / kPlanDataFile, std::ios::binary) << planDataJson(data);
  std::ofstream(dir / kPlanProblemFile, std::ios::binary) << problem_bytes;
}

/// Table 1 planned once per suite as `symdock plan` plans it by default (seed 1, 31 nodes,
/// kinematic drive), and a fresh scratch directory per test, named after it.
class PlannedTable1 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    bytes_ = readBytes(table1Path(), kExitProblem);
    problem_ = parseProblem(bytes_, table1Path());
    options_.objective = problem_.planning.objective;
    options_.validation.simulator = simulatorOptions(problem_, Drive::Kinematic);
    result_ = plan(problem_, options_);
  }
  void SetUp() override {
    ASSERT_EQ(result_.status, PlanStatus::Planned) << result_.message;
    dir_ = handoffScratch(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  static inline std::string bytes_;
  static inline DockingProblem problem_;
  static inline PlanOptions options_;
  static inline PlanResult result_;
  std::filesystem::path dir_;
};

}  // namespace symdock::handoff_test

namespace fx = symdock::handoff_test;
