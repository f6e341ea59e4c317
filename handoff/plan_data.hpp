// symdock — the plan data file of a plan directory (plan_data.json, docs/file-formats.md "The plan
// directory"): the knots of a planned trajectory at full precision and its validation flight's
// trace, versioned; what `export` samples. And the problem file stored beside it (problem.yaml).
#pragma once

#include "handoff/json_numbers.hpp"

#include "planner/trajectory.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

/// project(VERSION) of CMakeLists.txt, passed by the build (handoff/CMakeLists.txt; the Python
/// package's setup.py reads the same line).
#ifndef SYMDOCK_VERSION
#error "SYMDOCK_VERSION is defined by symdock::handoff's build (its PUBLIC compile definitions)"
#endif
inline constexpr const char* kSymdockVersion = SYMDOCK_VERSION;
inline constexpr const char* kPlanDataSchema = "symdock.plan_data";
inline constexpr int kPlanDataVersion = 1;
inline constexpr const char* kPlanDataFile = "plan_data.json";
inline constexpr const char* kPlanProblemFile = "problem.yaml";  ///< verbatim copy of the problem file

/// plan_data.json (schema kPlanDataSchema, version kPlanDataVersion) in memory.
struct PlanData {
  std::string problem_name, problem_sha256;  ///< the SHA-256 of problem.yaml's bytes
  std::string objective, planner, drive;
  std::uint64_t seed = 0;
  int nodes = 0;
  std::optional<Vec2> target_override;  ///< plan --target X,Y (the problem file's target otherwise) [m]
  Trajectory trajectory;                ///< the collocation knots, CubicHermite (retimed by the planner)
  /// The planner's uniform slow-down (PlanResult::retime_factor, planner/plan.hpp); absent in files
  /// written before the planner retimed (their plans may exceed their limits between the knots).
  std::optional<double> retime_factor;
  Json validation;                          ///< the plan's validation summary (plan.json's stages.validation)
  /// A robust plan's certificate (plan.json's "robust", handoff/plan_directory.hpp robustJson); null
  /// for a nominal plan. parsePlanData re-checks that its dispersions_sha256 is the SHA-256 of its
  /// dispersions' compact JSON, and that its runs follow its sizing runs.
  Json robust;
  /// The onboard tracker's Eq. 43 speed after T when it is not the problem's V_e (a robust plan's,
  /// RobustMargins::feedback_speed) [m/s]: the exports and `verify` build the onboard plan with it.
  std::optional<double> feedback_speed;
  /// The onboard tracker's pure-feedback time after T when it is not the default (a robust plan's,
  /// RobustMargins::extra_time) [s]: the exports and `verify` build the onboard plan with it.
  std::optional<double> extra_time;
  std::vector<double> trace_t;              ///< validation flight trace [s]
  std::vector<Vec2> trace_end_a;            ///< [m], inertial
  std::vector<double> trace_base_attitude;  ///< psi_1 [rad]
};

/// The validation options the plan was flown with that its onboard plan carries (feedback_speed,
/// extra_time):
/// what `export` and `verify` pass to makeFlightPlanData and validatePlan.
ValidationOptions onboardOptions(const PlanData& data);

/// plan_data.json's text (compact JSON: every double round-trips).
std::string planDataJson(const PlanData& data);
/// Parses plan_data.json's text; `file` names it in errors. Checks schema, version and every field:
/// throws Error(kExitProblem) "<file>: <field>: <reason>".
PlanData parsePlanData(const std::string& text, const std::string& file);
/// Reads DIR/plan_data.json (parsePlanData). Throws UsageError when DIR is not a directory or holds
/// no plan data, Error(kExitProblem) for an unreadable or invalid file.
PlanData readPlanData(const std::filesystem::path& dir);

/// DIR/problem.yaml parsed, after checking that its SHA-256 is the one `data` recorded (else
/// Error(kExitProblem): the file was changed after planning), with the target override applied.
/// `bytes`, when given, receives the file's bytes.
DockingProblem readPlanProblem(const std::filesystem::path& dir, const PlanData& data, std::string* bytes = nullptr);

}  // namespace symdock
